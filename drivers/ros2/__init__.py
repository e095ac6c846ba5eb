"""The ROS 2 backend's drivers: the ``drivers.interfaces`` protocols over standard ROS 2 messages.

One concept per module (docs/ros2.md lists the topics, QoS and what is still to come):

* `drivers.ros2.config`: topic names, frame ids, QoS profiles and timeouts, read from ``topics.yaml``;
* `drivers.ros2.node`: one rclpy node with its executor on a background thread, topic activity and the
  start-up wait that names the topics that stayed silent, and the ROS clock;
* `drivers.ros2.messages`: conversions between ROS messages and numpy arrays or the interfaces' data classes;
* `drivers.ros2.base`: the Ranger Mini (``geometry_msgs/Twist`` out, ``nav_msgs/Odometry`` in, a watchdog);
* `drivers.ros2.camera`: the wrist D435i (colour, aligned depth and camera info, synchronised by stamp);
* `drivers.ros2.slam`: pose estimates, keyframes and pose-graph updates from RTAB-Map's odometry and graph path;
* `drivers.ros2.arm`: the xArm6 through a ros2_control joint trajectory controller;
* `drivers.ros2.xarm_sdk`: the xArm6 and its gripper directly through ``xarm-python-sdk`` (no ROS).

Importing this package loads nothing of ROS: each module imports rclpy or the message packages itself, so
that the SDK backend (`drivers.ros2.xarm_sdk`) works where ROS 2 is absent.
"""
