# dream-bt's ROS 2 backend: topic names, frame ids, QoS profiles and timeouts (drivers/ros2/config.py reads it).
# The defaults are those of the drivers the robot runs. Copy this file to change what differs; a key left out
# keeps its default. Topic names are absolute. QoS: reliability reliable|best_effort, durability
# volatile|transient_local, depth = keep-last history. A best-effort subscription matches reliable and
# best-effort publishers alike, so the sensor streams are subscribed best-effort. No /tf is read (the tf2
# message wheels are not on PyPI): every pose comes from a message's own header and pose (docs/ros2.md).

node_name: dream_bt
startup_timeout_s: 5.0 # a subscribed topic silent this long at start-up is reported by name
use_sim_time: false # true: robot time follows /clock (dream-bt sim-node --rate other than 1 publishes it)
perception_hz: 5.0 # frames integrated into the memory per second, off the tick thread (the paper's SLAM rate)

frames:
  map: map # RTAB-Map's map_frame_id
  odom: odom # RTAB-Map's odom_frame_id, and the Ranger's odom_frame
  base: base_link # RTAB-Map's frame_id, and the Ranger's base_frame
  camera: camera_color_optical_frame # realsense2_camera: <camera_name>_color_optical_frame

base: # AgileX ranger_ros2 (ranger_base): subscribes /cmd_vel, publishes /odom
  cmd_vel:
    name: /cmd_vel
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  odom:
    name: /odom
    qos: { reliability: best_effort, durability: volatile, depth: 5 }
  command_timeout_s: 0.5 # the watchdog sends zero velocity when no command came for this long
  watchdog_hz: 20.0
  odom_timeout_s: 0.5 # odometry older than this while driving is a lost base
  max_vx: 0.8
  max_vy: 0.5
  max_wz: 1.0
  stall_timeout_s: 0.6 # a base slower than stall_fraction of a command pushed this long is blocked (CollisionStop)
  stall_fraction: 0.25

camera: # realsense2_camera 4.x, rs_launch.py with align_depth.enable:=true (namespace camera, name camera)
  color:
    name: /camera/camera/color/image_raw
    qos: { reliability: best_effort, durability: volatile, depth: 5 }
  depth: # 16UC1 in millimetres (realsense2_camera) or 32FC1 in metres
    name: /camera/camera/aligned_depth_to_color/image_raw
    qos: { reliability: best_effort, durability: volatile, depth: 5 }
  info:
    name: /camera/camera/color/camera_info
    qos: { reliability: best_effort, durability: volatile, depth: 5 }
  rate_hz: 15.0
  sync_tolerance_s: 0.015 # colour and depth whose stamps differ by more are not one frame
  stale_after_s: 0.5 # no new frame for this long: latest_frame() raises SensorDropout
  frames_kept: 600 # frame id -> stamp and camera mount, for SLAM's estimates and keyframes
  max_depth_m: 10.0 # depth beyond this is invalid (0.0); 0 keeps every finite positive value

slam: # rtabmap_ros (rtabmap.launch.py, namespace rtabmap)
  pose: # the base pose in the odom frame (a pose in the map frame is used as it is)
    name: /rtabmap/odom
    qos: { reliability: best_effort, durability: volatile, depth: 50 }
  pose_type: odometry # odometry (nav_msgs/Odometry) or pose_stamped (geometry_msgs/PoseStamped)
  path: # the optimised poses of the graph's nodes in the map frame, stamped with their frames' stamps
    name: /rtabmap/mapPath
    qos: { reliability: reliable, durability: volatile, depth: 1 }
  pose_frame: base # which frame the poses are of: base (RTAB-Map frame_id: base_link) or camera (optical)
  keyframe_tolerance_s: 0.015 # a path pose belongs to the camera frame whose stamp is this close
  history_s: 30.0 # odometry kept for estimates of earlier frames
  max_extrapolation_s: 0.2 # a frame newer than the newest pose by more has no estimate yet
  moved_m: 0.001 # a keyframe moved by more than this (or moved_rad) is in a pose-graph update
  moved_rad: 0.002
  loop_closure_min_keyframes: 5 # an update moving this many keyframes ...
  loop_closure_min_shift_m: 0.05 # ... one of them by this much, is a loop closure

