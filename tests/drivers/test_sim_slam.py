"""The SLAM model: drift, keyframes, local corrections, and loop closures that move earlier keyframes."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from drivers.interfaces import Pose2D
from drivers.sim import Simulator, make_sim
from drivers.sim.loop_demo import drive_loop
from drivers.sim.scene import HumanSpec
from drivers.sim.slam import SlamConfig, SlamModel, se2_exp, se2_log

T_BC = np.eye(4)  # a camera at the base origin looking along the optical z (enough for the model)


def straight_drive(seed: int, distance: float, step: float = 0.025) -> SlamModel:
    m = SlamModel(SlamConfig(), np.random.default_rng(seed), Pose2D(0.0, 0.0, 0.0))
    n = round(distance / step)
    for i in range(1, n + 1):
        m.move(Pose2D(i * step, 0.0, 0.0))
    return m


def test_se2_log_exp_round_trip() -> None:
    for p in (Pose2D(0.3, -0.2, 0.4), Pose2D(1.0, 2.0, -2.5), Pose2D(0.1, 0.0, 0.0)):
        q = se2_exp(se2_log(p))
        assert (q.x, q.y, q.theta) == pytest.approx((p.x, p.y, p.theta), abs=1e-9)


def test_odometry_drift_magnitude() -> None:
    """After 10 m, errors have the configured random-walk spread (2 cm/√m along track, 0.5°/√m in yaw)."""
    along, yaw = [], []
    for seed in range(150):
        m = straight_drive(seed, 10.0, step=0.05)
        est = m.base_estimate()
        along.append(est.x - 10.0)
        yaw.append(est.theta)
    along_std = float(np.std(along))
    yaw_std_deg = math.degrees(float(np.std(yaw)))
    # random walk 0.02 * sqrt(10) = 0.063 m plus the scale error 0.005 * 10 = 0.05 m
    assert 0.06 < along_std < 0.11
    assert yaw_std_deg == pytest.approx(0.5 * math.sqrt(10), rel=0.2)
    # overall about 2 % of the distance travelled
    total = [straight_drive(s, 10.0, 0.05).base_estimate().distance_to(Pose2D(10, 0, 0)) for s in range(40)]
    assert 0.1 < float(np.mean(total)) < 0.4


def test_keyframes_every_0_3_m() -> None:
    m = SlamModel(SlamConfig(), np.random.default_rng(0), Pose2D(0.0, 0.0, 0.0))
    for i in range(1, 201):  # 5 m at 2.5 cm per frame, SLAM on every frame
        m.move(Pose2D(i * 0.025, 0.0, 0.0))
        m.observe_frame(i - 1, i * 0.2, T_BC, slam_tick=True)
    xs = [kf.true_base.x for kf in m.keyframes]
    assert len(m.keyframes) == pytest.approx(5.0 / 0.3, abs=2)
    assert np.all(np.diff(xs) >= 0.3 - 1e-9)


def test_keyframes_on_rotation_only() -> None:
    m = SlamModel(SlamConfig(), np.random.default_rng(0), Pose2D(0.0, 0.0, 0.0))
    for i in range(1, 61):  # turn 90° in place
        m.move(Pose2D(0.0, 0.0, math.radians(1.5 * i)))
        m.observe_frame(i, i * 0.2, T_BC, slam_tick=True)
    assert 6 <= len(m.keyframes) <= 8  # the first and one every 15°


def test_a_slip_is_caught_a_few_keyframes_later() -> None:
    """Without drift the error is the slip alone: it appears at once and the update that catches it removes it,
    moving exactly the keyframes made since."""
    cfg = SlamConfig(
        trans_sigma_per_sqrt_m=0.0, yaw_sigma_deg_per_sqrt_m=0.0, rot_sigma_per_sqrt_rad=0.0, scale_sigma=0.0
    )
    cfg = replace(cfg, slip_rate_per_m=0.5, local_correction_prob=0.0, loop_detect_prob=0.0)
    m = SlamModel(cfg, np.random.default_rng(3), Pose2D(0.0, 0.0, 0.0))
    fixes = []
    for i in range(1, 401):  # 20 m at 5 cm per SLAM tick
        m.move(Pose2D(i * 0.05, 0.0, 0.0))
        slips, keyframes = m.slips, len(m.keyframes)
        m.observe_frame(i, i * 0.1, T_BC, slam_tick=True)
        if m.slips > slips:
            jumped_at = keyframes
            assert m.base_estimate().distance_to(m.truth) > 1e-4  # the slip shows at once
        for u in m.drain_updates():
            fixes.append(u)
            assert sorted(u.poses) == [kf.frame_id for kf in m.keyframes[jumped_at:]]
            assert len(u.poses) == cfg.slip_detect_keyframes and not u.loop_closure
            assert m.base_estimate().distance_to(m.truth) < 1e-9  # registration removed it
            for kf in m.keyframes:
                assert np.allclose(kf.estimate(), m.true_camera_pose(kf.frame_id), atol=1e-9)
    assert m.slips == len(fixes) + (1 if m.base_estimate().distance_to(m.truth) > 1e-9 else 0) >= 3


def drive_to(sim: Simulator, x: float, y: float, speed: float = 0.5, timeout: float = 60.0) -> None:
    """Drive holonomically (heading held) to a point, steering on the true pose (a test's privilege)."""
    base = sim.robot.base
    t_end = sim.time + timeout
    while sim.time < t_end:
        p = sim.ground_truth.base_pose()
        dx, dy = x - p.x, y - p.y
        d = math.hypot(dx, dy)
        if d < 0.03:
            base.stop()
            sim.step(0.3)
            return
        v = min(speed, 1.2 * d)
        c, s = math.cos(p.theta), math.sin(p.theta)
        vx_w, vy_w = v * dx / d, v * dy / d
        base.set_velocity(c * vx_w + s * vy_w, -s * vx_w + c * vy_w, -1.0 * p.theta)
        sim.step(0.1)
    raise AssertionError(f"did not reach ({x}, {y})")


def test_s3_drive_shows_drift_then_a_loop_closure_moving_earlier_keyframes() -> None:
    res = drive_loop(seed=0)
    sim = res.sim
    assert not [e for e in sim.ground_truth.events() if e.kind == "base_collision"]
    assert sim.slam.path_m > 15.0
    # drift: the error grew along the loop (about 2 % of the distance)
    assert max(e for _, e in res.errors) > 0.2
    u = res.loop_update
    assert u is not None, "no loop closure on returning to the start"
    # many earlier keyframes moved at once, the oldest ones by little, the recent ones by more
    moved = sorted(k for k in u.poses if k in res.keyframes_before_loop)
    assert len(moved) >= 30
    shifts = [float(np.linalg.norm(u.poses[k][:3, 3] - res.keyframes_before_loop[k][:3, 3])) for k in moved]
    assert max(shifts) > 0.1
    assert shifts[-1] > shifts[0]
    # the correction brought the estimate near the truth again
    after = [e for t, e in res.errors if t > u.stamp]
    assert after[0] < 0.5 * res.error_before_loop
    # the keyframes in the update are nearer the truth than before
    truth = {k: sim.ground_truth.camera_pose(k)[:3, 3] for k in moved}
    before_err = [np.linalg.norm(res.keyframes_before_loop[k][:3, 3] - truth[k]) for k in moved]
    after_err = [np.linalg.norm(u.poses[k][:3, 3] - truth[k]) for k in moved]
    assert float(np.mean(after_err)) < 0.7 * float(np.mean(before_err))


def test_local_corrections_are_small_and_recent() -> None:
    sim = make_sim("S1", seed=1, width=32, height=24, human=HumanSpec(mode="never"))
    drive_to(sim, 4.0, 4.7, speed=0.3)
    drive_to(sim, 3.0, 4.7, speed=0.3)
    ups = [u for u in sim.robot.slam.poll_updates() if not u.loop_closure]
    assert ups
    kfs = sorted(sim.robot.slam.keyframe_poses())
    for u in ups:
        assert 1 <= len(u.poses) <= 5
        assert all(k <= u.at_frame for k in u.poses)
    assert len(kfs) >= 6
