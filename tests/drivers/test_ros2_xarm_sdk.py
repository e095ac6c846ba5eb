"""The xArm6 and gripper through xarm-python-sdk, against a fake ``XArmAPI`` written from the SDK's documented
signatures and return codes: servo streaming, velocity streaming, error codes to DriverError, gripper 0..850."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from ros2_helpers import wait_until
from xarm_fake import FakeXArmAPI

from drivers.interfaces import (
    CollisionStop,
    DeviceFault,
    JointTrajectory,
    MotionState,
    Unreachable,
)
from drivers.ros2.config import XArmConfig
from drivers.ros2.xarm_sdk import GRIPPER_RANGE_M, XArmSdkArm, XArmSdkGripper, check_code, sdk_devices


class ManualClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def _traj() -> JointTrajectory:
    q0 = np.zeros(6)
    q1 = np.array([0.3, -0.2, 0.1, 0.0, 0.2, -0.1])
    return JointTrajectory(np.array([0.0, 1.0]), np.stack([q0, q1]))


def _arm(mode: str = "servo") -> tuple[XArmSdkArm, FakeXArmAPI, ManualClock]:
    api, clock = FakeXArmAPI("192.168.1.185", is_radian=True), ManualClock()
    arm = XArmSdkArm(api, XArmConfig(mode=mode), clock=clock, start_thread=False)
    return arm, api, clock


def test_the_fake_has_the_sdk_s_signatures() -> None:
    xarm_api = pytest.importorskip("xarm.wrapper.xarm_api")
    for name, method in inspect.getmembers(FakeXArmAPI, inspect.isfunction):
        if name.startswith("_"):
            continue
        # The fake's named parameters are the SDK's, in order (the fake may leave trailing ones out).
        real = [p for p in inspect.signature(getattr(xarm_api.XArmAPI, name)).parameters if p != "kwargs"]
        fake = [p for p in inspect.signature(method).parameters if p != "kwargs"]
        assert fake == real[: len(fake)], name


def test_start_up_enables_servo_mode_and_streams_the_trajectory() -> None:
    arm, api, clock = _arm()
    assert api.calls == [
        ("clean_error", None),
        ("clean_warn", None),
        ("motion_enable", True),
        ("set_mode", 1),
        ("set_state", 0),
    ]
    traj = _traj()
    arm.execute(traj)
    assert arm.status().state is MotionState.RUNNING
    for t in (0.0, 0.25, 0.5, 0.75):
        clock.t = t
        arm.step()
        np.testing.assert_allclose(api.angles[:6], traj.sample(t))
        assert arm.status().state is MotionState.RUNNING
    clock.t = 1.2
    arm.step()  # past the end: the last point, and done
    np.testing.assert_allclose(api.angles[:6], traj.positions[-1])
    assert arm.status().state is MotionState.SUCCEEDED
    sent = len([c for c in api.calls if c[0] == "set_servo_angle_j"])
    arm.step()
    assert len([c for c in api.calls if c[0] == "set_servo_angle_j"]) == sent  # nothing after the end
    np.testing.assert_allclose(arm.joint_state().positions, traj.positions[-1])


def test_velocity_mode_streams_joint_velocities_that_expire() -> None:
    arm, api, clock = _arm("velocity")
    assert ("set_mode", 4) in api.calls
    traj = _traj()
    arm.execute(traj)
    clock.t = 0.5
    arm.step()
    speeds, duration = next(c[1] for c in api.calls if c[0] == "vc_set_joint_velocity")
    dt = 1.0 / XArmConfig().servo_rate_hz
    assert duration == pytest.approx(2 * dt)  # the controller stops by itself when the stream stops
    expected = (traj.sample(0.5 + dt) - traj.sample(0.5)) / dt + 2.0 * (traj.sample(0.5) - 0.0)
    np.testing.assert_allclose(speeds, expected)
    arm.stop()
    assert api.calls[-1] == ("vc_set_joint_velocity", ([0.0] * 6, 0))
    assert arm.status().state is MotionState.STOPPED


@pytest.mark.parametrize(
    ("code", "error", "words"),
    [
        (22, CollisionStop, "self-collision"),
        (31, CollisionStop, "collision"),
        (1, DeviceFault, "emergency stop"),
        (23, Unreachable, "limit"),
        (13, DeviceFault, "servo motor error (joint 3)"),
        (60, Unreachable, "servo_j"),
    ],
)
def test_controller_errors_while_streaming_fail_the_motion(code: int, error: type, words: str) -> None:
    arm, api, clock = _arm()
    arm.execute(_traj())
    clock.t = 0.1
    arm.step()
    api.error_code = code
    clock.t = 0.2
    arm.step()
    status = arm.status()
    assert status.state is MotionState.FAILED
    assert type(status.error) is error
    assert words in status.error.reason and f"controller error {code}" in status.error.reason
    assert status.error.device == "arm"


def test_sdk_codes_and_warnings() -> None:
    api = FakeXArmAPI(is_radian=True)
    with pytest.raises(DeviceFault, match="not connected"):
        check_code(api, -1, "arm", "reading the joint state")
    with pytest.raises(Unreachable, match="outside its limits"):
        check_code(api, -7, "arm", "moving")
    with pytest.raises(DeviceFault, match="code 77"):
        check_code(api, 77, "arm", "moving")
    api.warn_code = 11
    warnings: list[int] = []
    check_code(api, 2, "arm", "streaming", warnings)  # a warning is cleared and counted, not raised
    assert warnings == [11] and api.warn_code == 0


def test_a_lost_connection_and_a_failed_enable_are_device_faults() -> None:
    arm, api, _ = _arm()
    api.connected = False
    with pytest.raises(DeviceFault, match="not connected"):
        arm.joint_state()

    class Stuck(FakeXArmAPI):
        def clean_error(self) -> int:  # the emergency stop is still pressed: the error comes back
            return 0

    stuck = Stuck(is_radian=True)
    stuck.error_code = 2
    with pytest.raises(DeviceFault, match="emergency IO"):
        XArmSdkArm(stuck, XArmConfig(), start_thread=False)


def test_the_streaming_thread_and_close() -> None:
    api = FakeXArmAPI(is_radian=True)
    arm = XArmSdkArm(api, XArmConfig(servo_rate_hz=200.0))
    try:
        arm.execute(JointTrajectory(np.array([0.0, 0.2]), np.stack([np.zeros(6), np.full(6, 0.01)])))
        wait_until(lambda: arm.status().state is MotionState.SUCCEEDED, what="the streamed trajectory to end")
        assert arm.commands_sent >= 2
    finally:
        arm.close()
    assert api.calls[-1] == ("disconnect", None)


def test_gripper_pulses_and_metres() -> None:
    from drivers.robot.model import GRIPPER_RANGE_M as MODEL_RANGE

    assert GRIPPER_RANGE_M == MODEL_RANGE
    api, clock = FakeXArmAPI(is_radian=True), ManualClock()
    gripper = XArmSdkGripper(api, XArmConfig(), clock)
    assert ("set_gripper_mode", 0) in api.calls and ("set_gripper_enable", True) in api.calls
    assert gripper.range_m == (0.0, 0.086)
    assert gripper.to_pulse(0.086) == 850 and gripper.to_pulse(0.0) == 0 and gripper.to_pulse(0.043) == 425
    assert gripper.to_metres(850) == pytest.approx(0.086) and gripper.to_metres(425) == pytest.approx(0.043)
    with pytest.raises(ValueError, match="outside"):
        gripper.move_to(0.09)
    gripper.open()
    assert api.calls[-1] == ("set_gripper_position", 850)
    assert gripper.status().state is MotionState.RUNNING
    wait_until(lambda: gripper.status().state is MotionState.SUCCEEDED, what="the gripper to open")
    assert gripper.width() == pytest.approx(0.086)


def test_the_gripper_stalls_on_an_object_and_reports_its_errors() -> None:
    api, clock = FakeXArmAPI(is_radian=True), ManualClock()
    api.gripper_pos = 850.0
    gripper = XArmSdkGripper(api, XArmConfig(gripper_stall_s=0.3), clock)
    api.gripper_block = 300.0  # an object about 30 mm wide
    gripper.move_to(0.0)
    for _ in range(10):  # the fingers close until they meet the object
        clock.t += 0.05
        gripper.status()
    assert gripper.status().state is MotionState.RUNNING
    clock.t += 0.3
    assert gripper.status().state is MotionState.SUCCEEDED  # stalled on the object: held
    assert gripper.width() == pytest.approx(300 / 850 * 0.086)
    gripper.move_to(0.086)
    api.gripper_err = 11
    status = gripper.status()
    assert status.state is MotionState.FAILED and isinstance(status.error, DeviceFault)
    assert "gripper error 11" in status.error.reason and status.error.device == "gripper"


def test_sdk_devices_share_one_connection() -> None:
    arm, gripper = sdk_devices(XArmConfig(ip="10.0.0.7"), api_factory=FakeXArmAPI)
    try:
        assert isinstance(arm.api, FakeXArmAPI) and arm.api.port == "10.0.0.7"
        assert ("set_gripper_enable", True) in arm.api.calls
        assert gripper.range_m == GRIPPER_RANGE_M
    finally:
        arm.close()
