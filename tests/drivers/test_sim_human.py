"""The human who relocates the target: after it was first seen, out of the robot's view; or at set times; or never."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import JointTrajectory
from drivers.sim import SimConfig, Simulator
from drivers.sim.scene import HumanSpec, parse_scene

ROOM = """size: [8, 8]
start: [2.6, 4.0, 0]
furniture:
  - {name: t1, type: table, size: [1.2, 0.7, 0.75], pose: [3.8, 4.0, 90]}
  - {name: t2, type: table, size: [1.2, 0.7, 0.75], pose: [1.0, 7.2, 0]}
  - {name: t3, type: counter, size: [1.6, 0.6, 0.9], pose: [6.5, 0.4, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: t1, at: [3.7, 4.0]}
  - {name: apple, shape: sphere, size: [0.075], colour: red, on: t2, at: [1.0, 7.2]}
human: {target: orange, mode: after_seen, count: 1, delay_s: 1.0}
"""


def look_at_table(sim: Simulator) -> None:
    """Raise the wrist camera to 1.1 m, looking 35° down (IK on the camera frame), and wait until there."""
    a = math.radians(35)
    z = np.array([math.cos(a), 0.0, -math.sin(a)])
    x = np.array([0.0, -1.0, 0.0])
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = x, np.cross(z, x), z, (0.25, 0.0, 1.1)
    q0 = sim.robot.arm.joint_state().positions
    q1 = sim.model.ik(t, frame="camera", q0=q0, in_robot_base=True)
    assert q1 is not None
    dur = float(np.max(np.abs(q1 - q0))) + 0.2
    sim.robot.arm.execute(JointTrajectory(np.array([0.0, dur]), np.vstack([q0, q1])))
    sim.step(dur + 0.1)


def make(spec: HumanSpec | None = None) -> Simulator:
    return Simulator(parse_scene(ROOM, "room.yaml"), seed=0, config=SimConfig(width=64, height=48, human=spec))


def test_relocates_once_after_first_seen_and_out_of_view() -> None:
    sim = make()
    look_at_table(sim)
    sim.step(0.2)
    human = sim.human
    assert human.first_seen is not None, "the robot should see the orange"
    sim.step(3.0)  # the orange stays in view: the human waits
    assert sim.ground_truth.relocations() == []
    start = sim.ground_truth.object_pose("orange")[:3, 3].copy()
    for _ in range(40):  # turn away
        sim.robot.base.set_velocity(0.0, 0.0, 0.8)
        sim.step(0.1)
    sim.robot.base.stop()
    sim.step(1.0)
    moves = sim.ground_truth.relocations()
    assert len(moves) == 1
    mv = moves[0]
    assert mv.name == "orange" and mv.from_support == "t1" and mv.to_support in ("t2", "t3")
    assert mv.time >= human.first_seen + 1.0
    now = sim.ground_truth.object_pose("orange")[:3, 3]
    assert np.linalg.norm(now - start) > 1.0
    assert sim.ground_truth.object_support("orange") == mv.to_support
    top = {"t2": 0.75, "t3": 0.9}[mv.to_support]
    assert now[2] == pytest.approx(top + 0.0375)
    assert np.linalg.norm(now[:2] - sim.ground_truth.object_pose("apple")[:2, 3]) > 0.08  # a free spot
    # once only
    look_at_table(sim)
    sim.step(10.0)
    assert len(sim.ground_truth.relocations()) == 1


def test_never_and_at_times() -> None:
    sim = make(HumanSpec(mode="never"))
    look_at_table(sim)
    sim.step(5.0)
    assert sim.ground_truth.relocations() == []
    sim = make(HumanSpec(target="orange", mode="at_times", times=(2.0, 6.0)))
    sim.step(2.5)  # the default camera looks at the floor: the orange is out of view
    assert len(sim.ground_truth.relocations()) == 1
    assert sim.ground_truth.relocations()[0].time >= 2.0
    sim.step(4.0)
    assert len(sim.ground_truth.relocations()) == 2


def test_does_not_take_the_object_out_of_the_gripper() -> None:
    sim = make(HumanSpec(target="orange", mode="at_times", times=(0.5,)))
    sim.world.objects["orange"].held = True  # as if grasped
    sim.step(2.0)
    assert sim.ground_truth.relocations() == []


def test_a_run_relocates_the_object_of_its_task_not_the_scene_files() -> None:
    from drivers.sim.human import relocating
    from drivers.sim.scene import load_scene

    scene = load_scene("S1")
    assert scene.human.target == "orange"
    human, note = relocating(scene, "apple", 2)
    assert (human.target, human.mode, human.count, human.delay_s, note) == ("apple", "after_seen", 2, 3.0, "")
    assert relocating(scene, "apple", 0)[0].mode == "never"
    unknown, note = relocating(scene, "unicorn", 1)
    assert unknown.mode == "never" and "no object called 'unicorn'" in note
