"""The one-joint arm of notebooks/04_custom_urdf.ipynb (importable: tests/ is on sys.path)."""

ARM_URDF = """<?xml version="1.0"?>
<robot name="arm1" xmlns:hydftc="https://github.com/hydftc/hydftc/urdf">
  <link name="base">
    <visual><geometry><box size="0.4 0.06 0.06"/></geometry><origin xyz="0.15 0 0"/></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/> <child link="arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="500" velocity="5"/>
    <dynamics damping="5" friction="0.5"/>
  </joint>
  <link name="arm">  <!-- 0.5 m, 2 kg uniform rod hanging along -z -->
    <inertial>
      <origin xyz="0 0 -0.25"/> <mass value="2.0"/>
      <inertia ixx="0.0417" ixy="0" ixz="0" iyy="0.0417" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25"/> <geometry><cylinder radius="0.02" length="0.5"/></geometry>
    </visual>
  </link>
  <!-- the cylinder's pins: frames (links on fixed joints), one on each side of the joint -->
  <joint name="cyl_base_joint" type="fixed">
    <parent link="base"/> <child link="cyl_base"/> <origin xyz="0.3 0 0"/>
  </joint>
  <link name="cyl_base"/>
  <joint name="cyl_rod_joint" type="fixed">
    <parent link="arm"/> <child link="cyl_rod"/> <origin xyz="0 0 -0.1"/>
  </joint>
  <link name="cyl_rod"/>
  <joint name="tip_joint" type="fixed">
    <parent link="arm"/> <child link="tip"/> <origin xyz="0 0 -0.5"/>
  </joint>
  <link name="tip"/>

  <!-- the hydraulic annotation: ignored by urdfdom / Pinocchio, read by hydftc -->
  <hydftc:end_effector frame="tip"/>
  <hydftc:actuator name="arm_cylinder" joint="shoulder" type="cylinder">
    <hydftc:pivots base="cyl_base" rod="cyl_rod"/>
    <hydftc:cylinder bore="0.020" rod="0.012" stroke="0.160" retracted_length="0.230"
                     volume_cap="3.0e-5" volume_rod="2.0e-5"/>
    <hydftc:valve flow_gain="4.65e-4" spool_gain="3e-6" u_min="-12" u_max="12"/>
    <hydftc:supply pressure="16e6" return_pressure="3e5"/>
    <hydftc:fluid bulk_modulus="1.25e9"/>
    <hydftc:leakage nominal="1e-15"/>
    <hydftc:friction viscous="50" coulomb="5"/>
  </hydftc:actuator>
</robot>
"""
