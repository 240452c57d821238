<?xml version="1.0"?>
<!--
  planar3_twin with a valve for each of its twin cylinders (docs/assumptions.md A101, A110):
  cylinder2a and cylinder2b have no common valve group, each its own <hydftc:valve> of half the
  group's flow gain (4.65e-4 / 2), so that with equal commands the two valves pass the group's
  flow together. Everything else is planar3_twin's. n = 3 joints, n_v = 4 valves.
-->
<robot name="planar3_each" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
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
  <joint name="cyl2a_base_joint" type="fixed">
    <parent link="link1"/>
    <child link="cyl2a_base"/>
    <origin xyz="-0.0249583542 0.03 -0.1512489587" rpy="0 0 0"/>
  </joint>
  <link name="cyl2a_base"/>
  <joint name="cyl2a_rod_joint" type="fixed">
    <parent link="link2"/>
    <child link="cyl2a_rod"/>
    <origin xyz="-0.0226443143 0.03 -0.0445784144" rpy="0 0 0"/>
  </joint>
  <link name="cyl2a_rod"/>
  <joint name="cyl2b_base_joint" type="fixed">
    <parent link="link1"/>
    <child link="cyl2b_base"/>
    <origin xyz="-0.0249583542 -0.03 -0.1512489587" rpy="0 0 0"/>
  </joint>
  <link name="cyl2b_base"/>
  <joint name="cyl2b_rod_joint" type="fixed">
    <parent link="link2"/>
    <child link="cyl2b_rod"/>
    <origin xyz="-0.0226443143 -0.03 -0.0445784144" rpy="0 0 0"/>
  </joint>
  <link name="cyl2b_rod"/>
  <joint name="cyl3_base_joint" type="fixed">
    <parent link="link2"/>
    <child link="cyl3_base"/>
    <origin xyz="0.0357604795 0 -0.1235880160" rpy="0 0 0"/>
  </joint>
  <link name="cyl3_base"/>
  <joint name="cyl3_rod_joint" type="fixed">
    <parent link="link3"/>
    <child link="cyl3_rod"/>
    <origin xyz="-0.0392026631 0 0.0079467732" rpy="0 0 0"/>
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
  <hydftc:actuator name="cylinder2a" joint="j2" type="cylinder">
    <hydftc:pivots base="cyl2a_base" rod="cyl2a_rod"/>
    <hydftc:cylinder bore="0.014142135623730949" rod="0.00848528137423857" stroke="0.085" retracted_length="0.21"
                     volume_cap="8e-6" volume_rod="5.5e-6"/>
    <hydftc:valve flow_gain="2.325e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="1e-15"/>
    <hydftc:friction viscous="20" coulomb="1.5"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder2b" joint="j2" type="cylinder">
    <hydftc:pivots base="cyl2b_base" rod="cyl2b_rod"/>
    <hydftc:cylinder bore="0.014142135623730949" rod="0.00848528137423857" stroke="0.085" retracted_length="0.21"
                     volume_cap="8e-6" volume_rod="5.5e-6"/>
    <hydftc:valve flow_gain="2.325e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="1e-15"/>
    <hydftc:friction viscous="20" coulomb="1.5"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder3" joint="j3" type="cylinder">
    <hydftc:pivots base="cyl3_base" rod="cyl3_rod"/>
    <hydftc:cylinder bore="0.016" rod="0.01" stroke="0.08" retracted_length="0.14"
                     volume_cap="9.65e-6" volume_rod="5.88e-6"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
</robot>
