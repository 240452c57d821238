<?xml version="1.0"?>
<!--
  Test robot for hydftc: a planar 3-DOF chain (three revolute joints about +y, links hanging
  along -z at q = 0; link lengths 0.4, 0.3, 0.2 m; COMs slightly off the link axis on purpose).
  Variant of planar3.urdf whose third cylinder spans two joints: its base pin is on link1, its
  rod pin on link3, so its length depends on j2 and j3 (a row of J_a with two non-zeros).
  Pins, stroke and volumes of cylinder 3 were placed on a 81 x 81 grid of (q2, q3): c stays in
  [0.320, 0.496] m, dc3/dq3 in [0.0077, 0.054] m/rad (one sign), dc3/dq2 in [-0.127, 0.038] m/rad.
-->
<robot name="planar3_across" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
  <link name="base">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="500" velocity="10"/>
    <dynamics damping="8" friction="0.8"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 0 -0.2" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.04" ixy="0" ixz="0.001" iyy="0.041" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </visual>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.2" upper="1.8" effort="500" velocity="10"/>
    <dynamics damping="6" friction="0.6"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.005 0 -0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.015" ixy="0" ixz="0.0005" iyy="0.016" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="500" velocity="10"/>
    <dynamics damping="4" friction="0.4"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0035" ixy="0" ixz="0.0" iyy="0.0036" iyz="0" izz="0.0005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.2"/></geometry>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
  <joint name="cyl1_base_joint" type="fixed">
    <parent link="base"/>
    <child link="cyl1_base"/>
    <origin xyz="0.3 0 -0.05" rpy="0 0 0"/>
  </joint>
  <link name="cyl1_base"/>
  <joint name="cyl1_rod_joint" type="fixed">
    <parent link="link1"/>
    <child link="cyl1_rod"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="cyl1_rod"/>
  <joint name="cyl2_base_joint" type="fixed">
    <parent link="link1"/>
    <child link="cyl2_base"/>
    <origin xyz="-0.0249583542 0.03 -0.1512489587" rpy="0 0 0"/>
  </joint>
  <link name="cyl2_base"/>
  <joint name="cyl2_rod_joint" type="fixed">
    <parent link="link2"/>
    <child link="cyl2_rod"/>
    <origin xyz="-0.0226443143 0.03 -0.0445784144" rpy="0 0 0"/>
  </joint>
  <link name="cyl2_rod"/>
  <joint name="cyl3_base_joint" type="fixed">
    <parent link="link1"/>
    <child link="cyl3_base"/>
    <origin xyz="0.06 0 -0.25" rpy="0 0 0"/>
  </joint>
  <link name="cyl3_base"/>
  <joint name="cyl3_rod_joint" type="fixed">
    <parent link="link3"/>
    <child link="cyl3_rod"/>
    <origin xyz="0.05 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="cyl3_rod"/>
  <hydftc:end_effector frame="tool"/>
  <hydftc:actuator name="cylinder1" joint="j1" type="cylinder">
    <hydftc:pivots base="cyl1_base" rod="cyl1_rod"/>
    <hydftc:cylinder bore="0.025" rod="0.014" stroke="0.115" retracted_length="0.245"
                     volume_cap="3.2e-5" volume_rod="2.3e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder2" joint="j2" type="cylinder">
    <hydftc:pivots base="cyl2_base" rod="cyl2_rod"/>
    <hydftc:cylinder bore="0.02" rod="0.012" stroke="0.085" retracted_length="0.21"
                     volume_cap="1.6e-5" volume_rod="1.1e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder3" joint="j3" type="cylinder">
    <hydftc:pivots base="cyl3_base" rod="cyl3_rod"/>
    <hydftc:cylinder bore="0.016" rod="0.01" stroke="0.185" retracted_length="0.315"
                     volume_cap="2.2e-5" volume_rod="1.4e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
</robot>
