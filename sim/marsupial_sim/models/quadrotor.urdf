<?xml version="1.0"?>
<!-- Tethered quadrotor for the marsupial sim: 0.61 kg (6 N weight, like the paper's Fotokite Pro),
     X configuration, 0.15 m arms. The body origin is its centre of mass; rotors lie in the body
     x-y plane at (+-0.106, +-0.106, 0) m; the tether attaches 0.05 m below the centre of mass
     (the sim reads these figures from UavConfig, the URDF holds the rigid body). -->
<robot name="marsupial_quadrotor">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.61"/>
      <inertia ixx="0.0042" ixy="0" ixz="0" iyy="0.0042" iyz="0" izz="0.0078"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.05"/></geometry>
      <material name="body"><color rgba="0.15 0.15 0.2 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0.7854"/>
      <geometry><box size="0.30 0.02 0.01"/></geometry>
      <material name="arm"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 -0.7854"/>
      <geometry><box size="0.30 0.02 0.01"/></geometry>
      <material name="arm"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.106 0.106 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.005"/></geometry>
      <material name="front"><color rgba="0.9 0.2 0.2 0.6"/></material>
    </visual>
    <visual>
      <origin xyz="0.106 -0.106 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.005"/></geometry>
      <material name="front"><color rgba="0.9 0.2 0.2 0.6"/></material>
    </visual>
    <visual>
      <origin xyz="-0.106 0.106 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.005"/></geometry>
      <material name="rear"><color rgba="0.2 0.2 0.9 0.6"/></material>
    </visual>
    <visual>
      <origin xyz="-0.106 -0.106 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.005"/></geometry>
      <material name="rear"><color rgba="0.2 0.2 0.9 0.6"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.34 0.34 0.06"/></geometry>
    </collision>
  </link>
</robot>
