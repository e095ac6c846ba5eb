"""dream-bt's robot model: Ranger Mini 3.0 + xArm6 + gripper + wrist D435i, with kinematics and collisions."""

from drivers.robot.model import Box, RobotModel, RobotModelError

__all__ = ["Box", "RobotModel", "RobotModelError"]
