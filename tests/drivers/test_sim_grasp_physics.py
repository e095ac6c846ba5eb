"""The gripper pushes, tips and knocks off what it runs into; grasps off the centre slip; the rear basket carries.

The arm is driven directly with joint trajectories (IK on straight Cartesian lines, top-down), in front of a desk
whose top (0.75 m) and near edge the arm reaches from the start pose.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import JointTrajectory, MotionState
from drivers.sim import SimConfig, Simulator
from drivers.sim.grasping import GraspConfig, SlipConfig, draw_slip, grasp_quality
from drivers.sim.landing import ROBOT_BASKET
from drivers.sim.scene import parse_scene

# The base stands at (1, 3) facing +x; the desk's near edge is 0.46 m ahead, its -y edge 0.15 m to the right.
# Every object starts at the back of the desk, out of reach; a test brings the ones it needs to the front.
DESK = """size: [6, 6]
start: [1.0, 3.0, 0]
furniture:
  - {name: desk, type: table, size: [0.6, 1.0, 0.75], pose: [1.76, 3.35, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: desk, at: [1.98, 3.0]}
  - {name: bottle, shape: cylinder, size: [0.065, 0.22], colour: green, on: desk, at: [1.98, 3.2]}
  - {name: sponge, shape: box, size: [0.09, 0.06, 0.03], colour: yellow, on: desk, at: [1.98, 3.4]}
human: {mode: never}
"""

DESK_TOP = 0.75
DOWN = np.diag([1.0, -1.0, -1.0])  # TCP z pointing down, fingers closing along the base's y
HIGH = 0.85  # the highest a top-down TCP reaches over the desk's front


def make(seed: int = 0) -> Simulator:
    return Simulator(parse_scene(DESK, "desk.yaml"), seed=seed, config=SimConfig(width=32, height=24))


@pytest.fixture()
def sim() -> Simulator:
    return make()


def tcp_target(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = DOWN
    t[:3, 3] = (x, y, z)
    return t


def run_arm(sim: Simulator, times: list[float], qs: list[np.ndarray]) -> MotionState:
    sim.execute_arm(JointTrajectory(np.array(times), np.array(qs)))
    while not sim.arm_status().done:
        sim.step(0.05)
    return sim.arm_status().state


def go(sim: Simulator, p: tuple[float, float, float]) -> MotionState:
    """A joint-space move to a top-down TCP pose in the base frame."""
    q0 = sim.arm_state().positions
    q1 = sim.model.ik(tcp_target(*p), in_robot_base=True, q0=q0, collision_free=True)
    assert q1 is not None, p
    return run_arm(sim, [0.0, float(np.max(np.abs(q1 - q0))) + 0.2], [q0, q1])


Point = tuple[float, float, float]


def line(sim: Simulator, a: Point, b: Point, speed: float = 0.1) -> MotionState:
    """A straight Cartesian TCP line (IK every 2 cm) at `speed` m/s, in the base frame."""
    n = max(1, math.ceil(math.dist(a, b) / 0.02))
    qs, times = [sim.arm_state().positions], [0.0]
    for k in range(1, n + 1):
        p = np.add(a, np.subtract(b, a) * k / n)
        q = sim.model.ik(tcp_target(*p), in_robot_base=True, q0=qs[-1], collision_free=True)
        assert q is not None, p
        times.append(times[-1] + max(float(np.max(np.abs(q - qs[-1]))), math.dist(a, b) / n / speed))
        qs.append(q)
    return run_arm(sim, times, qs)


def place(sim: Simulator, name: str, bx: float, by: float) -> None:
    """Put an object upright on the desk at (bx, by) in the base frame."""
    p = sim.true_base_pose()
    pose = np.eye(4)
    pose[:3, 3] = (p.x + bx, p.y + by, DESK_TOP + sim.world.objects[name].spec.extents[2] / 2)
    sim.world.move_object(name, pose, "desk")


def in_base(sim: Simulator, name: str) -> np.ndarray:
    """An object's pose in the base frame."""
    return np.linalg.inv(sim.T_world_base()) @ sim.ground_truth.object_pose(name)


def kinds(sim: Simulator, name: str) -> list[str]:
    return [e.kind for e in sim.events if e.detail.startswith(name)]


def settle_gripper(sim: Simulator) -> None:
    for _ in range(40):
        sim.step(0.05)
        if sim.robot.gripper.status().done:
            return


def close_in_steps(sim: Simulator, step: float = 0.005) -> list[float]:
    """Close in 5 mm steps until the width stops changing (the paper's procedure)."""
    g = sim.robot.gripper
    widths = [g.width()]
    while True:
        g.move_to(max(0.0, g.width() - step))
        settle_gripper(sim)
        widths.append(g.width())
        if widths[-2] - widths[-1] < 0.001 or widths[-1] <= 0.0:
            return widths


def two_stage_grasp(sim: Simulator, name: str, bx: float, by: float, dx: float = 0.0) -> None:
    """Pre-grasp above the object, straight down with open fingers, close in steps (the DREAM pickup)."""
    z = float(in_base(sim, name)[2, 3])
    assert go(sim, (0.35, 0.0, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.35, 0.0, HIGH), (bx + dx, by, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (bx + dx, by, HIGH), (bx + dx, by, z)) is MotionState.SUCCEEDED
    close_in_steps(sim)


# ------------------------------------------------------------------ contact


def test_a_careless_sideways_approach_at_grasp_height_pushes_the_object_along(sim: Simulator) -> None:
    place(sim, "sponge", 0.52, 0.05)
    z = DESK_TOP + 0.015
    assert go(sim, (0.35, -0.10, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.35, -0.10, HIGH), (0.52, -0.10, z)) is MotionState.SUCCEEDED
    assert sim.events == []  # nothing touched on the way
    assert line(sim, (0.52, -0.10, z), (0.52, 0.10, z)) is MotionState.SUCCEEDED  # sideways through it
    assert kinds(sim, "sponge")[0] == "pushed"
    p = in_base(sim, "sponge")
    assert p[1, 3] > 0.05 + 0.04  # it went ahead of the finger that pushed it
    assert abs(p[0, 3] - 0.52) < 0.01 and p[2, 3] == pytest.approx(DESK_TOP + 0.015)  # slid on the desk
    assert sim.ground_truth.object_support("sponge") == "desk"


def test_a_tall_bottle_hit_above_its_centre_of_mass_tips_over(sim: Simulator) -> None:
    place(sim, "bottle", 0.52, 0.0)
    assert go(sim, (0.35, -0.13, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.35, -0.13, HIGH), (0.52, -0.13, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.52, -0.13, HIGH), (0.52, 0.05, HIGH)) is MotionState.SUCCEEDED  # the pads 11-18 cm up
    assert "tipped" in kinds(sim, "bottle")
    p = in_base(sim, "bottle")
    assert abs(p[2, 2]) < 1e-6  # its axis lies flat
    assert p[2, 3] == pytest.approx(DESK_TOP + 0.065 / 2)  # on its side on the desk
    assert p[1, 3] > 0.10  # it fell away from the push, about its far edge
    assert sim.ground_truth.object_support("bottle") == "desk"


def test_an_object_pushed_past_the_desk_edge_falls_to_the_floor(sim: Simulator) -> None:
    place(sim, "orange", 0.52, -0.10)  # 5 cm from the desk's -y edge
    z = DESK_TOP + 0.0375
    assert go(sim, (0.35, 0.08, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.35, 0.08, HIGH), (0.52, 0.08, z)) is MotionState.SUCCEEDED
    assert line(sim, (0.52, 0.08, z), (0.52, -0.14, z)) is MotionState.SUCCEEDED
    assert kinds(sim, "orange")[:2] == ["pushed", "fell"]
    assert sim.ground_truth.object_support("orange") == "floor"
    p = in_base(sim, "orange")
    assert p[2, 3] == pytest.approx(0.0375)
    assert p[1, 3] < -0.15  # beyond the edge, where it rolled off


def test_a_vertical_descent_straddling_the_object_touches_nothing_and_the_grasp_holds(sim: Simulator) -> None:
    place(sim, "orange", 0.52, 0.05)
    two_stage_grasp(sim, "orange", 0.52, 0.05)
    assert [e.kind for e in sim.events] == ["grasp"]
    assert sim.ground_truth.held_object() == "orange"
    assert sim.robot.gripper.width() == pytest.approx(0.074)
    assert line(sim, (0.52, 0.05, DESK_TOP + 0.0375), (0.52, 0.05, HIGH)) is MotionState.SUCCEEDED
    assert sim.ground_truth.held_object() == "orange"  # a centred grasp does not slip


def test_the_fingers_are_modelled_at_their_opening_so_a_half_closed_gripper_knocks_the_object(sim: Simulator) -> None:
    place(sim, "orange", 0.52, 0.05)
    sim.robot.gripper.move_to(0.04)  # narrower than the orange
    settle_gripper(sim)
    assert go(sim, (0.35, 0.0, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.35, 0.0, HIGH), (0.52, 0.05, HIGH)) is MotionState.SUCCEEDED
    assert line(sim, (0.52, 0.05, HIGH), (0.52, 0.05, DESK_TOP + 0.0375)) is MotionState.SUCCEEDED
    assert kinds(sim, "orange")[0] == "pushed"  # a pad came down on its top and shoved it aside
    assert np.hypot(*(in_base(sim, "orange")[:2, 3] - (0.52, 0.05))) > 0.03


# ------------------------------------------------------------------ slip


def test_slip_probability_is_zero_centred_and_grows_with_the_offset() -> None:
    tcp = tcp_target(0.0, 0.0, 1.0)
    grasp, slip = GraspConfig(), SlipConfig()

    def p(dx: float, dz: float = 0.0, width: float = 0.05) -> float:
        pose = np.eye(4)
        pose[:3, 3] = tcp[:3, :3] @ np.array([dx, 0.0, dz]) + tcp[:3, 3]
        return grasp_quality(pose, tcp, width, 0.086, grasp, slip).slip_probability

    assert p(0.0) == 0.0
    assert p(0.005) < p(0.01) < p(0.015) < p(0.02) == pytest.approx(slip.p_max)
    assert p(0.0, 0.01) > p(0.0, 0.005) > 0.0 and p(0.0, -0.03) == pytest.approx(slip.p_max)
    assert p(0.0, width=0.084) > p(0.0, width=0.08) > p(0.0, width=0.07) == 0.0

    def slips(dx: float) -> int:
        q = grasp_quality(np.eye(4) @ tcp_target(dx, 0.0, 1.0), tcp, 0.05, 0.086, grasp, slip)
        return sum(draw_slip("x", q, tcp[:3, 3], np.random.default_rng(s), slip) is not None for s in range(400))

    assert slips(0.0) == 0
    assert 0 < slips(0.008) < slips(0.014) < slips(0.019)


def test_an_off_centre_grasp_slips_more_often_over_seeds_and_the_gripper_width_shows_the_slip() -> None:
    slipped = {}
    for dx in (0.0, 0.016):
        slipped[dx] = []
        for seed in range(6):
            sim = make(seed)
            place(sim, "orange", 0.52, 0.05)
            two_stage_grasp(sim, "orange", 0.52, 0.05, dx=dx)
            assert sim.ground_truth.held_object() == "orange", dx  # within the tolerance: it holds at first
            held_w = sim.robot.gripper.width()
            sim.robot.gripper.move_to(0.0)  # squeeze: a slipping object lets the fingers close on
            settle_gripper(sim)
            assert sim.robot.gripper.width() == held_w  # stalled on the orange
            z = float(in_base(sim, "orange")[2, 3])
            line(sim, (0.52 + dx, 0.05, z), (0.52 + dx, 0.05, HIGH))  # lift 6 cm
            go(sim, (0.2, 0.0, HIGH))  # and carry it 0.3 m
            settle_gripper(sim)
            gone = "slipped" in kinds(sim, "orange")
            slipped[dx].append(gone)
            assert (sim.ground_truth.held_object() is None) == gone
            if gone:
                assert sim.robot.gripper.width() == 0.0  # the fingers closed on to the command: it is gone
                assert sim.ground_truth.object_support("orange") in ("desk", "floor")
                assert sim.ground_truth.object_pose("orange")[2, 3] in (
                    pytest.approx(DESK_TOP + 0.0375),
                    pytest.approx(0.0375),
                )
            else:
                assert sim.robot.gripper.width() == held_w
    assert sum(slipped[0.0]) == 0
    assert sum(slipped[0.016]) >= 2  # p = 0.61 each


# ------------------------------------------------------------------ the rear basket


def store_in_basket(sim: Simulator) -> None:
    place(sim, "orange", 0.52, 0.05)
    two_stage_grasp(sim, "orange", 0.52, 0.05)
    assert line(sim, (0.52, 0.05, DESK_TOP + 0.0375), (0.52, 0.05, HIGH)) is MotionState.SUCCEEDED
    assert go(sim, (0.10, 0.0, 0.80)) is MotionState.SUCCEEDED
    assert go(sim, (-0.22, 0.0, 0.50)) is MotionState.SUCCEEDED  # over the basket
    sim.robot.gripper.open()
    settle_gripper(sim)


def test_an_object_released_over_the_robot_basket_rides_with_the_base_and_can_be_grasped_again(sim: Simulator) -> None:
    store_in_basket(sim)
    assert sim.ground_truth.object_support("orange") == ROBOT_BASKET
    before = in_base(sim, "orange")
    assert before[:3, 3] == pytest.approx([-0.22, 0.0, 0.30 + 0.0375], abs=0.01)
    version = sim.world.layout_version
    sim.step(1.0)
    assert sim.world.layout_version == version  # a still base moves nothing
    for _ in range(20):
        sim.robot.base.set_velocity(-0.15, -0.3, 0.3)
        sim.step(0.1)
    assert sim.ground_truth.base_pose().distance_to(sim.scene.start) > 0.3
    assert in_base(sim, "orange") == pytest.approx(before, abs=1e-9)  # it rode along
    assert sim.world.layout_version > version
    b = in_base(sim, "orange")[:3, 3]
    assert line(sim, (-0.22, 0.0, 0.50), (b[0], b[1], 0.45)) is MotionState.SUCCEEDED
    assert line(sim, (b[0], b[1], 0.45), (b[0], b[1], b[2])) is MotionState.SUCCEEDED
    close_in_steps(sim)
    assert sim.ground_truth.held_object() == "orange"
    assert not any(e.kind == "pushed" for e in sim.events)


# ------------------------------------------------------------------ determinism


def whole_sequence(seed: int) -> tuple[list[str], list[bytes]]:
    sim = make(seed)
    place(sim, "orange", 0.52, -0.10)
    place(sim, "bottle", 0.52, 0.10)
    z = DESK_TOP + 0.0375
    assert go(sim, (0.35, -0.05, HIGH)) is MotionState.SUCCEEDED
    line(sim, (0.35, -0.05, HIGH), (0.52, -0.05, HIGH))
    line(sim, (0.52, -0.05, HIGH), (0.52, 0.12, HIGH))  # tips the bottle
    line(sim, (0.52, 0.12, HIGH), (0.52, 0.03, HIGH))
    line(sim, (0.52, 0.03, HIGH), (0.52, 0.03, z))
    line(sim, (0.52, 0.03, z), (0.52, -0.16, z))  # pushes the orange off the desk
    place(sim, "sponge", 0.50, -0.02)  # the setting changes between the motions: grasp the sponge
    p = in_base(sim, "sponge")[:3, 3]
    two_stage_grasp(sim, "sponge", float(p[0]), float(p[1]), dx=0.012)
    line(sim, (p[0] + 0.012, p[1], p[2]), (p[0] + 0.012, p[1], HIGH))
    events = [f"{e.time:.2f} {e.kind} {e.detail}" for e in sim.events]
    return events, [o.pose.tobytes() for o in sim.world.objects.values()]


def test_the_same_seed_and_commands_give_the_same_pushes_tips_falls_and_poses() -> None:
    a, b = whole_sequence(3), whole_sequence(3)
    assert a == b
    assert {"pushed", "fell", "tipped", "grasp"} <= {e.split()[1] for e in a[0]}
