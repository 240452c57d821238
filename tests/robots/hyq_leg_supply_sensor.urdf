<?xml version="1.0"?>
<!--
  Reduced HyQ leg ("Leg V2"): hip flexion/extension and knee flexion/extension, each driven by a
  hydraulic cylinder; the hip abduction/adduction joint of the real leg is left out (as in the seed
  paper). Fixed base = the hip assembly (torso side). Sagittal plane = x-z, x forward, z up,
  gravity -z (Pinocchio default). Both joints rotate about +y; at q = 0 the leg hangs straight
  down along -z.

  Kinematics (IIT, Proc. IMechE Part I 2011, Table IV): the hip axis lies l0 = 0.08 m below the base
  frame, thigh l1 = 0.35 m, shank l2 = 0.35 m. The frame `foot` is the centre of the spherical foot
  at the end of the lower leg. The published foot formula
      x = -l1 sin q1 - l2 sin(q1 + q2),  z = -l0 - l1 cos q1 - l2 cos(q1 + q2) - l3
  subtracts l3 = 0.02 m in world z whatever the leg's pose, so l3 is read as the foot's radius: the
  formula gives the foot sphere's lowest point (contact point), which is always l3 below its centre.
  The `foot` frame is therefore NOT offset by l3; the foot sphere (radius l3) is drawn as visual.

  Joint ranges (hind-leg convention): q1 in [-70, 50] deg, q2 in [20, 140] deg.

  Inertia (Table 1 of the seed paper): masses 1.77 kg and 1.48 kg, moments of inertia J_c1 = 0.0704
  and J_c2 = 0.0486 kg m^2. This file follows the seed paper's own notation: J_c is the moment of
  inertia about the link's centre of mass (subscript c), as in the standard two-link model
  M11 = J_c1 + m1 lc1^2 + J_c2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2), and no COM being given, the
  COM is at mid-link, lc = l / 2 = 0.175 m (a uniform link). IIT's table the numbers come from
  states them about the joint axis instead; that reading is `hyq_leg_joint_inertia.urdf`, and
  docs/assumptions.md and docs/reproduction.md compare the two.
  Ixx = Iyy = J_c (rod), Izz = m r^2 / 2 with a tube radius r = 0.02 m (irrelevant in the plane).

  Joint friction (Table 1): viscous 10 Nm/(rad/s) -> damping, Coulomb 1 Nm -> friction.
  Limits: effort 200 Nm (peak cylinder torque 16 MPa x 2.01 cm^2 x 45 mm = 145 Nm, with margin);
  velocity 12 rad/s (valve full flow at 12 V / A1 / smallest lever arm).

  Cylinder pivots (links on fixed joints, x-z plane, y = 0), derived from the triangle model of
  IIT (Semini 2010, eqs. 4.3-4.4, Table 6.1), c = sqrt(a^2 + b^2 - 2 a b cos(gamma)):
    hip:  gamma = pi/2 + q1 + e11, a = 0.3219 m, b = 0.045 m, e11 = 6.24 deg.
          base pivot on the hip assembly at the hip axis + a (cos e11, 0, sin e11)
            = (0.3219 cos 6.24 deg, 0, -0.08 + 0.3219 sin 6.24 deg) in the base frame
            = (0.3199928468, 0, -0.0450116017)   [cf. d11 = 0.32, d13 - d12 = 0.035 of Fig. B.2];
          rod pivot on the thigh at b below the hip axis, (0, 0, -0.045) in the upper_leg frame.
          The thigh ray (down, rotated by q1 about +y) makes the angle pi/2 + e11 + q1 with the
          base ray, so gamma matches exactly and dc/dq1 = +L1.
    knee: gamma = pi - q2 - e21 - e22, a = 0.3218 m, b = 0.045 m, e21 = 8.04 deg, e22 = 6.0 deg.
          base pivot on the thigh, a from the knee axis towards the hip, e21 behind (-x):
            knee + a (-sin e21, 0, cos e21) = (-0.0450083654, 0, -0.0313630796) in upper_leg
            [cf. d21 = 0.3186, d22 = 0.045];
          rod pivot on the shank, b from the knee axis, e22 behind the shank axis:
            b (-sin e22, 0, -cos e22) = (-0.0047037808, 0, -0.0447534853) in lower_leg.
          The angle between the rays is pi - e21 - e22 - q2, so dc/dq2 = -L2.
  Coordinates are given to 1e-10 m, so c reproduces the triangle model to ~1e-10 m.

  Visual geometry: clean primitives (the example-robot-data HyQ meshes belong to a leg with other
  frames and masses and are not referenced).

  The <hydftc:...> elements are the hydraulic annotation of hydftc (see hydftc/model/annotations.py);
  urdfdom / Pinocchio and yourdfpy ignore them. Hydraulic values: seed paper Table 2 (Hoerbiger
  LB6-1610-0080 cylinder, Moog E024 valve), chamber volumes at mid-stroke.
