"""Manipulation skills: grasping and placing, and the arm motion they use.

Arm motion (one concept per module):

* `skills.manipulation.collision`: the arm's self collision and contact with obstacle boxes, one Pinocchio call.
* `skills.manipulation.ik`: collision-free inverse kinematics of a TCP pose, nearest the current configuration.
* `skills.manipulation.joint_planner`: collision-free joint paths (direct segment, else OMPL's RRTConnect).
* `skills.manipulation.cartesian`: the TCP's straight line for the final approach and descent.
* `skills.manipulation.timing`: time-optimal, jerk-limited trajectories with ruckig.
* `skills.manipulation.scene_boxes`: the memory's points as obstacle boxes, with the floor.
* `skills.manipulation.arm_motion`: the facade the leaves use.

Grasping and placing: `skills.manipulation.grasp` (the heuristic grasp), `skills.manipulation.object_cloud`, and
the placement module beside them.
"""
