"""Contracts of the driver interfaces: data classes, errors, and the simulator's devices implementing them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers import interfaces as itf
from drivers.interfaces import JointTrajectory, MotionState, MotionStatus, Pose2D


def test_pose2d_compose_inverse_and_matrix_agree() -> None:
    a = Pose2D(1.0, 2.0, 0.7)
    b = Pose2D(-0.3, 0.5, -2.0)
    ab = a.compose(b)
    assert np.allclose(ab.as_matrix(), a.as_matrix() @ b.as_matrix())
    ident = a.compose(a.inverse())
    assert abs(ident.x) < 1e-12 and abs(ident.y) < 1e-12 and abs(ident.theta) < 1e-12
    back = Pose2D.from_matrix(a.as_matrix())
    assert back == pytest.approx(a)


def test_pose2d_wraps_theta() -> None:
    assert Pose2D(0, 0, 3 * math.pi).theta == pytest.approx(math.pi)
    assert Pose2D(0, 0, -math.pi).theta == pytest.approx(math.pi)
    assert -math.pi < Pose2D(0, 0, 7.0).theta <= math.pi


def test_joint_trajectory_validates() -> None:
    with pytest.raises(ValueError):
        JointTrajectory(np.array([0.0, 0.0]), np.zeros((2, 6)))
    with pytest.raises(ValueError):
        JointTrajectory(np.array([0.0, 1.0]), np.zeros((3, 6)))
    with pytest.raises(ValueError):
        JointTrajectory(np.array([0.0, 1.0]), np.zeros((2, 6)), velocities=np.zeros((2, 5)))
    with pytest.raises(ValueError):
        JointTrajectory(np.array([-1.0, 1.0]), np.zeros((2, 6)))


def test_joint_trajectory_samples_linear_and_hermite() -> None:
    p = np.array([[0.0] * 6, [1.0] * 6])
    lin = JointTrajectory(np.array([0.0, 2.0]), p)
    assert lin.sample(1.0) == pytest.approx([0.5] * 6)
    assert lin.sample(-1.0) == pytest.approx([0.0] * 6)
    assert lin.sample(5.0) == pytest.approx([1.0] * 6)
    herm = JointTrajectory(np.array([0.0, 2.0]), p, velocities=np.zeros((2, 6)))
    assert herm.sample(1.0) == pytest.approx([0.5] * 6)  # symmetric cubic through the midpoint
    assert herm.sample(0.2)[0] < lin.sample(0.2)[0]  # starts at rest
    assert herm.duration == 2.0


def test_errors_carry_device_and_reason() -> None:
    for cls in (itf.SensorDropout, itf.CollisionStop, itf.Unreachable, itf.DeviceBusy, itf.DeviceFault):
        e = cls("base", "it went wrong")
        assert isinstance(e, itf.DriverError)
        assert e.device == "base" and e.reason == "it went wrong"
        assert str(e) == "base: it went wrong"


def test_motion_status_done() -> None:
    assert not MotionStatus(MotionState.RUNNING).done
    for st in (MotionState.IDLE, MotionState.SUCCEEDED, MotionState.STOPPED, MotionState.FAILED):
        assert MotionStatus(st).done


def test_intrinsics_scale() -> None:
    k = itf.D435I_640X480.scaled(320, 240)
    assert k.fx == pytest.approx(307.5) and k.cx == pytest.approx(160.0)
    assert k.K.shape == (3, 3)


def test_simulator_devices_implement_the_protocols() -> None:
    from drivers.sim import make_sim

    sim = make_sim("S1", width=64, height=48)
    r = sim.robot
    assert isinstance(r, itf.Robot)
    assert isinstance(r.base, itf.Base)
    assert isinstance(r.arm, itf.Arm)
    assert isinstance(r.gripper, itf.Gripper)
    assert isinstance(r.camera, itf.RGBDCamera)
    assert isinstance(r.slam, itf.Slam)
    assert isinstance(r.clock, itf.Clock)
    assert r.gripper.range_m == (0.0, 0.086)
    frame = r.camera.latest_frame()
    assert frame.color.dtype == np.uint8 and frame.color.shape == (48, 64, 3)
    assert frame.depth.dtype == np.float32 and frame.depth.shape == (48, 64)
    assert np.all(np.isfinite(frame.depth)) and np.all(frame.depth >= 0)
    assert frame.T_base_camera.shape == (4, 4)
    est = r.slam.estimate(frame.frame_id)
    assert est.frame_id == frame.frame_id and est.T_map_camera.shape == (4, 4)
    with pytest.raises(itf.SensorDropout):
        r.slam.estimate(10**6)
    js = r.arm.joint_state()
    assert len(js.names) == 6 and js.positions.shape == (6,)
    assert r.clock.now() == 0.0
    sim.step(0.5)
    assert r.clock.now() == pytest.approx(0.5)


def test_camera_raises_sensor_dropout_when_the_stream_stalls() -> None:
    from drivers.sim import make_sim

    sim = make_sim("S1", width=32, height=24, camera_dropout_prob=1.0)
    sim.step(1.0)
    with pytest.raises(itf.SensorDropout):
        sim.robot.camera.latest_frame()
