<?xml version="1.0"?>
<!--
  3R planar arm of De Luca and Oriolo (2000), Section 4: links are uniform thin rods
  (l1 = l2 = 1.5 m, l3 = 1 m; m1 = 10, m2 = 5, m3 = 1 kg; radius 1 cm, which only sets the
  negligible inertia about each rod's own axis). All joint axes are vertical, so the arm moves in
  the horizontal plane z = 0 and gravity does no work on it. The third joint is passive:
  effort="0" marks it (no motor, no brake), and it is continuous since nothing stops it.
-->
<robot name="rrr">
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
    <child link="link1"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="10"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.75 0 0"/>
      <mass value="10"/>
      <!-- thin rod along x: I = m l^2 / 12 about y and z, m r^2 / 2 about x -->
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="1.875" iyz="0" izz="1.875"/>
    </inertial>
    <visual>
      <origin xyz="0.75 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="1.5"/></geometry>
      <material name="link_blue"/>
    </visual>
    <visual>
      <geometry><cylinder radius="0.07" length="0.1"/></geometry>
      <material name="joint_dark"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.5 0 0"/>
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
