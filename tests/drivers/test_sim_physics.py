"""Base motion and collisions, arm trajectories and collisions, grasping, holding and releasing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import CollisionStop, JointTrajectory, MotionState, Unreachable
from drivers.sim import SimConfig, Simulator
from drivers.sim.scene import HumanSpec, parse_scene

LAB = """size: [6, 6]
start: [1.0, 3.0, 0]
furniture:
  - {name: low, type: table, size: [0.8, 1.0, 0.3], pose: [1.85, 3.0, 0]}
containers:
  - {name: green bowl, type: bowl, size: [0.18, 0.07], colour: green, on: low, at: [1.65, 3.35]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: low, at: [1.65, 3.0]}
  - {name: book, shape: box, size: [0.2, 0.15, 0.03], colour: blue, on: low, at: [1.6, 2.6]}
  - {name: hot dog, shape: ellipsoid, size: [0.16, 0.045, 0.045], colour: [205, 125, 70], on: low, at: [1.75, 2.78]}
human: {mode: never}
"""

DOWN = np.diag([1.0, -1.0, -1.0])  # TCP z pointing down, fingers closing along the base's y


@pytest.fixture()
def sim() -> Simulator:
    return Simulator(parse_scene(LAB, "lab.yaml"), seed=0, config=SimConfig(width=32, height=24))


def tcp_target(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    t = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    t[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ DOWN
    t[:3, 3] = (x, y, z)
    return t


def move_arm(sim: Simulator, target_in_base: np.ndarray) -> MotionState:
    """Plan by IK, execute a straight joint-space segment, step until it ends; returns the final state."""
    q0 = sim.robot.arm.joint_state().positions
    q1 = sim.model.ik(target_in_base, q0=q0, in_robot_base=True)
    assert q1 is not None
    duration = float(np.max(np.abs(q1 - q0))) / 1.0 + 0.2
    sim.robot.arm.execute(JointTrajectory(np.array([0.0, duration]), np.vstack([q0, q1])))
    for _ in range(int(duration / 0.05) + 10):
        sim.step(0.05)
        if sim.robot.arm.status().done:
            break
    return sim.robot.arm.status().state


def to_base(sim: Simulator, x: float, y: float) -> tuple[float, float]:
    p = sim.ground_truth.base_pose()
    c, s = math.cos(p.theta), math.sin(p.theta)
    return c * (x - p.x) + s * (y - p.y), -s * (x - p.x) + c * (y - p.y)


def close_in_steps(sim: Simulator, step: float = 0.005) -> list[float]:
    """Close the gripper in 5 mm steps until the width stops changing (the paper's procedure)."""
    g = sim.robot.gripper
    widths = [g.width()]
    while True:
        g.move_to(max(0.0, g.width() - step))
        for _ in range(10):
            sim.step(0.05)
            if g.status().done:
                break
        widths.append(g.width())
        if widths[-2] - widths[-1] < 0.001 or widths[-1] <= 0.0:
            return widths


def grasp_at(sim: Simulator, name: str, dx: float = 0.0, dz: float = 0.0, yaw: float = 0.0) -> list[float]:
    p = sim.ground_truth.object_pose(name)[:3, 3]
    bx, by = to_base(sim, p[0], p[1])
    assert move_arm(sim, tcp_target(bx, by, p[2] + 0.25, yaw)) is MotionState.SUCCEEDED  # pre-grasp
    assert move_arm(sim, tcp_target(bx + dx, by, p[2] + dz, yaw)) is MotionState.SUCCEEDED
    return close_in_steps(sim)


# ------------------------------------------------------------------ base


def test_base_moves_with_velocity_commands_and_stops_on_timeout(sim: Simulator) -> None:
    base = sim.robot.base
    start = sim.ground_truth.base_pose()
    base.set_velocity(0.0, 0.3, 0.0)
    for _ in range(20):  # 2 s, commands at 10 Hz
        sim.step(0.1)
        base.set_velocity(0.0, 0.3, 0.0)
    moved = sim.ground_truth.base_pose().distance_to(start)
    assert moved == pytest.approx(0.6, abs=0.06)  # minus the acceleration ramp
    assert base.status().state is MotionState.RUNNING
    sim.step(1.5)  # no command: the watchdog stops the base
    assert base.velocity().vy == 0.0
    odo = base.odometry()
    assert math.hypot(odo.x, odo.y) == pytest.approx(sim.ground_truth.base_pose().distance_to(start), abs=0.05)


def test_base_cannot_drive_through_furniture(sim: Simulator) -> None:
    base = sim.robot.base
    with pytest.raises(CollisionStop):
        for _ in range(40):
            base.set_velocity(0.3, 0.0, 0.0)
            sim.step(0.1)
    p = sim.ground_truth.base_pose()
    assert p.x + 0.37 <= 1.45 + 1e-6  # the table's edge
    assert base.status().state is MotionState.FAILED
    assert isinstance(base.status().error, CollisionStop)
    assert any(e.kind == "base_collision" and e.detail == "low" for e in sim.ground_truth.events())
    base.set_velocity(-0.2, 0.0, 0.0)  # reported once; backing off works
    sim.step(0.5)
    assert sim.ground_truth.base_pose().x < p.x


# ------------------------------------------------------------------ arm


def test_arm_rejects_bad_trajectories(sim: Simulator) -> None:
    q = sim.robot.arm.joint_state().positions
    with pytest.raises(ValueError):
        sim.robot.arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.zeros((2, 5))))
    far = q + np.array([0, 0, 0, 0, 0, 1.0])
    with pytest.raises(Unreachable):
        sim.robot.arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.vstack([far, far])))
    with pytest.raises(Unreachable):
        sim.robot.arm.execute(JointTrajectory(np.array([0.0, 0.1]), np.vstack([q, q + 1.0])))  # too fast
    with pytest.raises(Unreachable):
        sim.robot.arm.execute(JointTrajectory(np.array([0.0, 9.0]), np.vstack([q, q + np.array([0, 0, 5.0, 0, 0, 0])])))


