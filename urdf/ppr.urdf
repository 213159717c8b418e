<?xml version="1.0"?>
<!--
  PPR planar arm: an x carriage (10 kg) on a rail, a y slide (5 kg) on the carriage, and a passive
  uniform thin rod (l3 = 1 m, 1 kg) on a vertical pin at the slide's end, the third link of
  De Luca and Oriolo (2000). The link-3 base is at (q1, q2) in the horizontal plane z = 0;
  strokes 0..2.5 m on both axes cover the paper's examples (x in [0.26, 1.98], y in [0.68, 2.02]).
  The third joint is passive: effort="0", continuous.
-->
<robot name="ppr">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link_green"><color rgba="0.25 0.65 0.35 1"/></material>
  <material name="passive_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="joint_dark"><color rgba="0.10 0.10 0.10 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="1.25 -0.3 -0.12"/>
      <geometry><box size="3.0 0.1 0.06"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="2.5" effort="500" velocity="5"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0 -0.3 -0.06"/>
      <mass value="10"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.08"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.3 -0.06"/>
      <geometry><box size="0.25 0.25 0.06"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint2" type="prismatic">
    <parent link="carriage"/>
    <child link="slide"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.5" effort="300" velocity="5"/>
  </joint>

  <link name="slide">
    <inertial>
      <origin xyz="0 -1.0 -0.03"/>
      <mass value="5"/>
      <inertia ixx="0.84" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.84"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.0 -0.03"/>
      <geometry><box size="0.05 2.0 0.04"/></geometry>
      <material name="link_green"/>
    </visual>
  </link>

  <joint name="joint3" type="continuous">
    <parent link="slide"/>
    <child link="link3"/>
    <origin xyz="0 0 0"/>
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
