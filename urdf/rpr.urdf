<?xml version="1.0"?>
<!--
  RPR planar arm: a revolute base (10 kg sleeve, 1.5 m), a telescoping prismatic rod (5 kg, 1 m)
  sliding along it, and a passive uniform thin rod (l3 = 1 m, 1 kg) at the rod's tip, the third
  link of De Luca and Oriolo (2000). The link-3 base is at distance r = 1.5 + q2 from the base
  axis, with q2 in [-1, 1.5] (r in [0.5, 3] m), covering the paper's examples (r in [0.73, 2.83] m).
  Horizontal plane z = 0; the third joint is passive: effort="0", continuous.
-->
<robot name="rpr">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link_green"><color rgba="0.25 0.65 0.35 1"/></material>
  <material name="passive_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="joint_dark"><color rgba="0.10 0.10 0.10 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.06"/>
      <geometry><cylinder radius="0.12" length="0.08"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="sleeve"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="10"/>
  </joint>

  <link name="sleeve">
    <inertial>
      <origin xyz="0.75 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0125" ixy="0" ixz="0" iyy="1.88" iyz="0" izz="1.88"/>
    </inertial>
    <visual>
      <origin xyz="0.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="1.5"/></geometry>
      <material name="link_blue"/>
    </visual>
    <visual>
      <geometry><cylinder radius="0.07" length="0.1"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>

  <joint name="joint2" type="prismatic">
    <parent link="sleeve"/>
    <child link="rod"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0" upper="1.5" effort="300" velocity="5"/>
  </joint>

  <link name="rod">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.4175" iyz="0" izz="0.4175"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1.0"/></geometry>
      <material name="link_green"/>
    </visual>
  </link>

  <joint name="joint3" type="continuous">
    <parent link="rod"/>
    <child link="link3"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="100"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.0833333333333333" iyz="0" izz="0.0833333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="1.0"/></geometry>
      <material name="passive_orange"/>
    </visual>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>
</robot>
