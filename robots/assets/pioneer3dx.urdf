<?xml version="1.0"?>
<!-- Pioneer 3DX written for bnet (pybullet_data has none).  Dimensions after the MobileRobots
     P3DX data sheet: body 455 x 381 x 237 mm, two 195 mm drive wheels on a 330 mm track, a rear
     caster, about 9 kg.  A SICK LMS-200 sits on the front of the top plate, a PTZ camera on top
     of it, a gripper in front.  Frames: x forward, y left, z up; base_link origin on the floor
     below the wheel axle. -->
<robot name="pioneer3dx">
  <material name="p3dx_red"><color rgba="0.72 0.08 0.06 1"/></material>
  <material name="black"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="gray"><color rgba="0.45 0.45 0.45 1"/></material>
  <material name="sick_blue"><color rgba="0.15 0.25 0.55 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.02 0 0.16"/>
      <mass value="7.5"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.22"/>
    </inertial>
    <visual>
      <origin xyz="-0.02 0 0.157"/>
      <geometry><box size="0.455 0.28 0.16"/></geometry>
      <material name="p3dx_red"/>
    </visual>
    <visual>
      <origin xyz="-0.02 0 0.2335"/>
      <geometry><box size="0.44 0.38 0.007"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="-0.02 0 0.157"/>
      <geometry><box size="0.455 0.28 0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.02 0 0.2335"/>
      <geometry><box size="0.44 0.38 0.007"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0024" iyz="0" izz="0.0013"/>
    </inertial>
    <visual>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.165 0.0975"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="right_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0024" iyz="0" izz="0.0013"/>
    </inertial>
    <visual>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.165 0.0975"/>
    <axis xyz="0 1 0"/>
  </joint>

  <!-- The swivel caster is a frictionless sphere (lateral friction set to 0 at load time). -->
  <link name="caster">
    <contact><lateral_friction value="0.0"/><rolling_friction value="0.0"/></contact>
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0375"/></geometry>
      <material name="gray"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0375"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.20 0 0.0375"/>
  </joint>

  <!-- SICK LMS-200: 155 x 156 x 185 mm, 4.5 kg in reality (folded into the body mass here);
       the scan plane is the laser_frame origin. -->
  <link name="laser">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0925"/>
      <geometry><box size="0.155 0.156 0.185"/></geometry>
      <material name="sick_blue"/>
    </visual>
  </link>
  <joint name="laser_mount" type="fixed">
    <parent link="base_link"/>
    <child link="laser"/>
    <origin xyz="0.10 0 0.237"/>
  </joint>
  <link name="laser_frame">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="laser_frame_joint" type="fixed">
    <parent link="laser"/>
    <child link="laser_frame"/>
    <origin xyz="0.03 0 0.09"/>
  </joint>

  <!-- PTZ camera (Canon VC-C4 class) on top of the laser; pan and tilt are applied in software
       when rendering, camera_frame is the pan/tilt centre. -->
  <link name="camera">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry><box size="0.10 0.10 0.08"/></geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="laser"/>
    <child link="camera"/>
    <origin xyz="0 0 0.185"/>
  </joint>
  <link name="camera_frame">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="camera_frame_joint" type="fixed">
    <parent link="camera"/>
    <child link="camera_frame"/>
    <origin xyz="0.03 0 0.055"/>
  </joint>

  <!-- Gripper paddles in front of the body; the grasp point is gripper_frame. -->
  <link name="gripper">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <origin xyz="0 0.09 0"/>
      <geometry><box size="0.12 0.015 0.06"/></geometry>
      <material name="gray"/>
    </visual>
    <visual>
      <origin xyz="0 -0.09 0"/>
      <geometry><box size="0.12 0.015 0.06"/></geometry>
      <material name="gray"/>
    </visual>
    <visual>
      <origin xyz="-0.06 0 0"/>
      <geometry><box size="0.02 0.2 0.06"/></geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="base_link"/>
    <child link="gripper"/>
    <origin xyz="0.27 0 0.12"/>
  </joint>
  <link name="gripper_frame">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="gripper_frame_joint" type="fixed">
    <parent link="gripper"/>
    <child link="gripper_frame"/>
    <origin xyz="0.02 0 0"/>
  </joint>
</robot>
