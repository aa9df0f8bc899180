<?xml version="1.0"?>
<!-- A 2-joint arm exercising the loader: a continuous joint, a revolute joint with an rpy
     origin, fixed links merged, a prismatic finger, a mesh visual (package:// path) with a
     scale, and an inertial with an offset, rotated frame and a product of inertia. -->
<robot name="mesh_arm">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base_link"/>
  <joint name="j1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" velocity="2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.05 0 0.02" rpy="0.1 0.2 0.3"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vbc_testdata/tetra.obj" scale="0.1 0.1 0.1"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.2 0.0 0.05" rpy="1.5708 0 0.4"/>
    <axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial><mass value="0.5"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual><geometry><box size="0.1 0.02 0.02"/></geometry></visual>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link2"/>
    <child link="flange"/>
    <origin xyz="0.15 0 0" rpy="0 1.5708 0"/>
  </joint>
  <link name="flange"/>
  <joint name="tcp_joint" type="fixed">
    <parent link="flange"/><child link="tcp"/><origin xyz="0 0 0.05"/>
  </joint>
  <link name="tcp"/>
  <joint name="camera_joint" type="fixed">
    <parent link="flange"/><child link="camera_link"/><origin xyz="0 0.03 0" rpy="0.1 0 0"/>
  </joint>
  <link name="camera_link"/>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="flange"/><child link="finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.03" effort="5" velocity="0.1"/>
  </joint>
  <link name="finger">
    <inertial><mass value="0.02"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
</robot>
