"""dream-bt's robot model against UFACTORY's xArm6, and its frames, IK and collision checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drivers.robot import RobotModel, RobotModelError
from drivers.robot.check import compare_flange, limits_agree, main, rotation_angle_deg, shape_coverage
from drivers.robot.reference import ReferenceArm, ReferenceModelError, load_reference_arm


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel.load()


@pytest.fixture(scope="module")
def reference_dir(shared_dir: Path) -> Path:
    return shared_dir / "robots" / "xarm6-reference"


@pytest.fixture(scope="module")
def reference(reference_dir: Path) -> ReferenceArm:
    return load_reference_arm(reference_dir)


def _pose(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


# ---------------------------------------------------------------------- against the manufacturer


def test_flange_fk_matches_the_manufacturer_over_random_configurations(
    robot: RobotModel, reference: ReferenceArm
) -> None:
    result = compare_flange(robot, reference, n=500, seed=0)
    assert result.n == 500
    assert result.max_position_m < 1e-3
    assert result.max_angle_deg < 0.1
    assert result.ok


def test_fk_comparison_would_see_a_wrong_model(reference: ReferenceArm, tmp_path: Path) -> None:
    # A description whose forearm is 2 mm longer must fail the same check.
    text = (Path(__file__).parents[2] / "drivers" / "robot" / "dream_xarm6.urdf").read_text()
    wrong = tmp_path / "wrong.urdf"
    wrong.write_text(text.replace('xyz="0.0775 0.3425 0"', 'xyz="0.0775 0.3445 0"'))
    result = compare_flange(RobotModel.load(wrong), reference, n=50, seed=0)
    assert result.max_position_m > 1e-3
    assert not result.ok


def test_joint_limits_are_the_manufacturers(robot: RobotModel, reference: ReferenceArm) -> None:
    assert robot.joint_names == reference.joint_names == ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
    np.testing.assert_allclose(robot.lower, reference.model.lowerPositionLimit, atol=1e-12)
    np.testing.assert_allclose(robot.upper, reference.model.upperPositionLimit, atol=1e-12)
    np.testing.assert_allclose(robot.urdf_velocity_limits, reference.model.velocityLimit)
    # The limits to plan with are UFACTORY's MoveIt ones (2.14 rad/s), below the URDF's 3.14 rad/s.
    np.testing.assert_allclose(robot.velocity_limits, reference.moveit_velocity_limits)
    np.testing.assert_allclose(robot.velocity_limits, 2.14)
    np.testing.assert_allclose(robot.urdf_velocity_limits, 3.14)
    assert limits_agree(robot, reference)
    # The documented numbers, independently of the reference files.
    two_pi = 2 * np.pi
    np.testing.assert_allclose(robot.lower, [-two_pi, -2.059, -3.927, -two_pi, -1.69297, -two_pi], atol=1e-9)
    np.testing.assert_allclose(robot.upper, [two_pi, 2.0944, 0.19198, two_pi, np.pi, two_pi], atol=1e-9)
    assert np.all(robot.acceleration_limits > 0) and np.all(robot.jerk_limits > 0)


def test_zero_configuration_puts_the_flange_where_the_manual_says(robot: RobotModel) -> None:
    flange = robot.fk(np.zeros(6), "flange")
    np.testing.assert_allclose(flange[:3, 3], [0.207, 0.0, 0.112], atol=1e-6)
    np.testing.assert_allclose(flange[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-4)  # pointing down
    np.testing.assert_allclose(robot.fk(np.zeros(6), "link6"), flange)


def test_reference_loader_reports_a_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(ReferenceModelError, match="manufacturer's URDF is missing"):
        load_reference_arm(tmp_path)


def test_check_command_passes(reference_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--reference", str(reference_dir), "-n", "100"]) == 0
    out = capsys.readouterr().out
    assert "flange FK over 100 configurations" in out and "OK" in out


# ---------------------------------------------------------------------- frames


def test_tcp_is_172_mm_beyond_the_flange_on_its_axis(robot: RobotModel) -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = robot.random_configuration(rng)
        flange = robot.fk(q, "flange")
        tcp = robot.fk(q, "tcp")
        np.testing.assert_allclose(tcp[:3, :3], flange[:3, :3], atol=1e-12)
        np.testing.assert_allclose(tcp[:3, 3], flange[:3, 3] + 0.172 * flange[:3, 2], atol=1e-9)
    assert robot.tcp_offset_m == pytest.approx(0.172)


def test_camera_optical_frame_looks_along_the_approach_axis(robot: RobotModel) -> None:
    q = np.array([0.3, -0.4, -0.9, 0.5, 1.2, -0.7])
    flange = robot.fk(q, "flange")
    camera = robot.fk(q, "camera")
    in_flange = np.linalg.inv(flange) @ camera
    # ROS optical convention: z forward (= approach), x right (= flange y), y down (= towards the gripper, -x).
    np.testing.assert_allclose(in_flange[:3, 2], [0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(in_flange[:3, 0], [0, 1, 0], atol=1e-9)
    np.testing.assert_allclose(in_flange[:3, 1], [-1, 0, 0], atol=1e-9)
    # Colour imager: UFACTORY's D435i stand (0.06746, -0.0175, 0.0237) plus 15 mm to the colour sensor.
    np.testing.assert_allclose(in_flange[:3, 3], [0.06746, -0.0325, 0.0237], atol=1e-9)
    depth = np.linalg.inv(flange) @ robot.fk(q, "depth_camera")
    np.testing.assert_allclose(depth[:3, 3], [0.06746, -0.0175, 0.0237], atol=1e-9)
    np.testing.assert_allclose(robot.camera_pose_in_base(q), robot.arm_base_in_robot_base @ camera, atol=1e-12)
    k = robot.camera_intrinsics.K
    assert (robot.camera_intrinsics.width, robot.camera_intrinsics.height) == (640, 480)
    np.testing.assert_allclose(k, [[615, 0, 320], [0, 615, 240], [0, 0, 1]])


def test_mobile_base_frames(robot: RobotModel) -> None:
    q = robot.home
    assert robot.footprint == (0.74, 0.50)
    assert robot.gripper_range_m == (0.0, 0.086)
    arm = robot.fk_in_robot_base(q, "link_base")
    np.testing.assert_allclose(arm, robot.arm_base_in_robot_base)
    np.testing.assert_allclose(arm[:3, :3], np.eye(3))
    np.testing.assert_allclose(arm[:3, 3], [0.16, 0.0, 0.30])
    basket = robot.fk_in_robot_base(q, "basket")[:3, 3]
    assert basket[0] < -0.1 and basket[2] == pytest.approx(0.30)  # behind the arm, on the deck
    np.testing.assert_allclose(robot.fk(q, "link_base"), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(robot.fk_in_robot_base(q, "base_link"), np.eye(4), atol=1e-12)
    for name in ("link1", "link2", "link3", "link4", "link5", "link6", "lidar", "camera_link", "left_finger"):
        assert name in robot.frame_names
    with pytest.raises(RobotModelError, match="unknown frame 'nose'"):
        robot.fk(q, "nose")


def test_home_is_stowed_over_the_base(robot: RobotModel) -> None:
    tcp = robot.fk_in_robot_base(robot.home, "tcp")
    length, width = robot.footprint
    assert abs(tcp[0, 3]) < length / 2 and abs(tcp[1, 3]) < width / 2
    assert tcp[2, 3] > 0.45  # well above the deck
    np.testing.assert_allclose(tcp[:3, 2], [0, 0, -1], atol=0.02)  # gripper pointing down
    assert robot.within_limits(robot.home)


# ---------------------------------------------------------------------- limits and IK


def test_within_limits_and_clamp(robot: RobotModel) -> None:
    assert robot.within_limits(np.zeros(6))
    q = np.zeros(6)
    q[2] = 0.5  # joint3 above 0.19198
    assert not robot.within_limits(q)
    assert robot.within_limits(robot.clamp(q))
    with pytest.raises(ValueError, match="6 joint angles"):
        robot.within_limits(np.zeros(5))


def test_ik_round_trip_on_random_reachable_poses(robot: RobotModel) -> None:
    rng = np.random.default_rng(7)
    solved = 0
    for _ in range(40):
        q = robot.random_configuration(rng)
        target = robot.fk(q, "tcp")
        sol = robot.ik(target)
        assert sol is not None
        assert robot.within_limits(sol)
        reached = robot.fk(sol, "tcp")
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
        assert rotation_angle_deg(reached[:3, :3], target[:3, :3]) < 0.1
        solved += 1
    assert solved == 40


def test_ik_in_robot_base_and_for_the_camera(robot: RobotModel) -> None:
    q = np.array([0.2, -0.5, -0.8, 0.1, 1.1, 0.3])
    for frame in ("tcp", "camera", "flange"):
        target = robot.fk_in_robot_base(q, frame)
        sol = robot.ik(target, frame=frame, q0=q + 0.1, in_robot_base=True)
        assert sol is not None
        np.testing.assert_allclose(robot.fk_in_robot_base(sol, frame), target, atol=1e-3)


def test_ik_gives_none_for_an_unreachable_pose(robot: RobotModel) -> None:
    far = _pose(np.diag([1.0, -1.0, -1.0]), np.array([1.5, 0.0, 0.2]))
    assert robot.ik(far, restarts=2) is None
    with pytest.raises(ValueError, match="4x4"):
        robot.ik(np.eye(3))


# ---------------------------------------------------------------------- collisions


def test_self_collision(robot: RobotModel) -> None:
    assert not robot.self_collision(robot.home)
    assert not robot.self_collision(robot.named_configurations["look_ahead"])
    folded = np.array([0.0, 0.0, 0.0, 0.0, 3.1, 0.0])  # wrist folded back: the gripper lands on the forearm
    assert robot.self_collision(folded)
    pairs = robot.colliding_pairs(folded)
    assert any("gripper_base" in a or "gripper_base" in b for a, b in pairs)
    # All-zero joints put the fingers into the deck of the mobile base.
    assert robot.self_collision(np.zeros(6))
    assert any("base_link" in a for a, _ in robot.colliding_pairs(np.zeros(6)))


def test_collision_with_a_box_through_the_forearm(robot: RobotModel) -> None:
    q = robot.home
    elbow = robot.fk_in_robot_base(q, "link3")[:3, 3]
    wrist = robot.fk_in_robot_base(q, "link4")[:3, 3]
    middle = (elbow + wrist) / 2
    small = (0.01, 0.01, 0.01)
    assert robot.collides_with_boxes(q, [(middle, small, 0.0)])
    assert robot.collides_with_boxes(q, [((3.0, 0.0, 0.5), small, 0.0), (middle, small, 0.3)])
    assert not robot.collides_with_boxes(q, [(middle + np.array([0.0, 0.0, 0.3]), small, 0.0)])
    assert not robot.collides_with_boxes(q, [])
    # A table top under the deck's front edge touches the base but not the arm.
    table = ((0.45, 0.0, 0.15), (0.1, 0.3, 0.15), 0.0)
    assert not robot.collides_with_boxes(q, [table])
    assert robot.collides_with_boxes(q, [table], include_base=True)


def test_box_yaw_is_about_the_vertical(robot: RobotModel) -> None:
    q = robot.home
    tcp = robot.fk_in_robot_base(q, "tcp")[:3, 3]
    # A thin slab beside the gripper along x misses it; turned by 90° about z it crosses the gripper body.
    centre = tcp + np.array([0.15, 0.0, 0.15])
    slab = (0.005, 0.2, 0.01)
    assert not robot.collides_with_boxes(q, [(centre, slab, 0.0)])
    assert robot.collides_with_boxes(q, [(centre, (0.2, 0.005, 0.01), 0.0)])
    assert robot.collides_with_boxes(q, [(centre, slab, np.pi / 2)])
    with pytest.raises(ValueError, match="half extents"):
        robot.collides_with_boxes(q, [((0, 0, 0), (0.1, -0.1, 0.1), 0.0)])


def test_load_reports_a_missing_description(tmp_path: Path) -> None:
    with pytest.raises(RobotModelError, match="no such robot description"):
        RobotModel.load(tmp_path / "none.urdf")


def test_collision_shapes_enclose_the_manufacturers_meshes(robot: RobotModel, reference_dir: Path) -> None:
    coverage = shape_coverage(robot, reference_dir, tolerance_m=0.005, samples=400)
    assert set(coverage) >= {"link_base", "link1", "link2", "link3", "link4", "link5", "link6", "gripper_base"}
    for link, (covered, worst) in coverage.items():
        assert covered >= 0.98, link
        assert worst < 0.015, link
