<?xml version="1.0"?>
<!--
  A 20 t class hydraulic excavator (Cat 320 class) for hydftc: slew, boom, stick, bucket.

  Sources (docs/assumptions.md A76-A78 for every number that has none):
  - Operating weight 21.6 t, reach boom 5.7 m, stick 2.9 m, 1.19 m^3 bucket; boom cylinders two
    of bore 120 mm / stroke 1260 mm, stick cylinder 140 / 1504 mm, bucket cylinder 120 / 1104 mm;
    rods 85 / 100 / 85 mm; swing 74 kN m at 26.8 MPa: Cat 320 specifications, Cat 320C/322C
    rod sizes (faults_and_machines_reference B.1, [S11]-[S13]).
  - Swing displacement: 2 pi x 74e3 N m / 26.8e6 Pa = 17.3 L per turn of the upper structure,
    2.75e-3 m^3/rad (same table, computed there).
  - Bucket four-bar: rocker pivot 0.321 m before the bucket pivot on the stick, bucket-side pin
    0.364 m from the bucket pivot (Hitachi ZX120 ROS model, B.2, [S15]); rocker 0.53 m and
    coupler 0.43 m chosen (no source) for a closing linkage with no dead point over the bucket
    range (transmission |sin| >= 0.83, lever 0.10-0.39 m/rad).
  - Link masses: no primary source; estimated so that the machine weighs 21.6 t with a 7.5 t
    undercarriage (fixed here): upper structure with counterweight 9.5 t, boom 2.0 t (its two
    cylinders, 287 kg each [S13], included), stick 1.1 t, bucket 0.9 t; inertias of boxes and
    rods of the links' sizes (A77).

  The two boom cylinders are two actuators (boom_left, boom_right, bore 120 mm, rod 85 mm) on
  one valve group "boom_valve" (one spool, one pressure pair: docs/assumptions.md A100-A102),
  their pins mirrored at y = +-0.45 m about the arm's plane. Deviations a user must know: the
  linkage's links are massless (A71). The slew is a continuous joint (no
  limits, no end stops: the house turns without bound, A80).

  Frames: x forward, z up, the arm in the x-z plane; boom, stick and bucket turn about -y, so a
  positive angle raises (boom), opens (stick) or curls out (bucket). Angles at q = 0: boom
  horizontal, stick along the boom, bucket along the stick.
