"""Navigate, ticked on the simulator: the robot drives to a docking point next to a target and checks on the way
that the target is still there.

Each test tells one story: a path found and followed, a corridor blocked by a crate the start view cannot see,
a target a human moved during the approach, docking points checked against the true furniture and walls, a halt,
and a target nobody can reach. The leaf sees only what the robot gives; the tests read the simulator's ground
truth (true poses, the true furniture) only to score.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from dream_bt.nodes.action_node import LeafFailure
from dream_bt.testing.leaf import LeafRun, tick_leaf
from dream_bt.testing.sim import in_slam_frame, sim_session, true_base_pose, true_position
from drivers.interfaces import Pose2D
from drivers.robot.model import LOOK_AHEAD
from drivers.sim.geometry import Rect, pose_xyz_yaw
from memory.maps2d import GridMaps
from skills.camera_view import ARM_YAW_JOINT, yaw_towards
from skills.config import NavigationConfig
from skills.leaves.navigate import FOCUS_CAMERA_YAW_DEG, Navigate
from skills.navigation.approach import ADJUSTMENTS, approach_path, pitch_towards
from skills.navigation.astar import UnreachableError
from skills.navigation.costmap import build_costmap
from skills.navigation.docking import docking_path, plan_docking
from skills.navigation.planner import PlanningMap, padded
from skills.observe import box_fully_visible
from skills.session import SimSession
from skills.target import Target

NAVIGATE = '<Navigate query="{q}" target="{t}" error_code="{why}"/>'

CORRIDOR = """
name: corridor
description: "a 6 x 3 m corridor; a crate blocks its lower half half-way; the target on a table at the far end, a
  second table behind the start"