-->
<robot name="hyq_leg" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">

  <link name="hip_assembly">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="2.48"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.40 0.08 0.06"/></geometry>
    </visual>
  </link>

  <joint name="hip_fe" type="revolute">
    <parent link="hip_assembly"/>
    <child link="upper_leg"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2217304763960306" upper="0.8726646259971648" effort="200" velocity="12"/>
    <dynamics damping="10" friction="1"/>
  </joint>

  <link name="upper_leg">
    <inertial>
      <origin xyz="0 0 -0.175" rpy="0 0 0"/>
      <mass value="1.77"/>
      <inertia ixx="0.0704" ixy="0" ixz="0" iyy="0.0704" iyz="0" izz="0.000354"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.35"/></geometry>
    </visual>
  </link>

  <joint name="knee_fe" type="revolute">
    <parent link="upper_leg"/>
    <child link="lower_leg"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.3490658503988659" upper="2.443460952792061" effort="200" velocity="12"/>
    <dynamics damping="10" friction="1"/>
  </joint>

  <link name="lower_leg">
    <inertial>
      <origin xyz="0 0 -0.175" rpy="0 0 0"/>
      <mass value="1.48"/>
      <inertia ixx="0.0486" ixy="0" ixz="0" iyy="0.0486" iyz="0" izz="0.000296"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.35"/></geometry>
    </visual>
  </link>

  <!-- foot: centre of the foot sphere (radius l3 = 0.02 m), massless (not in the paper's model) -->
  <joint name="foot_joint" type="fixed">
    <parent link="lower_leg"/>
    <child link="foot"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
  </joint>
  <link name="foot">
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
  </link>

  <!-- cylinder pivots (see the header for the derivation) -->
  <joint name="hip_cylinder_base_joint" type="fixed">
    <parent link="hip_assembly"/>
    <child link="hip_cylinder_base"/>
    <origin xyz="0.3199928468 0 -0.0450116017" rpy="0 0 0"/>
  </joint>
  <link name="hip_cylinder_base">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
  </link>

  <joint name="hip_cylinder_rod_joint" type="fixed">
    <parent link="upper_leg"/>
    <child link="hip_cylinder_rod"/>
    <origin xyz="0 0 -0.045" rpy="0 0 0"/>
  </joint>
  <link name="hip_cylinder_rod">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
  </link>

  <joint name="knee_cylinder_base_joint" type="fixed">
    <parent link="upper_leg"/>
    <child link="knee_cylinder_base"/>
    <origin xyz="-0.0450083654 0 -0.0313630796" rpy="0 0 0"/>
  </joint>
  <link name="knee_cylinder_base">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
  </link>

  <joint name="knee_cylinder_rod_joint" type="fixed">
    <parent link="lower_leg"/>
    <child link="knee_cylinder_rod"/>
    <origin xyz="-0.0047037808 0 -0.0447534853" rpy="0 0 0"/>
  </joint>
  <link name="knee_cylinder_rod">
    <visual><geometry><sphere radius="0.01"/></geometry></visual>
  </link>

  <!-- hydraulic annotation (hydftc) -->
  <hydftc:end_effector frame="foot"/>
  <!-- the leg with a supply-pressure sensor at both valves' supply ports (tests only) -->
  <hydftc:supply_sensor supply="main"/>

  <hydftc:actuator name="hip_cylinder" joint="hip_fe" type="cylinder">
    <hydftc:pivots base="hip_cylinder_base" rod="hip_cylinder_rod"/>
    <!-- chamber volumes at mid-stroke [m^3] -->
    <hydftc:cylinder bore="0.016" rod="0.010" stroke="0.080" retracted_length="0.281"
                     volume_cap="9.65e-6" volume_rod="5.88e-6"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-12" u_max="12"/>
    <hydftc:supply pressure="16e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.25e9"/>
    <hydftc:leakage nominal="1e-15"/>
    <hydftc:friction viscous="50" coulomb="5"/>
  </hydftc:actuator>

  <hydftc:actuator name="knee_cylinder" joint="knee_fe" type="cylinder">
    <hydftc:pivots base="knee_cylinder_base" rod="knee_cylinder_rod"/>
    <hydftc:cylinder bore="0.016" rod="0.010" stroke="0.080" retracted_length="0.281"
                     volume_cap="9.65e-6" volume_rod="5.88e-6"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-12" u_max="12"/>
    <hydftc:supply pressure="16e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.25e9"/>
    <hydftc:leakage nominal="1e-15"/>
    <hydftc:friction viscous="50" coulomb="5"/>
  </hydftc:actuator>

</robot>
