<?xml version="1.0"?>
<!--
  PRR planar arm: a carriage (10 kg) on a rail along x at y = 0.75 m, a revolute link (5 kg, uniform
  rod 1.5 m) on it, and a passive uniform thin rod (l3 = 1 m, 1 kg), the third link of De Luca and
  Oriolo (2000). Stroke q1 in [-1.5, 3] m; the link-3 base reaches y in [-0.75, 2.25] m, which
  covers the paper's examples (x in [0.26, 1.98], y in [0.68, 2.02]) away from the singularity of a
  link 2 perpendicular to the rail. Horizontal plane z = 0; the third joint is passive: effort="0".
-->
<robot name="prr">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link_green"><color rgba="0.25 0.65 0.35 1"/></material>
  <material name="passive_orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="joint_dark"><color rgba="0.10 0.10 0.10 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0.75 0.75 -0.12"/>
      <geometry><box size="4.5 0.1 0.06"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="joint1" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0.75 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="3.0" effort="500" velocity="5"/>
  </joint>

  <link name="carriage">
    <inertial>
      <origin xyz="0 0 -0.06"/>
      <mass value="10"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06"/>
      <geometry><box size="0.25 0.25 0.06"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="carriage"/>
    <child link="link2"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.75 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.9375" iyz="0" izz="0.9375"/>
    </inertial>
    <visual>
      <origin xyz="0.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="1.5"/></geometry>
      <material name="link_green"/>
    </visual>
    <visual>
      <geometry><cylinder radius="0.06" length="0.09"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>

  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.5 0 0"/>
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