-->
<robot name="excavator" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
  <link name="undercarriage">
    <visual><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="4.4 2.8 1.0"/></geometry></visual>
  </link>
  <joint name="slew" type="continuous">
    <parent link="undercarriage"/>
    <child link="house"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="74000" velocity="1.2"/>
    <dynamics damping="2000" friction="1000"/>
  </joint>
  <link name="house">
    <inertial>
      <origin xyz="-0.6 0 0.6" rpy="0 0 0"/>
      <mass value="9500"/>
      <inertia ixx="8000" ixy="0" ixz="0" iyy="21600" iyz="0" izz="26000"/>
    </inertial>
    <visual><origin xyz="-0.6 0 0.75" rpy="0 0 0"/><geometry><box size="5.0 2.8 1.5"/></geometry></visual>
  </link>
  <joint name="boom" type="revolute">
    <parent link="house"/>
    <child link="boom_link"/>
    <origin xyz="0.2 0 0.8" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="1.0" effort="1e6" velocity="1.0"/>
    <dynamics damping="5000" friction="2000"/>
  </joint>
  <link name="boom_link">
    <inertial>
      <origin xyz="2.6 0 0.25" rpy="0 0 0"/>
      <mass value="2000"/>
      <inertia ixx="150" ixy="0" ixz="0" iyy="5415" iyz="0" izz="5415"/>
    </inertial>
    <visual><origin xyz="2.85 0 0" rpy="0 1.5708 0"/><geometry><box size="0.5 0.6 5.7"/></geometry></visual>
  </link>
  <joint name="stick" type="revolute">
    <parent link="boom_link"/>
    <child link="stick_link"/>
    <origin xyz="5.7 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="-0.8" effort="1e6" velocity="1.0"/>
    <dynamics damping="3000" friction="1500"/>
  </joint>
  <link name="stick_link">
    <inertial>
      <origin xyz="1.2 0 0.05" rpy="0 0 0"/>
      <mass value="1100"/>
      <inertia ixx="60" ixy="0" ixz="0" iyy="900" iyz="0" izz="900"/>
    </inertial>
    <visual><origin xyz="1.2 0 0" rpy="0 1.5708 0"/><geometry><box size="0.4 0.45 3.3"/></geometry></visual>
  </link>
  <joint name="bucket" type="revolute">
    <parent link="stick_link"/>
    <child link="bucket_link"/>
    <origin xyz="2.9 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="0.5" effort="1e6" velocity="1.5"/>
    <dynamics damping="1500" friction="800"/>
  </joint>
  <link name="bucket_link">
    <inertial>
      <origin xyz="0.7 0 -0.15" rpy="0 0 0"/>
      <mass value="900"/>
      <inertia ixx="250" ixy="0" ixz="0" iyy="300" iyz="0" izz="300"/>
    </inertial>
    <visual><origin xyz="0.72 0 -0.1" rpy="0 0 0"/><geometry><box size="1.45 1.1 0.9"/></geometry></visual>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="bucket_link"/>
    <child link="bucket_tip"/>
    <origin xyz="1.45 0 0" rpy="0 0 0"/>
  </joint>
  <link name="bucket_tip"/>

  <!-- cylinder pins (x, z in the frame of the body they sit on) -->
  <joint name="boom_left_base_joint" type="fixed">
    <parent link="house"/><child link="boom_left_base"/>
    <origin xyz="0.316 0.45 -0.025" rpy="0 0 0"/>
  </joint>
  <link name="boom_left_base"/>
  <joint name="boom_left_rod_joint" type="fixed">
    <parent link="boom_link"/><child link="boom_left_rod"/>
    <origin xyz="2.511 0.45 -0.756" rpy="0 0 0"/>
  </joint>
  <link name="boom_left_rod"/>
  <joint name="boom_right_base_joint" type="fixed">
    <parent link="house"/><child link="boom_right_base"/>
    <origin xyz="0.316 -0.45 -0.025" rpy="0 0 0"/>
  </joint>
  <link name="boom_right_base"/>
  <joint name="boom_right_rod_joint" type="fixed">
    <parent link="boom_link"/><child link="boom_right_rod"/>
    <origin xyz="2.511 -0.45 -0.756" rpy="0 0 0"/>
  </joint>
  <link name="boom_right_rod"/>
  <joint name="stick_cyl_base_joint" type="fixed">
    <parent link="boom_link"/><child link="stick_cyl_base"/>
    <origin xyz="2.727 0 0.578" rpy="0 0 0"/>
  </joint>
  <link name="stick_cyl_base"/>
  <joint name="stick_cyl_rod_joint" type="fixed">
    <parent link="stick_link"/><child link="stick_cyl_rod"/>
    <origin xyz="-0.915 0 -0.125" rpy="0 0 0"/>
  </joint>
  <link name="stick_cyl_rod"/>
  <joint name="bucket_cyl_base_joint" type="fixed">
    <parent link="stick_link"/><child link="bucket_cyl_base"/>
    <origin xyz="0.874 0 0.552" rpy="0 0 0"/>
  </joint>
  <link name="bucket_cyl_base"/>
  <joint name="rocker_pivot_joint" type="fixed">
    <parent link="stick_link"/><child link="rocker_pivot"/>
    <origin xyz="2.579 0 0.0" rpy="0 0 0"/>
  </joint>
  <link name="rocker_pivot"/>
  <joint name="coupler_pin_joint" type="fixed">
    <parent link="bucket_link"/><child link="coupler_pin"/>
    <origin xyz="0.149 0 0.332" rpy="0 0 0"/>
  </joint>
  <link name="coupler_pin"/>

  <hydftc:end_effector frame="bucket_tip"/>
  <hydftc:actuator name="slew_motor" joint="slew" type="motor">
    <hydftc:motor displacement="2.75e-3" volume_a="3e-3" volume_b="3e-3"/>
    <hydftc:valve flow_gain="1.5e-4" spool_gain="1e-3" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="26.8e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.0e9"/>
    <hydftc:leakage nominal="1e-12"/>
    <hydftc:friction viscous="5000" coulomb="3000"/>
  </hydftc:actuator>
  <hydftc:actuator name="boom_left" joint="boom" type="cylinder" valve="boom_valve">
    <hydftc:pivots base="boom_left_base" rod="boom_left_rod"/>
    <hydftc:cylinder bore="0.12" rod="0.085" stroke="1.26" retracted_length="1.94"
                     volume_cap="0.008125" volume_rod="0.00455"/>
    <hydftc:valve flow_gain="1.5e-4" spool_gain="1e-3" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="30e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.0e9"/>
    <hydftc:leakage nominal="5e-15"/>
    <hydftc:friction viscous="2500" coulomb="500"/>
  </hydftc:actuator>
  <hydftc:actuator name="boom_right" joint="boom" type="cylinder" valve="boom_valve">
    <hydftc:pivots base="boom_right_base" rod="boom_right_rod"/>
    <hydftc:cylinder bore="0.12" rod="0.085" stroke="1.26" retracted_length="1.94"
                     volume_cap="0.008125" volume_rod="0.00455"/>
    <hydftc:supply pressure="30e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.0e9"/>
    <hydftc:leakage nominal="5e-15"/>
    <hydftc:friction viscous="2500" coulomb="500"/>
  </hydftc:actuator>
  <hydftc:actuator name="stick_cylinder" joint="stick" type="cylinder">
    <hydftc:pivots base="stick_cyl_base" rod="stick_cyl_rod"/>
    <hydftc:cylinder bore="0.14" rod="0.10" stroke="1.504" retracted_length="2.22"
                     volume_cap="0.01307" volume_rod="0.00717"/>
    <hydftc:valve flow_gain="1.5e-4" spool_gain="1e-3" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="30e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.0e9"/>
    <hydftc:leakage nominal="1e-14"/>
    <hydftc:friction viscous="4000" coulomb="800"/>
  </hydftc:actuator>
  <hydftc:actuator name="bucket_cylinder" joint="bucket" type="cylinder">
    <hydftc:linkage base="bucket_cyl_base" ground="rocker_pivot" output="coupler_pin"
                    rocker="0.53" coupler="0.43" branch="left"/>
    <hydftc:cylinder bore="0.12" rod="0.085" stroke="1.104" retracted_length="1.58"
                     volume_cap="0.00724" volume_rod="0.00411"/>
    <hydftc:valve flow_gain="1.5e-4" spool_gain="1e-3" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="30e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.0e9"/>
    <hydftc:leakage nominal="1e-14"/>
    <hydftc:friction viscous="3000" coulomb="600"/>
  </hydftc:actuator>
</robot>