arm: # xarm_ros2 (xarm_controller: xarm6_traj_controller, a ros2_control JointTrajectoryController)
  joint_states:
    name: /xarm/joint_states
    qos: { reliability: best_effort, durability: volatile, depth: 10 }
  trajectory:
    name: /xarm6_traj_controller/joint_trajectory
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  joint_names: [joint1, joint2, joint3, joint4, joint5, joint6]
  start_tolerance_rad: 0.05 # a trajectory's first point this far from the joint state is refused
  goal_tolerance_rad: 0.02 # the last point must be reached this closely ...
  goal_time_s: 1.0 # ... within this long after the trajectory's duration
  state_timeout_s: 0.5 # a joint state older than this is a lost arm
  history_s: 5.0 # joint states kept, to place the wrist camera at each frame's stamp

gripper: # xarm_ros2's xarm_gripper_traj_controller (one joint, drive_joint: 0 open .. closed_position closed)
  joint_states:
    name: /xarm/joint_states
    qos: { reliability: best_effort, durability: volatile, depth: 10 }
  trajectory:
    name: /xarm_gripper_traj_controller/joint_trajectory
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  joint_name: drive_joint
  closed_position: 0.85 # drive_joint when closed; open is 0 (the opening is linear in between)
  speed_mps: 0.1 # the fingers' speed a command is timed for
  tolerance_m: 0.002 # the target reached this closely: done
  stall_s: 0.3 # fingers still this long short of the target: stalled on an object (succeeded)
  state_timeout_s: 0.5

sim_perception: # dream-bt sim-node's perception sidecar (docs/ros2.md), read only by --models sim
  instance_ids: # mono16 instance-id images, stamped as the colour images
    name: /dream_bt/sim/instance_ids
    qos: { reliability: best_effort, durability: volatile, depth: 5 }
  labels: # std_msgs/String, JSON {"instances": {"id": {"name": ..., "kind": ...}}}, latched
    name: /dream_bt/sim/instance_labels
    qos: { reliability: reliable, durability: transient_local, depth: 1 }

monitor: # the executive's own topics (docs/ros2.md: Monitoring and commands)
  state: # std_msgs/String, JSON: the tick, robot time, each node's status, the running leaves' feedback
    name: /dream_bt/state
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  map: # nav_msgs/OccupancyGrid of the memory's grid: obstacle 100, free 0, unknown -1
    name: /dream_bt/map
    qos: { reliability: reliable, durability: transient_local, depth: 1 }
  plan: # nav_msgs/Path: the running Navigate/Explore leaf's waypoints ahead
    name: /dream_bt/plan
    qos: { reliability: reliable, durability: volatile, depth: 1 }
  result: # std_msgs/String, JSON: each task's result (dream-bt serve)
    name: /dream_bt/result
    qos: { reliability: reliable, durability: transient_local, depth: 10 }
  instruction: # std_msgs/String: an instruction, as dream-bt run takes it (dream-bt serve)
    name: /dream_bt/instruction
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  cancel: # std_msgs/Empty: stop the running task (dream-bt serve)
    name: /dream_bt/cancel
    qos: { reliability: reliable, durability: volatile, depth: 10 }
  state_hz: 4.0 # wall-clock rate of the state and plan
  map_hz: 1.0 # wall-clock rate of the map

xarm: # the xArm6 and gripper through xarm-python-sdk (drivers/ros2/xarm_sdk.py), no ROS involved
  ip: 192.168.1.185
  mode: servo # servo: set_servo_angle_j in mode 1; velocity: vc_set_joint_velocity in mode 4
  servo_rate_hz: 100.0
  velocity_gain: 2.0 # velocity mode: 1/s of position error added to the trajectory's velocity
  start_tolerance_rad: 0.05
  gripper_speed: 3000 # r/min, the SDK's unit
  gripper_max_pulse: 850 # the SDK's fully open position; 0 is closed
  gripper_tolerance_m: 0.002
  gripper_stall_s: 0.3 # fingers still this long short of the target: stalled on an object (succeeded)