size: [6, 3]
start: [0.9, 1.4, 180]
furniture:
  - {name: crate, type: counter, size: [0.6, 1.5, 0.9], pose: [3.0, 0.75, 0]}
  - {name: table_1, type: table, size: [0.7, 0.9, 0.75], pose: [5.6, 1.5, 0]}
  - {name: table_2, type: table, size: [0.6, 0.5, 0.75], pose: [0.4, 2.7, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: table_1, at: [5.4, 1.5]}
human: {target: orange, mode: never}
"""


@pytest.fixture
def corridor(tmp_path: Path) -> str:
    """A corridor scene whose start faces away from a crate that blocks the straight way to the target."""
    path = tmp_path / "corridor.yaml"
    path.write_text(CORRIDOR)
    return str(path)


def _mapped(scene: str, query: str) -> tuple[SimSession, Target]:
    """A session that has looked around from its start and localized `query`: (session, target)."""
    session = sim_session(scene, seed=0, human="never")
    assert tick_leaf("<LookAround/>", session, budget_s=40).status == "SUCCESS"
    run = tick_leaf(f'<Localize query="{query}" target="{{t}}"/>', session)
    assert run.status == "SUCCESS", run.message
    return session, run.outputs["t"]


@pytest.fixture(scope="module")
def s1_mapped() -> tuple[SimSession, Target]:
    """S1 after a look around from the start, with the blue mug localized (shared: the looks cost robot time)."""
    return _mapped("S1", "blue mug")


def _true_distance(session: SimSession, name: str) -> float:
    base = true_base_pose(session)
    return math.dist((base.x, base.y), true_position(session, name)[:2])


def _speed(session: SimSession) -> float:
    """The base's measured speed (m/s, and rad/s of its turn, whichever is larger)."""
    velocity = session.robot.base.velocity()
    return max(math.hypot(velocity.vx, velocity.vy), abs(velocity.wz))


def test_a_path_is_found_and_followed_to_a_docking_point_with_the_target_in_full_view(
    s1_mapped: tuple[SimSession, Target],
) -> None:
    session, target = s1_mapped

    run = tick_leaf(NAVIGATE, session, inputs={"q": "blue mug", "t": target}, budget_s=60)

    assert run.status == "SUCCESS", run.message
    assert _true_distance(session, "blue mug") <= 1.0
    seen = run.outputs["t"]
    image = session.memory.get_image(seen.image_id)
    assert image.depth is not None
    height, width = image.depth.shape[:2]
    assert seen.box is not None and box_fully_visible(seen.box, width, height)
    assert _speed(session) < 0.02
    assert _stats(run)["plans"] >= 2  # the receding horizon replanned on the way
    assert any("m to go, replan" in line for line in run.feedback)


def test_a_crate_the_start_view_cannot_see_is_driven_around(corridor: str) -> None:
    # The robot starts facing away from the target, with nothing in its memory: the straight way is planned on
    # what it sees as it goes, and the crate half-way makes it replan around it.
    session = sim_session(corridor, seed=0, human="never")
    run = tick_leaf(NAVIGATE, session, inputs={"q": "orange", "t": _literal(5.4, 1.5, 0.79)}, budget_s=60)

    assert run.status == "SUCCESS", run.message
    assert _true_distance(session, "orange") <= 1.0
    stats = _stats(run)
    assert stats["replans"] >= 3 and stats["blocked"] == 0


def test_a_target_moved_during_the_approach_is_stale(corridor: str) -> None:
    # The robot was told where the orange is (the cached target); the test plays the human who then puts it
    # on the table behind the robot. Near the far table, the frames that should show it do not.
    session = sim_session(corridor, seed=0, human="never")
    target = _literal(5.4, 1.5, 0.79)
    session.sim.world.move_object("orange", pose_xyz_yaw(0.4, 2.7, 0.7875, 0.0), "table_2")

    run = tick_leaf(NAVIGATE, session, inputs={"q": "orange", "t": target}, budget_s=60)

    assert run.status == "FAILURE" and run.error_code == "stale", run.message
    assert run.outputs["why"] == "stale"
    assert _stats(run)["stale"] == 1
    assert _true_distance(session, "orange") > 1.0  # it never got there
    # the cached place is rejected, so that Localize and Reacquire pass over it
    assert math.dist(run.outputs["t"].rejected[-1], (5.4, 1.5)) < 1e-6


def test_docking_points_are_never_inside_furniture_or_behind_a_wall(s1_mapped: tuple[SimSession, Target]) -> None:
    # Planned from wherever the robot stands (the shared session may have driven already).
    session, _ = s1_mapped
    config = NavigationConfig()
    planning = PlanningMap(session.memory, config)
    base = session.robot.slam.base_pose()
    costmap = planning.costmap(base)
    rects = session.sim.world.obstacle_rects
    checked = 0
    for query in ("blue mug", "white mug", "cup", "lemon", "banana", "green bowl", "red pepper"):
        run = tick_leaf(f'<Localize query="{query}" target="{{t}}"/>', session)
        if run.status != "SUCCESS":
            continue
        target = run.outputs["t"]
        try:
            plan = plan_docking(
                costmap, (base.x, base.y), target.xy, config, 0.25, turn_clearance=0.45, sight_height=target.position[2]
            )
        except ValueError:
            continue  # no docking point on this map yet (the floor near it unseen): nothing to check
        checked += 1
        dock = (plan.pose.x, plan.pose.y)
        truth = true_position(session, query)[:2]
        assert math.dist(dock, target.xy) <= config.docking_distance
        for rect in rects:
            # The base's centre is outside every true footprint, and the line of sight to the object crosses no
            # wall. (It keeps the inflation from every *mapped* obstacle; a table corner the camera has not seen
            # yet can be nearer than the half width: the contact then marks it, see README: simplifications.)
            assert _distance_to_rect(dock, rect) > 0.0, f"{query}: docking at {dock} is inside {rect.owner}"
            if rect.owner.startswith("wall") or not rect.owner:
                assert not _segment_hits(dock, truth, rect), f"{query}: docking at {dock} is behind a wall"
    assert checked >= 2


def test_within_the_focus_radius_the_camera_turns_to_the_target_wherever_the_path_heads(corridor: str) -> None:
    # The target stands on the table behind the start, 1.4 m away and to the right: inside the focus radius from
    # the first tick. The base turns left round it on its way to the docking point, so the target passes from its
    # right to its left. The frames of the last metres must look at it, not along the path (looking ahead, S3 #3
    # of the benchmark judged a white mug 0.3 m off its cache gone from 0.8 m).
    session = sim_session(corridor, seed=0, human="never")
    session.sim.world.move_object("orange", pose_xyz_yaw(0.4, 2.7, 0.7875, 0.0), "table_2")  # the scene's setup
    target = _literal(0.4, 2.7, 0.79)
    samples: list[tuple[float, float]] = []  # (the yaw that faces the target, the arm's yaw), deg
    step = session.step

    def step_and_sample(dt: float) -> None:
        step(dt)
        wanted = yaw_towards(session.robot.slam.base_pose(), target.xy)
        turned = session.robot.arm.joint_state().positions[ARM_YAW_JOINT] - LOOK_AHEAD[ARM_YAW_JOINT]
        samples.append((wanted, math.degrees(turned)))

    session.step = step_and_sample  # type: ignore[method-assign]
    run = tick_leaf(NAVIGATE, session, inputs={"q": "orange", "t": target}, budget_s=30)

    assert run.status == "SUCCESS", run.message
    off_to_the_side = [(wanted, turned) for wanted, turned in samples if abs(wanted) > 30.0]
    assert any(wanted < 0 for wanted, _ in off_to_the_side) and any(wanted > 0 for wanted, _ in off_to_the_side)
    # The arm follows it to either side (a re-aim waits for REAIM_YAW_DEG of change and takes 0.4 s: it lags).
    assert min(turned for _, turned in samples) < -30.0 and max(turned for _, turned in samples) > 20.0
    assert max(abs(turned) for _, turned in samples) <= FOCUS_CAMERA_YAW_DEG + 1.0


def test_halting_stops_the_base_within_one_tick(corridor: str) -> None:
    session = sim_session(corridor, seed=0, human="never")
    tree = f'<Fallback><Timeout msec="4000">{NAVIGATE}</Timeout><Sleep msec="100"/></Fallback>'

    run = tick_leaf(tree, session, inputs={"q": "orange", "t": _literal(5.4, 1.5, 0.79)}, budget_s=10)

    assert run.status == "SUCCESS"  # the Sleep after the halt: the runner did not stop the robot itself
    assert run.robot_time_s < 5.0
    before = true_base_pose(session)
    session.step(0.1)
    after = true_base_pose(session)
    assert _speed(session) < 0.02
    assert math.hypot(after.x - before.x, after.y - before.y) < 0.01


def test_a_target_inside_furniture_is_unreachable_with_the_reason(corridor: str) -> None:
    # A target given inside the crate: the robot drives until it sees the crate, then no free cell within d_m
    # sees the target, and no cell brings it nearer.
    session = sim_session(corridor, seed=0, human="never")

    run = tick_leaf(NAVIGATE, session, inputs={"q": "", "t": _literal(3.0, 0.3, 0.5)}, budget_s=30)

    assert run.status == "FAILURE" and run.error_code == "unreachable", run.message
    assert "no_path" in run.message
    assert run.outputs["why"] == "unreachable"


class _SmearedMemory:
    """The session's memory, whose 2D maps also hold a ring of obstacle cells round a point: the displaced copy of
    furniture that SLAM drift leaves on a real robot's map, boxing the base in where nothing stands."""

    def __init__(self, inner: Any, centre: tuple[float, float], radius: float) -> None:
        self.inner, self.centre, self.radius = inner, centre, radius

    def grid_maps(self, cell_size: float | None = None) -> GridMaps:
        grids = self.inner.grid_maps(cell_size)
        xy = grids.to_world(np.indices(grids.shape).reshape(2, -1).T)[:, :2]
        off = np.abs(np.hypot(xy[:, 0] - self.centre[0], xy[:, 1] - self.centre[1]) - self.radius)
        ring = (off <= grids.cell_size).reshape(grids.shape)
        return replace(grids, obstacle=grids.obstacle | ring, navigable=grids.navigable & ~ring)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def __len__(self) -> int:
        return len(self.inner)


class _SmearedSession:
    """A session whose leaves get the smeared memory (perception still feeds the real one)."""

    def __init__(self, session: SimSession, memory: _SmearedMemory) -> None:
        self.session, self.memory = session, memory

    def resources(self) -> dict[str, Any]:
        return {**self.session.resources(), "memory": self.memory}

    def step(self, dt: float) -> None:
        self.session.step(dt)

    def stop(self, reason: str) -> None:
        self.session.stop(reason)


def test_a_base_the_map_boxes_in_looks_at_the_floor_before_it_gives_up_and_drives_out(corridor: str) -> None:
    # Given the robot after a look around, its map holding a ring of obstacles 0.8 m round the base where the
    # corridor's floor is free, and a target 1.7 m away behind the base: the camera's last frames, 15° below the
    # horizon, saw no floor that near
    session = sim_session(corridor, seed=0, human="never")
    assert tick_leaf("<LookAround/>", session, budget_s=40).status == "SUCCESS"
    base = true_base_pose(session)
    smeared = _SmearedSession(session, _SmearedMemory(session.memory, (base.x, base.y), 0.8))
    # When it navigates there
    run = tick_leaf(NAVIGATE, smeared, inputs={"q": "", "t": _literal(2.4, 2.2, 0.3)}, budget_s=60)
    # Then, with no way out on the map, it turned to the target and looked at the floor once; the fresh frames
    # showed the floor free, and it drove out to the target
    assert _stats(run)["floor_looks"] == 1, run.message
    assert any("looking at the floor" in line for line in run.feedback)
    assert run.status == "SUCCESS", run.message
    end = true_base_pose(session)
    assert math.dist((end.x, end.y), (2.4, 2.2)) <= 1.0
    assert math.dist((end.x, end.y), (base.x, base.y)) > 0.8  # beyond the ring


def test_a_target_nothing_reaches_fails_unreachable_after_one_look_at_the_floor(corridor: str) -> None:
    # A target given inside the crate: after the look at the floor the crate is still there, and the leaf says why
    session = sim_session(corridor, seed=0, human="never")
    run = tick_leaf(NAVIGATE, session, inputs={"q": "", "t": _literal(3.0, 0.3, 0.5)}, budget_s=40)
    assert run.status == "FAILURE" and run.error_code == "unreachable", run.message
    assert _stats(run)["floor_looks"] == 1


def test_in_slam_frame_puts_a_true_point_where_slams_map_has_it_after_a_drive() -> None:
    # Given a base that drove and turned for a while (SLAM's estimate has drifted from the truth)
    session = sim_session("S1", seed=3, human="never", width=80, height=60)
    for _ in range(60):
        session.robot.base.set_velocity(0.3, 0.0, 0.4)
        session.step(0.1)
    session.robot.base.stop()
    session.step(0.1)
    est, true = session.robot.slam.base_pose(), true_base_pose(session)
    assert math.hypot(est.x - true.x, est.y - true.y) > 1e-4 or abs(est.theta - true.theta) > 1e-4
    # Then the true base maps to the estimate, and a point 1 m ahead of the true base to 1 m ahead of the estimate
    assert in_slam_frame(session, (true.x, true.y, 0.5)) == pytest.approx((est.x, est.y, 0.5), abs=1e-9)
    ahead = (true.x + math.cos(true.theta), true.y + math.sin(true.theta), 0.0)
    mapped = in_slam_frame(session, ahead)
    assert mapped == pytest.approx((est.x + math.cos(est.theta), est.y + math.sin(est.theta), 0.0), abs=1e-9)


def _literal(x: float, y: float, z: float) -> Target:
    return Target.from_bt_string(f"{x};{y};{z}")


def _stats(run: LeafRun) -> dict[str, int]:
    stats: dict[str, int] = getattr(run.leaf, "stats")  # noqa: B009 - the leaf's type is BTNode
    return stats


def _distance_to_rect(point: tuple[float, float], rect: Rect) -> float:
    """Metres from a point to an oriented rectangle (0 inside)."""
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    dx, dy = point[0] - rect.cx, point[1] - rect.cy
    lx, ly = abs(c * dx + s * dy) - rect.hx, abs(-s * dx + c * dy) - rect.hy
    return math.hypot(max(lx, 0.0), max(ly, 0.0))


def _segment_hits(a: tuple[float, float], b: tuple[float, float], rect: Rect) -> bool:
    """Whether the segment a-b passes through an oriented rectangle (sampled every 2 cm)."""
    n = max(int(math.dist(a, b) / 0.02), 2)
    return any(_distance_to_rect((float(p[0]), float(p[1])), rect) == 0.0 for p in np.linspace(a, b, n))


# ---------------------------------------------------------------------- the pure parts, without a robot
def _open_grid(n: int = 60, wall_j: int | None = None) -> GridMaps:
    """A 3 x 3 m grid at 5 cm, all floor seen free, with a wall across it at column `wall_j` (a gap at the top)."""
    obstacle = np.zeros((n, n), bool)
    if wall_j is not None:
        obstacle[: n - 15, wall_j] = True
    return GridMaps.from_obstacles(obstacle, 0.05, obstacle_height=1.0)


def test_the_camera_looks_down_at_a_table_top_target_and_up_at_a_high_shelf() -> None:
    table = Target("cup", (2.0, 0.0, 0.8))
    assert 5.0 < pitch_towards((1.2, 0.0), table) < 25.0  # near and a little below the camera
    assert pitch_towards((0.0, 0.0), table) < pitch_towards((1.2, 0.0), table)  # farther: flatter
    assert pitch_towards((1.5, 0.0), Target("box", (2.0, 0.0, 1.4))) < 0.0  # above the camera: looks up


def test_an_unseen_docking_area_is_approached_towards_the_nearest_reachable_cell() -> None:
    costmap = build_costmap(_open_grid(), half_width=0.25, footprint_margin=0.05)
    path = approach_path(costmap, (0.5, 0.5), (10.0, 0.5))  # far beyond the grid: drive to its edge
    assert path.waypoints[-1][0] > 2.5
    with pytest.raises(UnreachableError) as error:
        approach_path(costmap, (2.9, 0.5), (10.0, 0.5))  # already as near as the map allows
    assert error.value.reason == "no_path"


def test_the_grid_grows_to_hold_the_base_that_stands_outside_what_the_camera_saw() -> None:
    grids = _open_grid(20)
    grown = padded(grids, np.array([[-1.0, 0.5]]), 1.0)
    assert grown.shape[0] > grids.shape[0] and grown.shape[1] >= grids.shape[1]
    cell = grown.to_cell(np.array([[-1.0, 0.5, 0.0]]))[0]
    assert (cell >= 0).all() and grown.unknown[cell[0], cell[1]]
    # The old cells keep their place in the world.
    assert np.allclose(
        grown.to_world(grown.to_cell(np.array([[0.32, 0.33, 0.0]])))[0], grids.to_world(np.array([[6, 6]]))[0]
    )


class _OneImageMemory:
    """A memory holding one observation (id 7), taken by a camera at `camera_xy` looking along +x."""

    def __init__(self, camera_xy: tuple[float, float]) -> None:
        pose = np.eye(4)
        pose[:3, :3] = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]  # optical axis (z) along +x
        pose[:2, 3] = camera_xy
        self.observations = {7: SimpleNamespace(optimised_pose=pose)}


