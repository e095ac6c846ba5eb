"""LookAround on the simulator: a full sweep fills the memory all around the base, a sweep that sees the query ends
there (but not for a look-alike at a rejected place), and a halt stops the base.

Narrative tests in the py_trees style: the leaf ticks in a small tree on a simulated session (160 x 120 camera to
keep them quick); ground truth is read only to check what happened.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import cast

import numpy as np
import pytest

from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import sim_session, true_base_pose, true_position
from drivers.interfaces import Robot
from skills.config import NavigationConfig
from skills.sweep import Sweep, SweepPhase, covering_sector, sector_look_phases
from skills.target import Target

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


CORNER_CUP = """\
name: corner_cup
description: "a closed 3 x 3 m room, a cup on a table to the robot's front left"
size: [3, 3]
start: [1.5, 1.2, 90]
walls: []
furniture:
  - {name: table_1, type: table, size: [0.6, 0.6, 0.75], pose: [0.6, 2.1, 0]}
containers: []
objects:
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: white, on: table_1, at: [0.6, 2.1]}
human: {target: cup, mode: never}
"""


def test_a_sweep_that_sees_the_query_ends_there_and_writes_the_target(tmp_path: Path) -> None:
    # Given the robot in a small room, a cup on a table 50° to its left, its memory empty
    scene = tmp_path / "corner_cup.yaml"
    scene.write_text(CORNER_CUP)
    session = sim_session(str(scene), seed=0, human="never", width=160, height=120)
    cup = true_position(session, "cup")
    # When it looks around for the cup in one raised turn (a full turn takes about 13 s at 0.5 rad/s)
    run = tick_leaf('<LookAround query="cup" target="{t}" floor_speed="0"/>', session, budget_s=20)
    # Then it stopped turning as soon as two frames showed the cup, long before the turn was done
    assert run.status == "SUCCESS", run.message
    assert any(f.startswith("saw cup") for f in run.feedback), run.feedback
    assert run.robot_time_s < 7.0, run.robot_time_s
    assert abs(session.robot.base.velocity().wz) < 1e-6
    # And it wrote where the cup is
    found = run.outputs["t"]
    assert math.dist(found.position, cup) < 0.3, f"found {found}, the cup is at {cup}"


def test_a_sweep_passes_over_a_look_alike_at_a_rejected_place(tmp_path: Path) -> None:
    # Given the same room, and a previous target of the cup that was judged gone from where the cup stands
    scene = tmp_path / "corner_cup.yaml"
    scene.write_text(CORNER_CUP)
    session = sim_session(str(scene), seed=0, human="never", width=160, height=120)
    cup = true_position(session, "cup")
    gone = Target("cup", (cup[0], cup[1], cup[2])).rejecting((cup[0], cup[1]))
    # When it looks around for the cup with that target
    run = tick_leaf('<LookAround query="cup" target="{t}" floor_speed="0"/>', session, inputs={"t": gone}, budget_s=20)
    # Then it turned all the way round, and found nothing: what stands at a rejected place is not the target
    assert run.status == "SUCCESS", run.message
    assert run.robot_time_s > 12.0, run.robot_time_s
    assert run.outputs["t"] is gone


def test_the_sector_worth_a_look_is_the_narrowest_that_holds_most_of_what_is_left_to_see() -> None:
    # Given unknown cells ahead-left of the base only (headings 30° to 120°), and a few stray ones behind it
    rng = np.random.default_rng(0)
    angles = np.radians(rng.uniform(30.0, 120.0, 400))
    ranges = rng.uniform(0.6, 3.0, 400)
    ahead = np.column_stack([1.0 + ranges * np.cos(angles), 2.0 + ranges * np.sin(angles)])
    behind = np.array([[1.0 - 2.0, 2.0], [1.0, 2.0 - 2.0]])
    # When the sector is chosen
    sector = covering_sector(np.vstack([ahead, behind]), (1.0, 2.0), coverage=0.9)
    # Then it is about that wedge: centred near 75°, 90-100° wide, the strays left out
    assert sector is not None
    centre, width = sector
    assert abs(math.degrees(centre) - 75.0) <= 10.0
    assert math.radians(70.0) <= width <= math.radians(110.0)
    # And the sweep over it turns no more than its width per phase, the raised turn coming back
    phases = sector_look_phases(NavigationConfig(), centre, width)
    assert [p.span for p in phases] == [width, width] and [p.direction for p in phases] == [1.0, -1.0]
    # And cells all round, or none, mean a full turn
    around = np.column_stack([np.cos(np.linspace(0, 2 * math.pi, 72)), np.sin(np.linspace(0, 2 * math.pi, 72))])
    assert covering_sector(around, (0.0, 0.0)) is None
    assert covering_sector(np.zeros((0, 2)), (0.0, 0.0)) is None
