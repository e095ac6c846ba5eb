"""The xArm6 and its gripper directly through UFACTORY's ``xarm-python-sdk`` (the optional extra ``xarm``).

The SDK has no trajectory call, so the arm streams the trajectory itself from a thread at ``servo_rate_hz``:

* ``mode: servo`` (the SDK's mode 1): each cycle sends the trajectory's sample at the elapsed time with
  ``set_servo_angle_j`` (the controller moves to the newest target only);
* ``mode: velocity`` (mode 4): each cycle sends the trajectory's velocity plus ``velocity_gain`` times the
  position error with ``vc_set_joint_velocity``, each command lasting two cycles (the controller stops by itself
  when the stream stops).

Every SDK call returns a code; a nonzero one becomes a `DriverError` with a reason in words: the controller's
error codes (read with ``get_err_warn_code`` when a call answers 1, "the controller has an error") map to
`DeviceFault` (emergency stops, servo errors), `CollisionStop` (self-collision, collision current) or
`Unreachable` (joint or speed limits, planning); the SDK's own API codes (not connected, not ready, timeouts,
joint limit) likewise. Warnings (code 2) are cleared and counted, not fatal. The gripper's SDK position range
0..``gripper_max_pulse`` (850) maps linearly to the project's gripper range in metres (0.0 to 0.086 m,
`drivers.robot.model.GRIPPER_RANGE_M`).

The SDK needs a real arm: `XArmSdkArm.connect` imports it; the tests drive these classes with a fake
``XArmAPI`` written from the SDK's documented signatures and return codes.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import (
    Clock,
    CollisionStop,
    DeviceFault,
    DriverError,
    JointState,
    JointTrajectory,
    MotionState,
    MotionStatus,
    Unreachable,
)
from drivers.ros2.arm import check_trajectory
from drivers.ros2.config import XArmConfig

FloatArray = NDArray[np.float64]

JOINT_NAMES = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
GRIPPER_RANGE_M = (0.0, 0.086)
"""The xArm gripper's opening in metres (the same as `drivers.robot.model.GRIPPER_RANGE_M`, without loading
Pinocchio)."""

SERVO_MODE, VELOCITY_MODE = 1, 4

# The SDK's API codes (xarm/x3/code.py, APIState) and controller codes (xarm/core/config/x_code.py), in words.
API_ERRORS: dict[int, tuple[type[DriverError], str]] = {
    -1: (DeviceFault, "the controller is not connected"),
    -2: (DeviceFault, "the arm is not enabled or not in the motion state"),
    -7: (Unreachable, "a joint target is outside its limits"),
    -8: (Unreachable, "a value is out of range"),
    -9: (DeviceFault, "the arm is in emergency stop"),
    1: (DeviceFault, "the controller has an error that could not be read"),
    3: (DeviceFault, "the controller did not reply in time"),
    8: (DeviceFault, "the command could not be sent"),
    9: (DeviceFault, "the arm is not ready to move"),
    51: (DeviceFault, "the arm is not in the mode this command needs"),
}
CONTROLLER_ERRORS: dict[int, tuple[type[DriverError], str]] = {
    1: (DeviceFault, "the emergency stop button on the control box is pressed"),
    2: (DeviceFault, "the control box's emergency IO is triggered"),
    3: (DeviceFault, "the emergency stop of the three-state switch is pressed"),
    21: (Unreachable, "kinematic error (no solution for the target)"),
    22: (CollisionStop, "self-collision"),
    23: (Unreachable, "a joint angle exceeds its limit"),
    24: (Unreachable, "a speed exceeds its limit"),
    25: (Unreachable, "planning error"),
    31: (CollisionStop, "collision detected (abnormal joint current)"),
    35: (Unreachable, "the safety boundary was reached"),
    60: (Unreachable, "the linear speed exceeded the servo_j limit"),
}
HAS_ERROR, HAS_WARN = 1, 2


class XArmAPILike(Protocol):
    """What these classes use of ``xarm.wrapper.XArmAPI`` (created with ``is_radian=True``)."""

    def clean_error(self) -> int: ...
    def clean_warn(self) -> int: ...
    def motion_enable(self, enable: bool = True, servo_id: int | None = None) -> int: ...
    def set_mode(self, mode: int = 0, detection_param: int = 0) -> int: ...
    def set_state(self, state: int = 0) -> int: ...
    def set_servo_angle_j(self, angles: Sequence[float], speed: Any = None, mvacc: Any = None, mvtime: Any = None,
                          is_radian: bool | None = None, **kwargs: Any) -> int: ...  # fmt: skip
    def vc_set_joint_velocity(self, speeds: Sequence[float], is_radian: bool | None = None, is_sync: bool = True,
                              duration: float = -1, **kwargs: Any) -> int: ...  # fmt: skip
    def get_joint_states(self, is_radian: bool | None = None, num: int = 3) -> tuple[int, Any]: ...
    def get_err_warn_code(self, show: bool = False, lang: str = "en") -> tuple[int, list[int]]: ...
    def set_gripper_mode(self, mode: int) -> int: ...
    def set_gripper_enable(self, enable: bool) -> int: ...
    def set_gripper_speed(self, speed: int) -> int: ...
    def set_gripper_position(self, pos: float, wait: bool = False, speed: Any = None, auto_enable: bool = False,
                             timeout: Any = None, **kwargs: Any) -> int: ...  # fmt: skip
    def get_gripper_position(self) -> tuple[int, float | None]: ...
    def get_gripper_err_code(self) -> tuple[int, int]: ...
    def disconnect(self) -> None: ...


def _sdk_title(kind: str, code: int) -> str:
    """The SDK's own English title of a controller or gripper code, when the SDK is installed."""
    try:
        from xarm.core.config import x_code
    except ImportError:
        return ""
    table = x_code.ControllerErrorCodeMap if kind == "controller" else x_code.GripperErrorCodeMap
    entry = table.get(code) or table.get("other") or {}
    return str(entry.get("en", {}).get("title", ""))