def test_within_reach_the_base_verifies_from_where_it_saw_the_target_though_the_map_shows_no_sight_line() -> None:
    # A counter's smeared edge (a wall of cells between the base and the cup) hides the sight line on the map.
    # The camera verified the cup from where the base stands: the detection shows the sight line, so Navigate
    # may check the paper's criterion from here. From 0.5 m away, or with no such frame, the map decides.
    grids = _open_grid(wall_j=None)
    obstacle = np.asarray(grids.obstacle).copy()
    obstacle[29, 10:30] = True  # x = 1.45 m, across the line from the base at x = 1.0 to the cup at x = 1.85
    walled = GridMaps.from_obstacles(obstacle, 0.05, obstacle_height=1.0)  # above the cup: it hides it
    costmap = build_costmap(walled, half_width=0.25, footprint_margin=0.05)
    leaf = Navigate("navigate")
    leaf.cfg = NavigationConfig()
    base = (1.0, 1.0)
    leaf.target = Target("cup", (1.85, 1.0, 0.8), image_id=7)
    leaf.resources = {"memory": _OneImageMemory((1.3, 1.0))}  # the camera 0.3 m ahead of the base
    assert leaf._in_reach_here(costmap, base)
    leaf.resources = {"memory": _OneImageMemory((1.8, 1.0))}  # taken with the base 0.5 m from here
    assert not leaf._in_reach_here(costmap, base)
    leaf.target = Target("cup", (1.85, 1.0, 0.8), image_id=8)  # the image is no longer stored
    assert not leaf._in_reach_here(costmap, base)
    leaf.target = Target("cup", (2.05, 1.0, 0.8), image_id=7)  # seen from here, but beyond reach
    leaf.resources = {"memory": _OneImageMemory((1.3, 1.0))}
    assert not leaf._in_reach_here(costmap, base)
    leaf.target = Target("cup", (1.97, 1.0, 0.8), image_id=7)  # 0.97 m: within the arrival distance, the last look
    assert leaf._in_reach_here(costmap, base)  # decides


