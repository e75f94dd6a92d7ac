<?xml version="1.0"?>
<!-- Two 3-joint arms and a head on a fixed torso, a gripper finger on the
     left arm: a kinematic tree written by hand for the toolkit. -->
<robot name="two_arms">
  <link name="torso">
    <collision><origin xyz="0 0 0.5"/><geometry><box size="0.3 0.4 1.0"/></geometry></collision>
  </link>
  <link name="head">
    <inertial><origin xyz="0.03 0 0.08"/><mass value="1.2"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.004"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="head_pan" type="revolute"><parent link="torso"/><child link="head"/>
    <origin xyz="0 0 1.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1.5"/><dynamics damping="0.05"/></joint>
  <link name="left_mount">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="left_mount_joint" type="fixed"><parent link="torso"/><child link="left_mount"/><origin xyz="0 0.25 0.9"/></joint>
  <link name="left_upper">
    <inertial><origin xyz="0.02 0.01 -0.12"/><mass value="2.0"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.004"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
  </link>
  <joint name="left_shoulder_yaw" type="revolute"><parent link="left_mount"/><child link="left_upper"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="1.5"/><dynamics damping="0.2"/></joint>
  <link name="left_fore">
    <inertial><origin xyz="0.15 0 0.01"/><mass value="1.4"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.011"/></inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <joint name="left_shoulder_pitch" type="revolute"><parent link="left_upper"/><child link="left_fore"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="40" velocity="1.5"/><dynamics damping="0.2"/></joint>
  <link name="left_hand">
    <inertial><origin xyz="0.08 0.005 0"/><mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <collision><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.2"/></geometry></collision>
  </link>
  <joint name="left_elbow" type="revolute"><parent link="left_fore"/><child link="left_hand"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="2.0"/><dynamics damping="0.1"/></joint>
  <link name="right_mount">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="right_mount_joint" type="fixed"><parent link="torso"/><child link="right_mount"/><origin xyz="0 -0.25 0.9"/></joint>
  <link name="right_upper">
    <inertial><origin xyz="0.02 -0.01 -0.12"/><mass value="2.0"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.004"/></inertial>
    <collision><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
  </link>
  <joint name="right_shoulder_yaw" type="revolute"><parent link="right_mount"/><child link="right_upper"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="1.5"/><dynamics damping="0.2"/></joint>
  <link name="right_fore">
    <inertial><origin xyz="0.15 0 -0.01"/><mass value="1.4"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.011"/></inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
  </link>
  <joint name="right_shoulder_pitch" type="revolute"><parent link="right_upper"/><child link="right_fore"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="40" velocity="1.5"/><dynamics damping="0.2"/></joint>
  <link name="right_hand">
    <inertial><origin xyz="0.08 0.005 0"/><mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <collision><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.035" length="0.2"/></geometry></collision>
  </link>
  <joint name="right_elbow" type="revolute"><parent link="right_fore"/><child link="right_hand"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="2.0"/><dynamics damping="0.1"/></joint>
  <link name="left_finger">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.15"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
    <collision><origin xyz="0.03 0 0"/><geometry><box size="0.06 0.015 0.03"/></geometry></collision>
  </link>
  <joint name="left_finger_joint" type="prismatic"><parent link="left_hand"/><child link="left_finger"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.03" upper="0.03" effort="20" velocity="0.2"/><dynamics damping="0.5"/></joint>
  <link name="left_gripper"/>
  <joint name="left_gripper_joint" type="fixed"><parent link="left_hand"/><child link="left_gripper"/><origin xyz="0.25 0 0"/></joint>
</robot>
