<?xml version="1.0"?>
<!--
  dream-bt's own robot description: an AgileX Ranger Mini 3.0 base (as a fixed frame) carrying a UFACTORY xArm6
  with the xArm gripper and a wrist RealSense D435i.

  Written for dream-bt (BSD-3-Clause). The arm's kinematic numbers (joint origins, axes, position limits) are
  facts transcribed from UFACTORY's published xArm6 description and checked against it by
  tests/drivers/test_robot_model.py and `python -m drivers.robot.check`; every collision shape here is a primitive
  of our own, sized to enclose the real link (see docs/robot.md). Meshes are deliberately absent.

  Frames: base_link is the mobile base's centre on the floor (x forward, y left, z up); link_base is the arm's
  base; link6 is the flange; tcp lies between the fingertips; camera_color_optical_frame is the D435i's colour
  camera in the ROS optical convention (z forward, x right, y down).
-->
<robot name="dream_xarm6">

  <!-- ============================ mobile base (fixed frame) ============================ -->
  <!-- Ranger Mini 3.0 footprint 0.74 m x 0.50 m; the deck (top of the box) is modelled at 0.30 m. -->
  <link name="base_link">
    <collision name="chassis">
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.74 0.50 0.30"/></geometry>
    </collision>
  </link>

  <!-- Livox MID-360 at the front of the deck (65 x 65 x 60 mm; optical centre about 47 mm above its foot). -->
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar"/>
    <origin xyz="0.31 0 0.347" rpy="0 0 0"/>
  </joint>
  <link name="lidar">
    <collision name="lidar_body">
      <origin xyz="0 0 -0.017" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0325" length="0.060"/></geometry>
    </collision>
  </link>

  <!-- Rear storage basket: 0.28 m (x) x 0.40 m (y) x 0.15 m tall, open on top; the frame is the centre of its floor. -->
  <joint name="basket_joint" type="fixed">
    <parent link="base_link"/>
    <child link="basket"/>
    <origin xyz="-0.22 0 0.30" rpy="0 0 0"/>
  </joint>
  <link name="basket">
    <collision name="basket_front_wall">
      <origin xyz="0.135 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.01 0.40 0.15"/></geometry>
    </collision>
    <collision name="basket_rear_wall">
      <origin xyz="-0.135 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.01 0.40 0.15"/></geometry>
    </collision>
    <collision name="basket_left_wall">
      <origin xyz="0 0.195 0.075" rpy="0 0 0"/>
      <geometry><box size="0.28 0.01 0.15"/></geometry>
    </collision>
    <collision name="basket_right_wall">
      <origin xyz="0 -0.195 0.075" rpy="0 0 0"/>
      <geometry><box size="0.28 0.01 0.15"/></geometry>
    </collision>
  </link>

  <!-- The arm stands on the deck, 0.16 m forward of the base centre, facing forward. -->
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="link_base"/>
    <origin xyz="0.16 0 0.30" rpy="0 0 0"/>
  </joint>

  <!-- ==================================== xArm6 ==================================== -->
  <link name="link_base">
    <collision name="base_flange">
      <origin xyz="-0.012 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.16 0.128 0.04"/></geometry>
    </collision>
    <collision name="base_column">
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.155"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="link_base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.267" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" velocity="3.14" effort="50.0"/>
  </joint>
  <link name="link1">
    <collision name="link1_column">
      <origin xyz="0 0 -0.056" rpy="0 0 0"/>
      <geometry><cylinder radius="0.049" length="0.112"/></geometry>
    </collision>
    <collision name="link1_shoulder">
      <origin xyz="0 0.0095 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.049" length="0.132"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.059" upper="2.0944" velocity="3.14" effort="50.0"/>
  </joint>
  <link name="link2">
    <collision name="link2_shoulder_cap">
      <origin xyz="0 -0.006 0.095" rpy="0 0 0"/>
      <geometry><box size="0.098 0.108 0.052"/></geometry>
    </collision>
    <collision name="link2_tube">
      <origin xyz="0 -0.113 0.038" rpy="0 0 0"/>
      <geometry><box size="0.098 0.11 0.164"/></geometry>
    </collision>
    <collision name="link2_tube_lower">
      <origin xyz="0.025 -0.225 0" rpy="0 0 0"/>
      <geometry><box size="0.142 0.12 0.138"/></geometry>
    </collision>
    <collision name="link2_elbow">
      <origin xyz="0.0535 -0.2845 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.047" length="0.140"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.0535 -0.2845 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.927" upper="0.19198" velocity="3.14" effort="32.0"/>
  </joint>
  <link name="link3">
    <collision name="link3_elbow_cap">
      <origin xyz="0.02 0 0.0875" rpy="0 0 0"/>
      <geometry><box size="0.13 0.09 0.04"/></geometry>
    </collision>
    <collision name="link3_body">
      <origin xyz="0.05 0.10 0.032" rpy="0 0 0"/>
      <geometry><box size="0.14 0.14 0.15"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0775 0.3425 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" velocity="3.14" effort="32.0"/>
  </joint>
  <link name="link4">
    <collision name="link4_forearm">
      <origin xyz="0 0 -0.1245" rpy="0 0 0"/>
      <geometry><cylinder radius="0.044" length="0.099"/></geometry>
    </collision>
    <collision name="link4_wrist">
      <origin xyz="0 0.044 -0.0515" rpy="0 0 0"/>
      <geometry><box size="0.078 0.090 0.178"/></geometry>
    </collision>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.69297" upper="3.14159265359" velocity="3.14" effort="32.0"/>
  </joint>
  <link name="link5">
    <collision name="link5_joint5">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.039" length="0.096"/></geometry>
    </collision>
    <collision name="link5_joint6">
      <origin xyz="0.076 0.017 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.039" length="0.106"/></geometry>
    </collision>
    <collision name="link5_bridge">
      <origin xyz="0.045 0.017 0.006" rpy="0 0 0"/>
      <geometry><box size="0.06 0.106 0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.076 0.097 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" velocity="3.14" effort="20.0"/>
  </joint>
  <link name="link6">
    <collision name="link6_flange">
      <origin xyz="0 -0.007 -0.014" rpy="0 0 0"/>
      <geometry><box size="0.076 0.092 0.030"/></geometry>
    </collision>
  </link>

  <!-- The flange as a named frame (identical to link6). -->
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>

  <!-- ================================ xArm gripper ================================ -->
  <!-- Mounted directly on the flange; fingers are modelled fixed at full opening (86 mm), which is the
       envelope an approach must clear. The drive itself is the gripper driver's business. -->
  <joint name="gripper_joint" type="fixed">
    <parent link="link6"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <collision name="gripper_body">
      <origin xyz="0 0 0.048" rpy="0 0 0"/>
      <geometry><box size="0.076 0.104 0.114"/></geometry>
    </collision>
  </link>

  <joint name="left_finger_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="left_finger"/>
    <origin xyz="0 0.0605 0.126" rpy="0 0 0"/>
  </joint>
  <link name="left_finger">
    <collision name="left_finger_pad">
      <geometry><box size="0.032 0.034 0.074"/></geometry>
    </collision>
  </link>

  <joint name="right_finger_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="right_finger"/>
    <origin xyz="0 -0.0605 0.126" rpy="0 0 0"/>
  </joint>
  <link name="right_finger">
    <collision name="right_finger_pad">
      <geometry><box size="0.032 0.034 0.074"/></geometry>
    </collision>
  </link>

  <!-- Tool centre point: on the flange axis, 0.172 m beyond the flange (UFACTORY's TCP offset for this gripper;
       the fingertips meet at about 0.174 m when closed). Same orientation as the flange: z is the approach
       direction, the fingers close along y. -->
  <joint name="tcp_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.172" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>

  <!-- ============================ wrist RealSense D435i ============================ -->
  <!-- UFACTORY's camera stand puts the D435i beside the gripper, on the flange's +x side, looking along the
       approach axis (flange +z). camera_link is the D435i body frame (x forward, y left, z up) at the depth
       origin; the colour imager is 15 mm to its left (RealSense nominal extrinsics). -->
  <joint name="camera_mount_joint" type="fixed">
    <parent link="link6"/>
    <child link="camera_mount"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="camera_mount">
    <collision name="camera_stand_and_body">
      <origin xyz="0.0575 0 0.0155" rpy="0 0 0"/>
      <geometry><box size="0.045 0.092 0.042"/></geometry>
    </collision>
  </link>

  <joint name="camera_link_joint" type="fixed">
    <parent link="camera_mount"/>
    <child link="camera_link"/>
    <origin xyz="0.06746 -0.0175 0.0237" rpy="3.14159265359 -1.5707963268 0"/>
  </joint>
  <link name="camera_link"/>

  <joint name="camera_depth_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_depth_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963268 0 -1.5707963268"/>
  </joint>
  <link name="camera_depth_optical_frame"/>

  <joint name="camera_color_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_color_frame"/>
    <origin xyz="0 0.015 0" rpy="0 0 0"/>
  </joint>
  <link name="camera_color_frame"/>

  <joint name="camera_color_optical_joint" type="fixed">
    <parent link="camera_color_frame"/>
    <child link="camera_color_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963268 0 -1.5707963268"/>
  </joint>
  <link name="camera_color_optical_frame"/>

</robot>
