"""Where the wrist camera looks: the arm configurations that pitch it below the horizon and turn it aside.

Checked with the project's xArm6 model (forward kinematics of the camera's mount), not with the simulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import Pose2D
from skills.camera_view import camera_pitch, look_configuration, robot_model, yaw_towards


def _camera_yaw(q: np.ndarray) -> float:
    """Degrees to the left of the base's heading that the camera's optical axis points."""
    axis = robot_model().camera_pose_in_base(q)[:3, 2]
    return math.degrees(math.atan2(float(axis[1]), float(axis[0])))


@pytest.mark.parametrize("pitch", [-10.0, 15.0, 40.0])
def test_the_camera_looks_at_the_pitch_asked_for_straight_ahead(pitch: float) -> None:
    q = look_configuration(pitch)
    assert camera_pitch(q) == pytest.approx(pitch, abs=0.01)
    assert _camera_yaw(q) == pytest.approx(0.0, abs=0.01)


def test_the_arm_turns_the_camera_aside_without_changing_its_pitch() -> None:
    # At the docking point, when the base cannot turn to face the target, the arm's vertical joint turns the camera
    for yaw in (-60.0, 30.0, 85.0):
        q = look_configuration(15.0, yaw)
        assert _camera_yaw(q) == pytest.approx(yaw, abs=0.01)
        assert camera_pitch(q) == pytest.approx(15.0, abs=0.01)
    with pytest.raises(ValueError, match="outside the arm's joint limits"):
        look_configuration(15.0, 400.0)


@pytest.mark.parametrize("point", [(2.0, 0.0), (1.0, 1.0), (0.3, 0.8), (0.5, -0.5), (-1.0, 1.0)])
def test_turned_towards_a_point_the_cameras_view_passes_through_it(point: tuple[float, float]) -> None:
    # Within the focus radius Navigate turns the camera to the target wherever the path heads. The arm turns about
    # joint 1, behind the camera: the bearing from the base's centre would leave a point beside the base off the
    # view's centre line (0.3 m to the left and 0.8 m ahead needs 78°, not the bearing's 69°).
    base = Pose2D(1.0, 2.0, math.radians(30.0))
    c, s = math.cos(base.theta), math.sin(base.theta)
    world = (base.x + c * point[0] - s * point[1], base.y + s * point[0] + c * point[1])
    yaw = yaw_towards(base, world)
    camera = robot_model().camera_pose_in_base(look_configuration(15.0, yaw))
    forward = camera[:2, 2] / np.linalg.norm(camera[:2, 2])
    to_point = np.asarray(point) - camera[:2, 3]
    assert float(forward[0] * to_point[1] - forward[1] * to_point[0]) == pytest.approx(0.0, abs=1e-3)  # on the line
    assert float(forward @ to_point) > 0.0  # and ahead of the camera
    assert abs(yaw) >= abs(math.degrees(math.atan2(point[1], point[0])))  # the joint stands ahead of the centre
