"""Where the wrist camera looks: the arm configurations that pitch it below the horizon and turn it aside.

Checked with the project's xArm6 model (forward kinematics of the camera's mount), not with the simulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.camera_view import camera_pitch, look_configuration, robot_model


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