def controller_error(device: str, code: int) -> DriverError:
    """The `DriverError` of a controller error code."""
    cls, text = CONTROLLER_ERRORS.get(code, (DeviceFault, ""))
    if not text:
        title = _sdk_title("controller", code) or "unknown error"
        text = f"servo motor error (joint {code - 10})" if 11 <= code <= 17 else title[0].lower() + title[1:]
    return cls(device, f"controller error {code}: {text}; clear it on the arm before going on")


def check_code(api: XArmAPILike, code: int, device: str, action: str, warnings: list[int] | None = None) -> None:
    """Raise the `DriverError` a nonzero SDK return code means.

    Args:
        api: the SDK object (read for the controller's error and warning codes).
        code: what the call returned.
        device: "arm" or "gripper".
        action: what was asked, for the message ("streaming the trajectory").
        warnings: where a warning's code is recorded (a warning is cleared and is not fatal).

    Raises:
        DriverError: a subclass by the code's meaning.
    """
    if code == 0:
        return
    if code in (HAS_ERROR, HAS_WARN):
        read, (error, warn) = api.get_err_warn_code()
        if read == 0 and error:
            raise controller_error(device, int(error))
        if read == 0 and warn:
            if warnings is not None:
                warnings.append(int(warn))
            api.clean_warn()
            return
        if code == HAS_WARN:
            return
    cls, text = API_ERRORS.get(code, (DeviceFault, f"the SDK answered code {code}"))
    raise cls(device, f"{action}: {text}")


class MonotonicClock:
    """Robot time without ROS: the monotonic clock."""

    def now(self) -> float:
        return time.monotonic()