def test_arm_stops_before_hitting_furniture(sim: Simulator) -> None:
    bx, by = to_base(sim, 1.65, 2.8)
    state = move_arm(sim, tcp_target(bx, by, 0.15))  # 15 cm below the table top
    assert state is MotionState.FAILED
    assert isinstance(sim.robot.arm.status().error, CollisionStop)
    q = sim.robot.arm.joint_state().positions
    assert not sim.model.collides_with_boxes(q, sim.arm_obstacle_boxes())


# ------------------------------------------------------------------ gripper and grasp


def test_grasp_succeeds_and_the_gripper_stops_at_the_object(sim: Simulator) -> None:
    widths = grasp_at(sim, "orange")
    assert sim.ground_truth.held_object() == "orange"
    assert widths[-1] == pytest.approx(0.075 - 0.001, abs=1e-6)  # stalled at the orange's width
    assert widths[0] == pytest.approx(0.086)
    assert len(widths) >= 3  # it took several 5 mm steps, then no motion
    assert sim.ground_truth.object_support("orange") == "gripper"
    # the held object moves with the gripper
    bx, by = to_base(sim, 1.65, 3.0)
    assert move_arm(sim, tcp_target(bx, by, 0.6)) is MotionState.SUCCEEDED
    tcp = sim.T_world_tcp()[:3, 3]
    assert np.linalg.norm(sim.ground_truth.object_pose("orange")[:3, 3] - tcp) < 0.01
    assert sim.ground_truth.object_pose("orange")[2, 3] > 0.55


def test_grasp_of_an_elongated_object_across_its_short_axis(sim: Simulator) -> None:
    grasp_at(sim, "hot dog")
    assert sim.ground_truth.held_object() == "hot dog"
    assert sim.robot.gripper.width() == pytest.approx(0.044, abs=1e-6)


def test_grasp_across_the_long_axis_fails(sim: Simulator) -> None:
    widths = grasp_at(sim, "hot dog", yaw=math.pi / 2)  # closing along the 16 cm axis
    assert sim.ground_truth.held_object() is None
    assert widths[-1] == 0.0


@pytest.mark.parametrize(("dx", "dz"), [(0.035, 0.0), (0.0, 0.03)])
def test_grasp_off_centre_or_not_reaching_fails(sim: Simulator, dx: float, dz: float) -> None:
    widths = grasp_at(sim, "orange", dx=dx, dz=dz)
    assert sim.ground_truth.held_object() is None
    assert widths[-1] == 0.0
    assert any(e.kind == "grasp_failed" for e in sim.ground_truth.events())
    assert sim.ground_truth.object_support("orange") == "low"


def test_too_wide_object_cannot_be_grasped(sim: Simulator) -> None:
    grasp_at(sim, "book")
    assert sim.ground_truth.held_object() is None


def test_gripper_width_range(sim: Simulator) -> None:
    with pytest.raises(ValueError):
        sim.robot.gripper.move_to(0.09)
    sim.robot.gripper.move_to(0.04)
    sim.step(1.0)
    assert sim.robot.gripper.width() == pytest.approx(0.04)
    assert sim.robot.gripper.status().state is MotionState.SUCCEEDED


def release_over(sim: Simulator, x: float, y: float, z: float) -> None:
    bx, by = to_base(sim, x, y)
    assert move_arm(sim, tcp_target(bx, by, z)) is MotionState.SUCCEEDED
    sim.robot.gripper.open()
    sim.step(1.0)


def test_release_into_a_bowl(sim: Simulator) -> None:
    grasp_at(sim, "orange")
    bowl = sim.ground_truth.object_pose("green bowl")[:3, 3]
    release_over(sim, bowl[0], bowl[1], 0.5)
    assert sim.ground_truth.held_object() is None
    assert sim.ground_truth.object_support("orange") == "green bowl"
    z = sim.ground_truth.object_pose("orange")[2, 3]
    assert z == pytest.approx(0.3 + 0.01 + 0.0375, abs=1e-6)
    assert any(e.kind == "release" for e in sim.ground_truth.events())


def test_release_onto_the_table_and_to_the_floor(sim: Simulator) -> None:
    grasp_at(sim, "orange")
    release_over(sim, 1.7, 3.12, 0.5)
    assert sim.ground_truth.object_support("orange") == "low"
    assert sim.ground_truth.object_pose("orange")[2, 3] == pytest.approx(0.3 + 0.0375)
    grasp_at(sim, "orange")
    assert sim.ground_truth.held_object() == "orange"
    release_over(sim, 1.4, 3.6, 0.5)  # beside the table
    assert sim.ground_truth.object_support("orange") == "floor"
    assert sim.ground_truth.object_pose("orange")[2, 3] == pytest.approx(0.0375)


def test_human_never_moves_in_this_scene(sim: Simulator) -> None:
    sim.step(5.0)
    assert sim.ground_truth.relocations() == []
    assert isinstance(sim.cfg.human, type(None)) or sim.cfg.human == HumanSpec(mode="never")
