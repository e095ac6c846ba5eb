"""LookAround on the simulator: a full sweep fills the memory all around the base, and a halt stops the base.

Narrative tests in the py_trees style: the leaf ticks in a small tree on a simulated session (160 x 120 camera to
keep them quick); ground truth is read only to check what happened.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
import pytest

from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import sim_session, true_base_pose
from drivers.interfaces import Robot
from skills.sweep import Sweep, SweepPhase

pytestmark = pytest.mark.slow


def test_a_full_sweep_sees_all_four_quadrants_around_the_base() -> None:
    # Given the robot in S1, its camera at the start pose's 40° and its memory empty
    session = sim_session("S1", seed=0, human="never", width=160, height=120)
    base = true_base_pose(session)
    # When it looks around in one quick raised turn (the floor turn skipped, to keep the test short)
    run = tick_leaf('<LookAround floor_speed="0" look_speed="1.0"/>', session, budget_s=20)
    # Then it succeeded after one full turn with the camera raised
    assert run.status == "SUCCESS", run.message
    assert any("looking around at 15°: 3" in f for f in run.feedback), run.feedback
    assert run.robot_time_s < 10
    # And the memory holds voxels in every quadrant around the base, near and far
    positions = session.memory.voxels.positions(session.memory.voxels.slots)
    angles = np.arctan2(positions[:, 1] - base.y, positions[:, 0] - base.x)
    quadrants = np.floor((angles + math.pi) / (math.pi / 2)).astype(int) % 4
    counts = np.bincount(quadrants, minlength=4)
    assert (counts > 500).all(), f"voxels per quadrant: {counts.tolist()}"
    # And the base turned in place
    after = true_base_pose(session)
    assert math.hypot(after.x - base.x, after.y - base.y) < 0.05


def test_halting_the_sweep_stops_the_base_within_one_tick() -> None:
    # Given the robot turning in a look-around that a Timeout halts after 3 s (ForceSuccess keeps the run going,
    # so the runner does not stop the robot itself)
    session = sim_session("S1", seed=0, human="never", width=160, height=120)
    tree = '<ForceSuccess><Timeout msec="3000"><LookAround floor_speed="1.0"/></Timeout></ForceSuccess>'
    run = tick_leaf(tree, session, budget_s=10)
    assert run.status == "SUCCESS", run.message
    assert any("looking around at 40°" in f for f in run.feedback), run.feedback
    # When one more tick of robot time passes
    heading = true_base_pose(session).theta
    session.step(0.1)
    # Then the base is still: the halt stopped it, not the command timeout
    velocity = session.robot.base.velocity()
    assert abs(velocity.wz) < 1e-6 and abs(velocity.vx) < 1e-6
    assert abs(true_base_pose(session).theta - heading) < 1e-6


def test_a_sweep_phase_needs_a_positive_speed() -> None:
    robot = cast(Robot, None)  # the phases are checked before any device is touched
    with pytest.raises(ValueError, match="speed > 0"):
        Sweep(robot, [SweepPhase(15.0, 0.0, math.pi)])
    with pytest.raises(ValueError, match="at least one phase"):
        Sweep(robot, [])