class XArmSdkArm:
    """The `drivers.interfaces.Arm` protocol over ``xarm-python-sdk``, streaming trajectories from a thread.

    Args:
        api: an ``XArmAPI`` (``is_radian=True``) or a fake of it.
        cfg: the streaming mode and rate, the velocity gain and the start tolerance.
        limits: (lower, upper) joint limits in rad; None checks none (the controller still does).
        clock: the time base of the trajectories.
        start_thread: stream from a thread (False: the caller calls :meth:`step`, as the tests do).
        velocity_limits: joint speed limits in rad/s; None checks none.
    """

    def __init__(
        self,
        api: XArmAPILike,
        cfg: XArmConfig,
        limits: tuple[FloatArray, FloatArray] | None = None,
        clock: Clock | None = None,
        start_thread: bool = True,
        velocity_limits: FloatArray | None = None,
    ) -> None:
        self._api = api
        self._cfg = cfg
        self._limits = limits
        self._velocity_limits = velocity_limits
        self._clock = clock or MonotonicClock()
        self._lock = threading.RLock()
        self._mode = SERVO_MODE if cfg.mode == "servo" else VELOCITY_MODE
        self._trajectory: JointTrajectory | None = None
        self._started = 0.0
        self._status = MotionStatus(MotionState.IDLE)
        self._last: JointState | None = None
        self.warnings: list[int] = []
        """Controller warning codes seen (cleared, not fatal)."""
        self.commands_sent = 0
        self._closed = threading.Event()
        self._enable()
        self._thread: threading.Thread | None = None
        if start_thread:
            self._thread = threading.Thread(target=self._loop, name="xarm-servo", daemon=True)
            self._thread.start()

    @classmethod
    def connect(cls, cfg: XArmConfig, limits: tuple[FloatArray, FloatArray] | None = None) -> XArmSdkArm:
        """Connect to the arm at ``cfg.ip`` with the SDK (``pip install 'dream-bt[xarm]'``).

        Raises:
            DeviceFault: the SDK is not installed, or the arm cannot be reached or enabled.
        """
        try:
            from xarm.wrapper import XArmAPI
        except ImportError:
            raise DeviceFault("arm", "xarm-python-sdk is not installed (pip install 'dream-bt[xarm]')") from None
        try:
            api = XArmAPI(cfg.ip, is_radian=True)
        except Exception as exc:  # the SDK raises plain exceptions when the controller is unreachable
            raise DeviceFault("arm", f"cannot connect to the xArm at {cfg.ip}: {exc}") from None
        return cls(api, cfg, limits)

    def _enable(self) -> None:
        """Clear errors and warnings, enable the motors, enter the streaming mode and the motion state."""
        api = self._api
        api.clean_error()
        api.clean_warn()
        for action, call in (
            ("enabling the motors", lambda: api.motion_enable(True)),
            (f"entering mode {self._mode}", lambda: api.set_mode(self._mode)),
            ("entering the motion state", lambda: api.set_state(0)),
        ):
            check_code(api, call(), "arm", action, self.warnings)

    @property
    def api(self) -> XArmAPILike:
        """The SDK object (the gripper shares it)."""
        return self._api

    @property
    def clock(self) -> Clock:
        """The time base of the trajectories."""
        return self._clock

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The six joint names."""
        return JOINT_NAMES

    def joint_state(self) -> JointState:
        """The joint state read from the controller now.

        Raises:
            DriverError: the SDK call failed (a lost connection, a controller error).
        """
        with self._lock:
            code, states = self._api.get_joint_states(is_radian=True)
            check_code(self._api, code, "arm", "reading the joint state", self.warnings)
            pos = np.asarray(states[0][:6], dtype=float)
            vel = np.asarray(states[1][:6], dtype=float)
            self._last = JointState(JOINT_NAMES, pos, vel, self._clock.now())
            return self._last

    def positions_at(self, stamp: float) -> FloatArray | None:
        """The newest joint positions read (the SDK keeps no history; a camera mount close enough in time)."""
        with self._lock:
            return None if self._last is None else self._last.positions.copy()

    def execute(self, trajectory: JointTrajectory) -> None:
        """Start streaming a trajectory; returns at once. Pre-empts a running one.

        Raises:
            ValueError: the wrong number of joints.
            Unreachable: a point outside the joint limits, or a first point far from the current state.
            DriverError: reading the joint state failed.
        """
        current = self.joint_state().positions
        check_trajectory(
            trajectory, JOINT_NAMES, current, self._cfg.start_tolerance_rad, self._limits, self._velocity_limits
        )
        with self._lock:
            self._trajectory = trajectory
            self._started = self._clock.now()
            self._status = MotionStatus(MotionState.RUNNING)

    def step(self) -> None:
        """One streaming cycle: send the trajectory's target now (the thread calls this at the servo rate)."""
        with self._lock:
            traj = self._trajectory
            if traj is None:
                return
            t = self._clock.now() - self._started
            done = t >= traj.duration
            try:
                self._send(traj, min(t, traj.duration), done)
            except DriverError as exc:
                self._trajectory = None
                self._halt()
                self._status = MotionStatus(MotionState.FAILED, exc)
                return
            if done:
                self._trajectory = None
                self._status = MotionStatus(MotionState.SUCCEEDED)

    def _send(self, traj: JointTrajectory, t: float, done: bool) -> None:
        target = traj.sample(t)
        if self._mode == SERVO_MODE:
            code = self._api.set_servo_angle_j([float(v) for v in target], is_radian=True)
        else:
            dt = 1.0 / self._cfg.servo_rate_hz
            feed = np.zeros(6) if done else (traj.sample(t + dt) - target) / dt
            measured = self.joint_state().positions
            speeds = feed + self._cfg.velocity_gain * (target - measured)
            code = self._api.vc_set_joint_velocity(
                [float(v) for v in speeds], is_radian=True, is_sync=False, duration=2 * dt
            )
        self.commands_sent += 1
        check_code(self._api, code, "arm", "streaming the trajectory", self.warnings)

    def _halt(self) -> None:
        """Hold still: zero joint velocity in velocity mode (servo mode holds its newest target). Never raises."""
        if self._mode == VELOCITY_MODE:
            with contextlib.suppress(Exception):  # a lost connection: the controller's own timeout stops the arm
                self._api.vc_set_joint_velocity([0.0] * 6, is_radian=True, is_sync=False, duration=0)

    def stop(self) -> None:
        """Stop streaming and hold where the arm is. Never raises."""
        with self._lock:
            if self._trajectory is not None:
                self._trajectory = None
                self._status = MotionStatus(MotionState.STOPPED)
            self._halt()

    def status(self) -> MotionStatus:
        """The latest trajectory's state (FAILED with the SDK's error when streaming failed)."""
        with self._lock:
            return self._status

    def _loop(self) -> None:
        period = 1.0 / self._cfg.servo_rate_hz
        while not self._closed.wait(period):  # the wait is the cycle's timer, and close() ends it at once
            self.step()

    def close(self) -> None:
        """Stop, end the streaming thread and disconnect."""
        self.stop()
        self._closed.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self._api.disconnect()