def test_a_target_refined_to_just_inside_the_arrival_distance_is_docked_at_again_nearer() -> None:
    # The paper's 1 m is judged in truth, and the robot's estimates are centimetres off: at 0.95 m by its own
    # estimate the base docks again (within 0.9 m), twice a run at most; at 0.85 m, or with no docking point on
    # the map, it verifies from where it stands.
    leaf = Navigate("navigate")
    leaf.cfg = NavigationConfig()
    leaf.bad_docks, leaf.closer = [], 0
    leaf.motion = SimpleNamespace(pose=lambda: Pose2D(1.0, 1.5, 0.0))
    open_floor = build_costmap(_open_grid(), half_width=0.25, footprint_margin=0.05)
    leaf.planning = SimpleNamespace(costmap=lambda pose: open_floor)
    leaf.target = Target("cup", (1.95, 1.5, 0.8))
    assert leaf._closer_dock(0.85) is None
    path = leaf._closer_dock(0.95)
    assert path is not None and math.dist(path[-1], leaf.target.xy) <= 0.9 and leaf._closer_dock(0.95) is not None
    assert leaf._closer_dock(0.95) is None  # MAX_CLOSER
    obstacle = np.ones((60, 60), bool)
    obstacle[:20] = False  # the floor ends at x = 1 m: the base's centre gets no nearer than 1.2 m to the cup
    wall = GridMaps.from_obstacles(obstacle, 0.05, obstacle_height=0.5)
    walled = build_costmap(wall, half_width=0.25, footprint_margin=0.05)
    leaf.motion = SimpleNamespace(pose=lambda: Pose2D(0.4, 1.5, 0.0))
    leaf.planning, leaf.closer = SimpleNamespace(costmap=lambda pose: walled), 0
    assert leaf._closer_dock(0.95) is None


