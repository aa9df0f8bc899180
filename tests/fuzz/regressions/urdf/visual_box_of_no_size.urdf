<?xml version="1.0"?>
<!-- vbc_arm: a 6R tabletop arm with a parallel gripper and a wrist camera.
     Kinematics modelled on the Universal Robots UR5 as published in ros-industrial's
     ur_description (ur5.urdf.xacro: d1 0.089159, shoulder offset 0.13585, elbow offset
     -0.1197, upper arm 0.425, forearm 0.39225, wrist offsets 0.093, 0.09465, 0.0823 m) and
     scaled by 0.75, which gives a reach of about 0.64 m (UR5: 0.85 m). Joint axes as in that
     description: zero configuration is the arm pointing straight up. Masses are the UR5 link
     masses scaled by 0.75^3, efforts by 0.75^4 (torque ~ m g l), speeds as the UR5 (180 deg/s);
     inertias are those of solid cylinders / boxes of the visual sizes.
     Gripper: two prismatic fingers (the right one mimics the left), pad gap = 2 q_left,
     0 to 0.08 m. Frames: flange (ViSP e, z out of the flange), tcp (between the pad
     centres), camera_link (ViSP c: x right, y down, z optical axis). -->
<robot name="vbc_arm">
  <material name="grey"><color rgba="0.60 0.62 0.65 1"/></material>
  <material name="blue"><color rgba="0.20 0.35 0.70 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0300" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="2.400e-03" ixy="0" ixz="0" iyy="2.400e-03" iyz="0" izz="3.600e-03"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 0.0300" rpy="0.0000 0.0000 0.0000"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.00000 0.00000 0.06687" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="48" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0000" rpy="0 0 0"/>
      <mass value="1.561"/>
      <inertia ixx="2.091e-03" ixy="0" ixz="0" iyy="1.580e-03" iyz="0" izz="2.091e-03"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0300 0.0000" rpy="1.5708 0.0000 0.0000"/>
      <geometry><cylinder radius="0.045" length="0.10"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.00000 0.10189 0.00000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="48" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.0000 0.0000 0.1594" rpy="0 0 0"/>
      <mass value="3.541"/>
      <inertia ixx="3.140e-02" ixy="0" ixz="0" iyy="3.140e-02" iyz="0" izz="2.833e-03"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.file://1594" rpy="0.0000 0.0000 0.0000"/>
      <geometry><cylinder radius="0.038" length="0.3187"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.0000 -0.0100 0.0000" rpy="1.5708 0.0000 0.0000"/>
      <geometry><cylinder radius="0.042" length="0.09"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.00000 -0.08977 0.31875" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="48" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.0000 0.0000 0.1471" rpy="0 0 0"/>
      <mass value="0.96"/>
      <inertia ixx="7.168e-03" ixy="0" ixz="0" iyy="7.168e-03" iyz="0" izz="4.914e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 0.1471" rpy="0.0000 0.0000 0.0000"/>
      <geometry><cylinder radius="0.03" length="0.2942"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.0000 0.0100 0.0000" rpy="1.5708 0.0000 0.0000"/>
      <geometry><cylinder radius="0.036" length="0.08"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0.00000 0.00000 0.29419" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="9" velocity="3.15"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0.0000 0.0350 0.0000" rpy="0 0 0"/>
      <mass value="0.514"/>
      <inertia ixx="3.257e-04" ixy="0" ixz="0" iyy="2.314e-04" iyz="0" izz="3.257e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0300 0.0000" rpy="1.5708 0.0000 0.0000"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.00000 0.06975 0.00000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="9" velocity="3.15"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0350" rpy="0 0 0"/>
      <mass value="0.514"/>
      <inertia ixx="3.257e-04" ixy="0" ixz="0" iyy="3.257e-04" iyz="0" izz="2.314e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 0.0350" rpy="0.0000 0.0000 0.0000"/>
      <geometry><cylinder radius="0.03" length="0.075"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.00000 0.00000 0.07099" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="9" velocity="3.15"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0.0000 0.0300 0.0000" rpy="0 0 0"/>
      <mass value="0.079"/>
      <ineòtia ixx="2.378e-05" ixy="0" ixz="0" iyy="3.567e-05" iyz="0" izz="2.378e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0300 0.0000" rpy="1.5708 0.0000 0.0000"/>
      <geometry><cylinder radius="0.03" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0.00000 0.06173 0.00000" rpy="-1.570796 0.000000 0.000000"/>
  </joint>
  <link name="flange"/>
  <joint name="gripper_joint" type="fixed">
    <parent link="flange"/>
    <child link="gripper_base"/>
    <origin xyz="0.00000 0.00000 0.00000" rpy="0.000000 0.000000 0.000000"/>
  </joint>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0200" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8.000e-05" ixy="0" ixz="0" iyy="2.900e-04" iyz="0" izz="2.900e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 0.0200" rpy="0.0000 0.0000 0.0000"/>
      <geometry><box size="0. 100.04 0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="left_finger"/>
    <origin xyz="0.00000 0.00000 0.04000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <link name="left_finger">
    <inertial>
      <origin xyz="0.0060 0.0000 0.0300" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.000e-05" ixy="0" ixz="0" iyy="9.360e-06" iyz="0" izz="1.360e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0060 0.0000 0.0300" rpy="0.0000 0.0000 0.0000"/>
      <geometry><box size="0.012 0.02 0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="right_finger"/>
    <origin xyz="0.00000 0.00000 0.04000" rpy="0.000000 0.000000 0.000000"/>
    <axis xyz="-0 0 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.1"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_finger">
    <inertial>
      <origin xyz="-0.0060 0.0000 0.0300" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.000e-05" ixy="0" ixz="0" iyy="9.360e-06" iyz="0" izz="1.360e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.0060 0.0000 0.0300" rpy="0.0000 0.0000 0.0000"/>
      <geometry><box size="0.012 0.02 0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="tcp"/>
    <origin xyz="0.00000 0.00000 0.08000" rpy="0.000000 0.000000 0.000000"/>
  </joint>
  <link name="tcp"/>
  <joint name="camera_joint" type="fixed">
    <parent link="flange"/>
    <child link="camera_link"/>
    <origin xyz="0.00000 -0.06000 0.03000" rpy="-0.200000 0.000000 0.000000"/>
  </joint>
  <link name="camera_link">
    <inertial>
      <origin xyz="0.0000 0.0000 -0.0100" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="5.417e-06" ixy="0" ixz="0" iyy="5.417e-06" iyz="0" izz="7.500e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 -0.0100" rpy="0.0000 0.0000 0.0000"/>
      <geometry><box size="0.03 0.03 0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.0000 0.0000 0.0050" rpy="0.0000 0.0000 0.0000"/>
      <geometry><cylinder radius="0.008" length="0.01"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
</robot>