class XArmSdkGripper:
    """The `drivers.interfaces.Gripper` protocol over the SDK's gripper calls (positions 0..850 <-> metres).

    Args:
        api: the arm's SDK object (the gripper hangs on the arm's tool port).
        cfg: the speed, the pulse range, the tolerance and the stall time.
        clock: the time base of the stall detection.
        range_m: (closed, open) finger separation in metres.
    """

    def __init__(
        self,
        api: XArmAPILike,
        cfg: XArmConfig,
        clock: Clock | None = None,
        range_m: tuple[float, float] = GRIPPER_RANGE_M,
    ) -> None:
        self._api = api
        self._cfg = cfg
        self._clock = clock or MonotonicClock()
        self._range = range_m
        self._lock = threading.Lock()
        self._target: float | None = None
        self._status = MotionStatus(MotionState.IDLE)
        self._progress: tuple[float, float] = (0.0, 0.0)  # (width, time) of the last movement seen
        for action, call in (
            ("setting the gripper's position mode", lambda: api.set_gripper_mode(0)),
            ("enabling the gripper", lambda: api.set_gripper_enable(True)),
            ("setting the gripper's speed", lambda: api.set_gripper_speed(cfg.gripper_speed)),
        ):
            check_code(api, call(), "gripper", action)

    @property
    def range_m(self) -> tuple[float, float]:
        """(closed, open) finger separation in metres."""
        return self._range

    def to_pulse(self, width_m: float) -> int:
        """Metres -> the SDK's position (0 closed .. ``gripper_max_pulse`` open)."""
        lo, hi = self._range
        return round((width_m - lo) / (hi - lo) * self._cfg.gripper_max_pulse)

    def to_metres(self, pulse: float) -> float:
        """The SDK's position -> metres."""
        lo, hi = self._range
        return lo + (hi - lo) * float(pulse) / self._cfg.gripper_max_pulse

    def open(self) -> None:
        """Open fully."""
        self.move_to(self._range[1])

    def move_to(self, width_m: float) -> None:
        """Move the fingers to a separation in metres.

        Raises:
            ValueError: `width_m` outside `range_m`.
            DriverError: the SDK refused the command.
        """
        lo, hi = self._range
        if not lo <= width_m <= hi:
            raise ValueError(f"gripper width {width_m} m is outside [{lo}, {hi}] m")
        code = self._api.set_gripper_position(self.to_pulse(width_m), wait=False, speed=self._cfg.gripper_speed)
        check_code(self._api, code, "gripper", f"moving the gripper to {width_m * 1000:.0f} mm")
        with self._lock:
            self._target = width_m
            self._status = MotionStatus(MotionState.RUNNING)
            self._progress = (self.width(), self._clock.now())

    def width(self) -> float:
        """The measured finger separation in metres.

        Raises:
            DriverError: the SDK call failed.
        """
        code, pulse = self._api.get_gripper_position()
        check_code(self._api, code, "gripper", "reading the gripper position")
        return self.to_metres(pulse if pulse is not None else 0.0)

    def stop(self) -> None:
        """Hold the fingers where they are. Never raises."""
        try:
            current = self.width()
            self._api.set_gripper_position(self.to_pulse(current), wait=False)
        except Exception:  # a lost gripper cannot move either
            pass
        with self._lock:
            if self._status.state is MotionState.RUNNING:
                self._status = MotionStatus(MotionState.STOPPED)
            self._target = None

    def status(self) -> MotionStatus:
        """RUNNING while the fingers move; SUCCEEDED at the target or stalled on an object; FAILED on an error."""
        with self._lock:
            target, status = self._target, self._status
        if target is None or status.state is not MotionState.RUNNING:
            return status
        try:
            self._check_gripper_error()
            width = self.width()
        except DriverError as exc:
            return self._finish(MotionStatus(MotionState.FAILED, exc))
        now = self._clock.now()
        if abs(width - target) <= self._cfg.gripper_tolerance_m:
            return self._finish(MotionStatus(MotionState.SUCCEEDED))
        last_width, last_time = self._progress
        if abs(width - last_width) > self._cfg.gripper_tolerance_m / 2:
            self._progress = (width, now)
        elif now - last_time >= self._cfg.gripper_stall_s:  # the fingers stopped short: they hold an object
            return self._finish(MotionStatus(MotionState.SUCCEEDED))
        return status

    def _check_gripper_error(self) -> None:
        code, err = self._api.get_gripper_err_code()
        check_code(self._api, code, "gripper", "reading the gripper's error")
        if err:
            title = _sdk_title("gripper", int(err)) or "unknown error"
            raise DeviceFault("gripper", f"gripper error {err}: {title}; clear it on the arm before going on")

    def _finish(self, status: MotionStatus) -> MotionStatus:
        with self._lock:
            self._target, self._status = None, status
        return status


def sdk_devices(
    cfg: XArmConfig, limits: tuple[FloatArray, FloatArray] | None = None, api_factory: Callable[..., Any] | None = None
) -> tuple[XArmSdkArm, XArmSdkGripper]:
    """The arm and gripper on one SDK connection (``api_factory(ip, is_radian=True)``; the SDK's by default).

    Raises:
        DeviceFault: the SDK is missing, or the arm cannot be reached or enabled.
    """
    if api_factory is None:
        arm = XArmSdkArm.connect(cfg, limits)
    else:
        arm = XArmSdkArm(api_factory(cfg.ip, is_radian=True), cfg, limits)
    return arm, XArmSdkGripper(arm.api, cfg, arm.clock)