def test_a_docking_place_whose_looks_never_showed_the_target_is_not_docked_at_again() -> None:
    # The last look from the docking point: the target was verified once, cut by the border, never in full view
    # (a bowl in front of it). Not gone, so the tree retries; the retry must look from elsewhere.
    leaf = Navigate("navigate")
    leaf.bad_docks, leaf.look = [], len(ADJUSTMENTS) - 1
    leaf.dock_sightings, leaf.dock_expected, leaf.turn_blocked = 1, 3, False
    leaf.target = Target("hamburger", (4.0, 11.5, 0.9))
    leaf.motion = SimpleNamespace(pose=lambda: Pose2D(3.9, 10.75, 1.6))
    with pytest.raises(LeafFailure) as failure:
        leaf._look_again("cut by the image border")
    assert failure.value.reason == "not_found"
    assert leaf.bad_docks == [(3.9, 10.75)]
    costmap = build_costmap(_open_grid(), half_width=0.25, footprint_margin=0.05)
    target = Target("cup", (1.95, 1.5, 0.8))
    first = docking_path(costmap, (1.0, 1.5), target, NavigationConfig())[-1]
    again = docking_path(costmap, (1.0, 1.5), target, NavigationConfig(), [tuple(first)])[-1]
    assert math.dist(first, again) >= 0.4 and math.dist(again, target.xy) <= 0.85
