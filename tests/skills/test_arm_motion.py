# ruff: noqa: N806 - math names (T_base_tcp, T) follow the robotics convention
"""Moving the arm: IK, OMPL paths around boxes, ruckig timing within the limits, the Cartesian line, scene boxes.

The motion stack is checked against the robot model itself (forward kinematics, its collision checks) and, at
the end, against the simulator's own acceptance of a trajectory.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drivers.interfaces import MotionState
from drivers.robot import RobotModel
from skills.bench.arm_timing import OBJECT, TABLE, top_down
from skills.manipulation.arm_motion import ArmMotion
from skills.manipulation.cartesian import distance_to_segment, straight_line
from skills.manipulation.collision import ArmCollision
from skills.manipulation.ik import OutOfReach, solve_ik
from skills.manipulation.joint_planner import JointPlanner, NoPath
from skills.manipulation.scene_boxes import FLOOR_BOX, boxes_from_points, padded_box, points_map_to_base
from skills.manipulation.timing import ArmLimits, PathMotion, RestToRest, rest_to_rest, sample_times

SCENE = [FLOOR_BOX, TABLE, OBJECT]


@pytest.fixture(scope="module")
def model() -> RobotModel:
    return RobotModel.load()


@pytest.fixture(scope="module")
def planner(model: RobotModel) -> JointPlanner:
    return JointPlanner(model, SCENE)


def finite_difference_peaks(motion: RestToRest | PathMotion, dt: float = 0.001) -> np.ndarray:
    """max |v|, |a|, |jerk| per joint, from positions alone (rows), on a fine resampling."""
    times = sample_times(motion, dt)
    # A uniform grid for the differences; knots make the last step shorter, so resample evenly instead.
    times = np.linspace(0.0, motion.duration, len(times))
    h = times[1] - times[0]
    p = np.array([motion.at_time(float(t))[0] for t in times])
    v = np.diff(p, axis=0) / h
    a = np.diff(v, axis=0) / h
    j = np.diff(a, axis=0) / h
    return np.stack([np.max(np.abs(v), axis=0), np.max(np.abs(a), axis=0), np.max(np.abs(j), axis=0)])


def test_ik_round_trips_through_forward_kinematics(model: RobotModel) -> None:
    rng = np.random.default_rng(3)
    for _ in range(10):
        q_true = model.random_configuration(rng)
        if model.self_collision(q_true):
            continue
        T = model.fk_in_robot_base(q_true)
        q = solve_ik(model, T, [model.home])
        assert np.allclose(model.fk_in_robot_base(q)[:3, 3], T[:3, 3], atol=5e-4)
        assert np.allclose(model.fk_in_robot_base(q)[:3, :3], T[:3, :3], atol=5e-3)
        assert model.within_limits(q) and not model.self_collision(q)


def test_ik_prefers_the_solution_nearest_the_current_configuration(model: RobotModel) -> None:
    T = top_down(0.45, 0.1, 0.85)
    q_near = solve_ik(model, T, [model.home])
    q_wound = q_near - np.array([2 * np.pi, 0, 0, 0, 0, 0])  # joint 1 a turn back: the same pose
    assert np.allclose(solve_ik(model, T, [q_wound])[0], q_wound[0], atol=1e-3)


def test_a_pose_out_of_reach_fails_with_a_message_naming_it(model: RobotModel) -> None:
    with pytest.raises(OutOfReach, match=r"\(2\.00, 0\.00, 1\.00\) m: no IK solution within the joint limits"):
        solve_ik(model, top_down(2.0, 0.0, 1.0), [model.home])


def test_a_pose_inside_an_obstacle_fails_naming_what_it_collides_with(model: RobotModel) -> None:
    with pytest.raises(OutOfReach, match=r"collides: .* with the box at"):
        solve_ik(model, top_down(0.45, 0.0, 0.80), [model.home], [FLOOR_BOX, TABLE, OBJECT], restarts=2)


def test_the_collision_check_agrees_with_the_robot_model(model: RobotModel) -> None:
    checker = ArmCollision(model, SCENE)
    rng = np.random.default_rng(0)
    for _ in range(200):
        q = model.random_configuration(rng)
        expected = model.self_collision(q) or model.collides_with_boxes(q, SCENE)
        assert checker.collides(q) == expected


def test_ompl_finds_a_path_around_a_box_that_blocks_the_direct_segment(
    model: RobotModel, planner: JointPlanner
) -> None:
    q_left = solve_ik(model, top_down(0.45, 0.25, 0.80), [model.home], planner.collision)
    q_right = solve_ik(model, top_down(0.45, -0.25, 0.80), [model.home], planner.collision)
    assert not planner.segment_free(q_left, q_right)
    path = planner.plan(q_left, q_right, seed=1)
    assert np.array_equal(path[0], q_left) and np.array_equal(path[-1], q_right) and len(path) > 2
    for a, b in itertools.pairwise(path):
        n = int(np.ceil(np.linalg.norm(b - a) / 0.01))
        for s in np.linspace(0.0, 1.0, n + 1):
            assert planner.valid(a + s * (b - a))
    again = planner.plan(q_left, q_right, seed=1)
    assert len(again) == len(path) and all(np.allclose(x, y) for x, y in zip(again, path, strict=True))


def test_the_planner_refuses_a_start_in_collision_naming_it(model: RobotModel, planner: JointPlanner) -> None:
    q_inside = model.ik(top_down(0.47, 0.0, 0.85), q0=model.home, in_robot_base=True)
    assert q_inside is not None
    with pytest.raises(NoPath, match=r"start configuration is invalid: .* with the box at \(0\.47, 0\.00, 0\.87\) m"):
        planner.plan(q_inside, model.home)


def test_a_rest_to_rest_trajectory_respects_every_limit_and_rests_at_the_waypoints(model: RobotModel) -> None:
    limits = ArmLimits.from_model(model, scale=0.8)
    steps = np.array([[0.6, 0.3, -0.4, 1.0, 0.2, -0.5], [-0.4, 0.5, -0.6, 0.0, 0.0, 2.0]])
    waypoints = [model.home, model.home + steps[0], model.home + steps[1]]
    motion = RestToRest(waypoints, limits)
    peaks = finite_difference_peaks(motion)
    assert np.all(peaks[0] <= limits.velocity * 1.01)
    assert np.all(peaks[1] <= limits.acceleration * 1.02)
    assert np.all(peaks[2] <= limits.jerk * 1.05)
    for t, q in zip(motion.knots, waypoints, strict=True):
        p, v, a = motion.at_time(t)
        assert np.allclose(p, q) and np.allclose(v, 0.0, atol=1e-9) and np.allclose(a, 0.0, atol=1e-9)
    traj = rest_to_rest(waypoints, limits)
    assert np.array_equal(traj.positions[0], waypoints[0]) and np.allclose(traj.positions[-1], waypoints[-1])
    assert traj.velocities is not None and np.all(traj.velocities[[0, -1]] == 0.0)


def test_between_waypoints_the_arm_stays_on_the_straight_segment_the_planner_checked(model: RobotModel) -> None:
    # Ruckig's default synchronisation only makes the joints arrive together; the planner checked the straight
    # joint-space segment, so every joint must follow the same normalised profile (phase synchronisation).
    limits = ArmLimits.from_model(model)
    tucked = np.array([0.0, -1.31, -1.24, 0.0, 2.55, 0.0])
    over_basket = np.array([3.0, -0.2, -1.0, 0.0, 1.0, 3.1])  # joints moving by very different amounts
    motion = RestToRest([tucked, over_basket], limits)
    line = over_basket - tucked
    for t in np.linspace(0.0, motion.duration, 101):
        p = motion.at_time(float(t))[0]
        s = float(np.dot(p - tucked, line) / np.dot(line, line))
        assert np.linalg.norm(p - (tucked + s * line)) < 1e-6


def test_the_cartesian_descent_stays_on_the_line_and_along_path_within_the_limits(model: RobotModel) -> None:
    q_above = solve_ik(model, top_down(0.38, 0.15, 0.90), [model.home])
    goal = top_down(0.42, 0.15, 0.78)
    path = straight_line(model, q_above, goal, step_m=0.01, obstacles=[FLOOR_BOX, TABLE])
    limits = ArmLimits.from_model(model)
    motion = PathMotion(path, limits)
    start, end = model.fk_in_robot_base(q_above)[:3, 3], goal[:3, 3]
    for t in np.linspace(0.0, motion.duration, 60):
        tcp = model.fk_in_robot_base(motion.at_time(float(t))[0])[:3, 3]
        assert distance_to_segment(tcp, start, end) < 0.003
    assert np.allclose(model.fk_in_robot_base(path[-1])[:3, 3], end, atol=5e-4)
    peaks = finite_difference_peaks(motion)
    assert np.all(peaks[0] <= limits.velocity * 1.01)
    assert np.all(peaks[1] <= limits.acceleration * 1.02)
    assert np.all(peaks[2] <= limits.jerk * 1.05)


def test_a_line_through_the_table_fails_as_out_of_reach(model: RobotModel) -> None:
    q_above = solve_ik(model, top_down(0.45, 0.15, 0.85), [model.home])
    with pytest.raises(OutOfReach, match=r"straight line .* collides"):
        straight_line(model, q_above, top_down(0.45, 0.15, 0.65), obstacles=[FLOOR_BOX, TABLE])


def test_the_scene_margin_widens_a_table_on_the_floor_plan_only_and_catches_a_finger_beside_its_edge(
    model: RobotModel,
) -> None:
    # The memory put a table's edge 4 cm farther from the robot than it is; the margin widens the box on the
    # floor plan only, so the table still ends at its top under the fingers.
    table = ((0.05, 0.66, 0.73), (0.35, 0.35, 0.02), 0.0)  # its edge at y = 0.31 m; truly at 0.27 m
    padded = padded_box(table, 0.04)
    assert np.allclose(padded[1], [0.39, 0.39, 0.02]) and np.allclose(padded[0], table[0])
    free_of_memory = ArmCollision(model, [table])
    with_margin = ArmCollision(model, [padded])
    # On the way from the tucked pose to the basket (S4's side table), the right finger passes 3 cm beside that edge.
    q = np.array([2.68, -0.52, -1.18, -0.19, 1.42, 3.07])
    assert not free_of_memory.collides(q) and with_margin.collides(q)


def test_scene_boxes_drop_the_keep_out_sphere_and_merge_columns() -> None:
    rng = np.random.default_rng(0)
    # A table top 0.70-0.75 m high over x 0.5-0.8, y -0.2-0.2, a 20 cm object on it, and a leg at one corner.
    top = np.column_stack([rng.uniform(0.5, 0.8, 4000), rng.uniform(-0.2, 0.2, 4000), rng.uniform(0.70, 0.75, 4000)])
    obj = np.column_stack([rng.uniform(0.6, 0.65, 500), rng.uniform(0.0, 0.05, 500), rng.uniform(0.75, 0.95, 500)])
    leg = np.column_stack([np.full(300, 0.52), np.full(300, 0.17), np.linspace(0.03, 0.69, 300)])
    boxes = boxes_from_points(np.vstack([top, obj, leg]), cell=0.05, keep_out=[((0.625, 0.025, 0.85), 0.15)])
    assert boxes[0] == FLOOR_BOX
    tops = [np.asarray(c)[2] + np.asarray(h)[2] for c, h, _ in boxes[1:]]
    assert max(tops) <= 0.75 + 0.02 + 1e-9  # nothing of the object is left: the top ends in its 2 cm cell
    assert len(boxes) < 20  # the table top is a few boxes, the leg one column
    spans = [(np.asarray(c)[2] - np.asarray(h)[2], np.asarray(c)[2] + np.asarray(h)[2]) for c, h, _ in boxes[1:]]
    assert any(lo <= 0.03 and hi >= 0.75 for lo, hi in spans)  # the leg and the top above it: one box
    T = np.eye(4)
    T[:3, 3] = (1.0, 2.0, 0.0)
    assert np.allclose(points_map_to_base([[1.5, 2.0, 0.3]], T), [[0.5, 0.0, 0.3]])


def test_the_simulator_accepts_and_runs_the_trajectories(model: RobotModel) -> None:
    from drivers.sim.simulator import make_sim

    sim = make_sim("S1")
    motion = ArmMotion(model, obstacles=[FLOOR_BOX])

    def run(traj_q: tuple) -> None:
        traj, _ = traj_q if isinstance(traj_q, tuple) else (traj_q, None)
        sim.execute_arm(traj)
        for _ in range(int(traj.duration / 0.05) + 3):
            sim.step(0.05)
        assert sim.arm_status().state is MotionState.SUCCEEDED

    q_now = sim.arm_state().positions
    run((motion.to_configuration(q_now, model.home), None))
    assert np.allclose(sim.arm_state().positions, model.home, atol=1e-6)
    traj, q_goal = motion.to_pose(sim.arm_state().positions, top_down(0.42, -0.1, 0.85))
    run((traj, q_goal))
    T_low = top_down(0.42, -0.1, 0.75)
    run(motion.line_to(sim.arm_state().positions, T_low))
    assert np.allclose(model.fk_in_robot_base(sim.arm_state().positions)[:3, 3], T_low[:3, 3], atol=1e-3)
