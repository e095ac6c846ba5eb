# ruff: noqa: N806 - math names (T, T_base_camera) follow the robotics convention
"""The grasp and placement geometry of DREAM Sec. III-C, on point clouds made to measure.

The heuristic grasp closes along the shorter axis of the object's footprint (Eq. 10-11), at the object's
mid-height, never deeper than the palm allows; the placement point is the median (x, y) of the container and
0.1 m above its highest point near there (Eq. 12).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.robot.model import RobotModel
from skills.leaves.place import BASKET_PITCHES_DEG, basket_viewpoint
from skills.manipulation.grasp import PALM_DEPTH_M, Grasp, footprint_axes, heuristic_grasps, wrap_angle
from skills.manipulation.grasp_plan import choose_grasp
from skills.manipulation.ik import OutOfReach
from skills.manipulation.manipulation_leaf import BASKET_FLOOR, TUCKED
from skills.manipulation.object_cloud import backproject_mask, box_mask, drop_stray_points
from skills.manipulation.placement import placement_point


def box_cloud(
    centre: tuple[float, float, float], size: tuple[float, float, float], yaw: float, n: int = 4000, seed: int = 0
) -> np.ndarray:
    """Points filling a box turned by `yaw` about z."""
    rng = np.random.default_rng(seed)
    local = (rng.random((n, 3)) - 0.5) * np.array(size)
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return local @ rot.T + np.array(centre)


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, 75.0, 120.0, -50.0])
def test_the_gripper_closes_along_the_shorter_axis_of_a_rotated_box(yaw_deg: float) -> None:
    yaw = math.radians(yaw_deg)
    points = box_cloud((0.5, 0.1, 0.8), (0.16, 0.05, 0.04), yaw)
    axes = footprint_axes(points)
    assert axes.short_extent == pytest.approx(0.05, abs=0.004)
    assert axes.long_extent == pytest.approx(0.16, abs=0.004)
    grasp = heuristic_grasps(points)[0]
    # The short axis is the box's y axis, turned by yaw: the closing direction is it, either way round.
    short_yaw = yaw + math.pi / 2
    assert abs(math.sin(grasp.yaw - short_yaw)) < 0.02
    assert -math.pi < grasp.yaw <= math.pi
    assert grasp.width == pytest.approx(0.05, abs=0.004)
    assert grasp.pitch_deg == pytest.approx(90.0)


def test_yaw_is_wrapped_to_minus_pi_exclusive_pi_inclusive() -> None:
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-0.5) == pytest.approx(-0.5)


def test_a_round_footprint_closes_across_the_line_of_sight_so_the_hidden_back_lies_along_the_pads() -> None:
    rng = np.random.default_rng(1)
    d = rng.normal(size=(3000, 3))
    sphere = 0.0375 * d / np.linalg.norm(d, axis=1, keepdims=True) + np.array([0.6, 0.3, 0.79])
    grasp = heuristic_grasps(sphere, origin_xy=(0.16, 0.0))[0]
    sight = np.array([0.6 - 0.16, 0.3]) / math.hypot(0.44, 0.3)
    assert abs(float(np.dot(grasp.closing[:2], sight))) < 1e-3  # the footprint's middle, within a millimetre


def test_the_grasp_is_top_down_first_then_tilted_away_from_the_robot() -> None:
    points = box_cloud((0.7, 0.0, 0.79), (0.06, 0.06, 0.08), 0.0)
    grasps = heuristic_grasps(points, origin_xy=(0.16, 0.0))
    pitches = [round(g.pitch_deg) for g in grasps]
    # A square footprint is round (no axis of its own): its top-down grasp turned about the vertical comes last.
    assert pitches == [90, 60, 45, 30, 15, 0, 90, 90, 90]
    for g in grasps[1:6]:
        assert g.approach[0] > 0  # towards +x, away from the arm at x = 0.16
        assert abs(float(np.dot(g.approach, g.closing))) < 1e-9
    turned = [math.degrees(math.atan2(g.closing[1], g.closing[0])) % 180 for g in grasps[6:]]
    assert turned == pytest.approx([0.0, 135.0, 45.0], abs=0.1)  # the first closes across sight (along y): +90, +-45
    assert [g.score for g in grasps] == sorted((g.score for g in grasps), reverse=True)


def test_an_object_lying_across_the_line_of_sight_is_also_offered_tilted_along_it() -> None:
    # A box lying along y, seen from the arm at x = 0.16: Eq. (11) closes along x, so its tilted grasps lean
    # sideways (along y), which the arm can reach only near its base; the same tilts leaning along the line of
    # sight (closing across it, along y: the box's long side) follow each of them.
    points = box_cloud((0.8, 0.0, 0.95), (0.05, 0.08, 0.06), 0.0)
    grasps = heuristic_grasps(points, origin_xy=(0.16, 0.0))
    assert [round(g.pitch_deg) for g in grasps] == [90, 60, 60, 45, 45, 30, 30, 15, 15, 0, 0]
    sideways, radial = grasps[1], grasps[2]
    assert abs(sideways.closing[0]) == pytest.approx(1.0, abs=0.01) and abs(sideways.approach[0]) < 0.02
    assert abs(radial.closing[1]) == pytest.approx(1.0, abs=1e-6) and radial.approach[0] > 0.4
    assert radial.width == pytest.approx(0.08, abs=0.004) and sideways.width == pytest.approx(0.05, abs=0.004)
    assert [g.score for g in grasps] == sorted((g.score for g in grasps), reverse=True)


def test_the_tcp_goes_to_mid_height_but_never_deeper_than_the_palm_allows() -> None:
    small = box_cloud((0.5, 0.0, 0.79), (0.05, 0.05, 0.08), 0.0)
    assert heuristic_grasps(small)[0].position[2] == pytest.approx(0.79, abs=0.004)
    tall = box_cloud((0.5, 0.0, 0.86), (0.06, 0.06, 0.22), 0.0)  # a bottle: top at 0.97
    top_down = heuristic_grasps(tall)[0]
    assert 0.97 - top_down.position[2] <= PALM_DEPTH_M - 0.015 + 0.004
    side = heuristic_grasps(tall, pitches_deg=(0.0,))[0]
    assert side.position[2] == pytest.approx(0.86, abs=0.005)  # a side grasp reaches the middle


def test_a_long_object_approached_tilted_along_its_length_is_grasped_at_its_centre() -> None:
    # A hot dog (16 x 4.5 x 4.5 cm) lying along the line of sight: the 45 deg approach leans along its length.
    # Its ends pass beside the palm's face (7.6 cm across), so only the part in front of it counts for the palm's
    # depth: the TCP stops 9 mm short of the centre (the box's upper near edge), not the 2 cm its near end gives.
    hot_dog = box_cloud((0.75, 0.0, 0.9225), (0.16, 0.045, 0.045), 0.0)
    tilted = heuristic_grasps(hot_dog, origin_xy=(0.16, 0.0), pitches_deg=(45.0,))[0]
    assert np.linalg.norm(tilted.position - np.array([0.75, 0.0, 0.9225])) < 0.011
    # Approached along its axis (a side grasp of an upright bottle is the same case), the end faces the palm.
    along = heuristic_grasps(box_cloud((0.75, 0.0, 0.9225), (0.16, 0.03, 0.045), 0.0), pitches_deg=(0.0,))[0]
    assert 0.75 - along.position[0] == pytest.approx(0.08 - (PALM_DEPTH_M - 0.015), abs=0.005)


def test_a_known_support_height_gives_the_bottom_that_a_camera_looking_down_does_not_see() -> None:
    visible_top = box_cloud((0.5, 0.0, 0.81), (0.07, 0.07, 0.03), 0.0)  # the top 3 cm of an object standing on 0.75
    assert heuristic_grasps(visible_top)[0].position[2] == pytest.approx(0.81, abs=0.004)
    # Its top is at 0.825 and its bottom on the table: the middle is 0.7875, where the sim's fingers must be.
    assert heuristic_grasps(visible_top, support_z=0.75)[0].position[2] == pytest.approx(0.7875, abs=0.004)


def test_a_mask_that_bled_onto_the_table_does_not_widen_the_footprint() -> None:
    obj = box_cloud((0.5, 0.0, 0.79), (0.04, 0.08, 0.08), 0.0, n=3000)
    rng = np.random.default_rng(2)
    angle = rng.uniform(0, 2 * math.pi, 600)
    ring = np.column_stack([0.5 + 0.07 * np.cos(angle), 0.07 * np.sin(angle), np.full(600, 0.75)])
    grasp = heuristic_grasps(np.vstack([obj, ring]))[0]
    assert grasp.width == pytest.approx(0.04, abs=0.005)


def test_a_grasp_pose_has_the_robot_models_axes_and_its_pregrasp_lies_back_along_the_approach() -> None:
    g = Grasp(np.array([0.5, 0.0, 0.8]), np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0]), 0.05)
    T = g.tcp_pose()
    assert np.allclose(T[:3, 2], [0, 0, -1]) and np.allclose(T[:3, 1], [0, 1, 0])
    assert np.allclose(np.linalg.det(T[:3, :3]), 1.0)
    assert np.allclose(g.tcp_pose(0.25)[:3, 3], [0.5, 0.0, 1.05])


def test_the_placement_point_is_the_median_and_a_margin_above_the_highest_point_near_it() -> None:
    # A bowl 0.18 m across and 0.07 m tall on a 0.75 m table, seen as its rim and inner floor.
    rng = np.random.default_rng(3)
    a = rng.uniform(0, 2 * math.pi, 2000)
    rim = np.column_stack([0.6 + 0.09 * np.cos(a), 0.1 + 0.09 * np.sin(a), np.full(2000, 0.82)])
    r = 0.07 * np.sqrt(rng.random(1000))
    b = rng.uniform(0, 2 * math.pi, 1000)
    floor = np.column_stack([0.6 + r * np.cos(b), 0.1 + r * np.sin(b), np.full(1000, 0.755)])
    far_table = np.array([[0.9, 0.4, 0.95]])  # something tall outside the window does not count
    p = placement_point(np.vstack([rim, floor, far_table]))
    assert p[:2] == pytest.approx([0.6, 0.1], abs=0.01)
    assert p[2] == pytest.approx(0.82 + 0.1, abs=1e-9)
    with pytest.raises(ValueError, match="placement needs"):
        placement_point(np.zeros((0, 3)))


def test_masked_depth_becomes_base_frame_points_and_strays_are_dropped() -> None:
    depth = np.full((40, 60), 2.0, np.float32)
    depth[10:20, 20:30] = 0.5
    mask = np.zeros((40, 60), bool)
    mask[10:20, 20:30] = True
    mask[0, 0] = True  # a bled pixel on the far wall
    k = np.array([[50.0, 0, 30], [0, 50.0, 20], [0, 0, 1]])
    T = np.eye(4)
    T[:3, 3] = [1.0, 0.0, 0.0]
    pts = backproject_mask(depth, mask, k, T, max_depth=3.0)
    assert len(pts) == 101
    assert np.allclose(np.median(pts[:, 2]), 0.5)
    kept = drop_stray_points(pts, radius=0.15)
    assert len(kept) == 100
    from_box = box_mask(depth, (18.0, 8.0, 32.0, 22.0))
    assert from_box[15, 25] and not from_box[9, 19]


def test_a_round_object_seen_from_one_side_is_grasped_at_its_centre_not_at_the_middle_of_what_is_seen() -> None:
    rng = np.random.default_rng(4)
    d = rng.normal(size=(6000, 3))
    n = d / np.linalg.norm(d, axis=1, keepdims=True)
    centre = np.array([0.7, 0.0, 0.7875])
    # The camera looks from the robot's side, 55 deg above the horizon: it sees the half facing it.
    view = np.array([-math.cos(math.radians(55)), 0.0, math.sin(math.radians(55))])
    seen = centre + 0.0375 * n[n @ view > 0.1]
    grasp = heuristic_grasps(seen, origin_xy=(0.16, 0.0), support_z=0.75)[0]
    assert abs(float(np.mean(seen[:, 0])) - 0.7) > 0.005  # what is seen is biased towards the camera
    assert grasp.position[:2] == pytest.approx(centre[:2], abs=0.004)


def test_an_orange_rolled_against_the_baskets_wall_can_still_be_grasped() -> None:
    # S1's default run: the orange dropped into the basket rolled to its left wall (y = 0.15, the wall's inside at
    # 0.19). From the arm's side every top-down and tilted grasp put the gripper's base into that wall; seen from
    # the far side of the wall, the tilt leans the body away from it and the fingers close along it.
    model = RobotModel.load()
    rng = np.random.default_rng(0)
    d = rng.normal(size=(600, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    centre = np.array([-0.26, 0.15, float(BASKET_FLOOR[2]) + 0.0375])
    points = centre + 0.0375 * d[d[:, 2] > -0.2]  # what a camera looking down sees
    arm = model.arm_base_in_robot_base[:2, 3]
    assert np.allclose(basket_viewpoint(centre[:2], arm), centre[:2] - (0.0, 1.0))  # the left wall is nearest
    assert np.allclose(basket_viewpoint(np.array([-0.22, 0.0]), arm), arm)  # in the middle: the arm's side
    grasps = heuristic_grasps(points, basket_viewpoint(centre[:2], arm), support_z=float(BASKET_FLOOR[2]),
                              pitches_deg=BASKET_PITCHES_DEG)  # fmt: skip
    planned = choose_grasp(model, grasps, TUCKED, [], pregrasp_offset=0.2)
    assert abs(planned.grasp.closing[1]) < 0.2  # closing along the wall (x), not into it
    from_the_arm = heuristic_grasps(points, arm, support_z=float(BASKET_FLOOR[2]), pitches_deg=(90.0,))
    with pytest.raises(OutOfReach, match="basket"):
        choose_grasp(model, from_the_arm[:1], TUCKED, [], pregrasp_offset=0.2)
