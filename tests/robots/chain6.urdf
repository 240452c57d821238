<?xml version="1.0"?>
<!--
  Test robot for hydftc: a planar 6-DOF chain (six revolute joints about +y, links hanging along
  -z at q = 0; link lengths 0.4, 0.3, 0.3, 0.3, 0.25, 0.2 m, masses 3.0 to 0.5 kg, uniform rods
  with the COM slightly off the axis). Each joint is driven by a cylinder from its parent body to
  its child body, placed as one of planar3's three joint-cylinder pairs (tests/robots/planar3.urdf:
  the same pins relative to the joint axis, the same cylinders, valves and supply): joints 1 and 3
  as planar3's j1 (joint 3 carries joints 4-6: the 25 mm cylinder), joints 2 and 4 as its j2
  (range [0.2, 1.8] rad, pins offset by y = 0.03 m), joints 5 and 6 as its j3. The benchmark
  scenario is benchmarks/chain6.toml.
-->
<robot name="chain6" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
  <link name="base">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="500" velocity="10"/>
    <dynamics damping="8" friction="0.8"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.005 0 -0.2" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0405" ixy="0" ixz="0" iyy="0.04131" iyz="0" izz="0.0018"/>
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
      <mass value="2"/>
      <inertia ixx="0.0153333" ixy="0" ixz="0" iyy="0.01564" iyz="0" izz="0.0012"/>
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
    <limit lower="-1" upper="1" effort="500" velocity="10"/>
    <dynamics damping="5" friction="0.5"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.005 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0115" ixy="0" ixz="0" iyy="0.01173" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.2" upper="1.8" effort="500" velocity="10"/>
    <dynamics damping="4" friction="0.4"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="-0.005 0 -0.15" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0092" ixy="0" ixz="0" iyy="0.009384" iyz="0" izz="0.00072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
  </link>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="500" velocity="10"/>
    <dynamics damping="3" friction="0.3"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.005 0 -0.125" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0043" ixy="0" ixz="0" iyy="0.004386" iyz="0" izz="0.00048"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.25"/></geometry>
    </visual>
  </link>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="500" velocity="10"/>
    <dynamics damping="2" friction="0.2"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="-0.005 0 -0.1" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00175" ixy="0" ixz="0" iyy="0.001785" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.2"/></geometry>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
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
    <parent link="link2"/>
    <child link="cyl3_base"/>
    <origin xyz="0.3 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="cyl3_base"/>
  <joint name="cyl3_rod_joint" type="fixed">
    <parent link="link3"/>
    <child link="cyl3_rod"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
  </joint>
  <link name="cyl3_rod"/>
  <joint name="cyl4_base_joint" type="fixed">
    <parent link="link3"/>
    <child link="cyl4_base"/>
    <origin xyz="-0.0249583542 0.03 -0.0512489587" rpy="0 0 0"/>
  </joint>
  <link name="cyl4_base"/>
  <joint name="cyl4_rod_joint" type="fixed">
    <parent link="link4"/>
    <child link="cyl4_rod"/>
    <origin xyz="-0.0226443143 0.03 -0.0445784144" rpy="0 0 0"/>
  </joint>
  <link name="cyl4_rod"/>
  <joint name="cyl5_base_joint" type="fixed">
    <parent link="link4"/>
    <child link="cyl5_base"/>
    <origin xyz="0.0357604795 0 -0.123588016" rpy="0 0 0"/>
  </joint>
  <link name="cyl5_base"/>
  <joint name="cyl5_rod_joint" type="fixed">
    <parent link="link5"/>
    <child link="cyl5_rod"/>
    <origin xyz="-0.0392026631 0 0.0079467732" rpy="0 0 0"/>
  </joint>
  <link name="cyl5_rod"/>
  <joint name="cyl6_base_joint" type="fixed">
    <parent link="link5"/>
    <child link="cyl6_base"/>
    <origin xyz="0.0357604795 0 -0.073588016" rpy="0 0 0"/>
  </joint>
  <link name="cyl6_base"/>
  <joint name="cyl6_rod_joint" type="fixed">
    <parent link="link6"/>
    <child link="cyl6_rod"/>
    <origin xyz="-0.0392026631 0 0.0079467732" rpy="0 0 0"/>
  </joint>
  <link name="cyl6_rod"/>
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
    <hydftc:cylinder bore="0.025" rod="0.014" stroke="0.115" retracted_length="0.245"
                     volume_cap="3.2e-5" volume_rod="2.3e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder4" joint="j4" type="cylinder">
    <hydftc:pivots base="cyl4_base" rod="cyl4_rod"/>
    <hydftc:cylinder bore="0.02" rod="0.012" stroke="0.085" retracted_length="0.21"
                     volume_cap="1.6e-5" volume_rod="1.1e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder5" joint="j5" type="cylinder">
    <hydftc:pivots base="cyl5_base" rod="cyl5_rod"/>
    <hydftc:cylinder bore="0.016" rod="0.01" stroke="0.08" retracted_length="0.14"
                     volume_cap="9.65e-6" volume_rod="5.88e-6"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
  <hydftc:actuator name="cylinder6" joint="j6" type="cylinder">
    <hydftc:pivots base="cyl6_base" rod="cyl6_rod"/>
    <hydftc:cylinder bore="0.016" rod="0.01" stroke="0.08" retracted_length="0.14"
                     volume_cap="9.65e-6" volume_rod="5.88e-6"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-10" u_max="10"/>
    <hydftc:supply pressure="20e6" return_pressure="5e5"/>
    <hydftc:fluid bulk_modulus="1.4e9"/>
    <hydftc:leakage nominal="2e-15"/>
    <hydftc:friction viscous="40" coulomb="3"/>
  </hydftc:actuator>
</robot>
