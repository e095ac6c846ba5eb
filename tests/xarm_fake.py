"""A fake ``xarm.wrapper.XArmAPI`` for the tests of `drivers.ros2.xarm_sdk`, written from the SDK's documented
method signatures and return codes (tests/drivers/test_ros2_xarm_sdk.py checks the signatures against the
installed SDK's)."""

from __future__ import annotations

from typing import Any

import numpy as np


class FakeXArmAPI:
    """What the SDK's XArmAPI does, as its docstrings say: codes 0 = ok, 1 = controller error, 2 = warning,
    -1 = not connected, -2 = not ready; angles in radians when built with is_radian=True; gripper 0..850."""

    def __init__(self, port: Any = None, is_radian: bool = False, do_not_open: bool = False, **kwargs: Any) -> None:
        assert is_radian, "the backend works in radians"
        self.port = port
        self.connected = True
        self.angles = [0.0] * 7
        self.mode, self.state, self.enabled = 0, 4, False
        self.error_code, self.warn_code = 0, 0
        self.calls: list[tuple[str, Any]] = []
        self.gripper_pos, self.gripper_target, self.gripper_err = 0.0, 0.0, 0
        self.gripper_block: float | None = None  # an object between the fingers stops them here
        self.gripper_step = 100.0  # pulses per position read

    def _ready(self) -> int:
        if not self.connected:
            return -1
        if self.error_code:
            return 1
        if not self.enabled or self.state != 0:
            return -2
        return 2 if self.warn_code else 0

    def clean_error(self) -> int:
        self.calls.append(("clean_error", None))
        self.error_code = 0
        return 0

    def clean_warn(self) -> int:
        self.calls.append(("clean_warn", None))
        self.warn_code = 0
        return 0

    def motion_enable(self, enable: bool = True, servo_id: int | None = None) -> int:
        self.calls.append(("motion_enable", enable))
        if self.error_code:
            return 1
        self.enabled = enable
        return 0

    def set_mode(self, mode: int = 0, detection_param: int = 0) -> int:
        self.calls.append(("set_mode", mode))
        self.mode = mode
        return 0

    def set_state(self, state: int = 0) -> int:
        self.calls.append(("set_state", state))
        self.state = state
        return 0

    def set_servo_angle_j(self, angles: Any, speed: Any = None, mvacc: Any = None, mvtime: Any = None,
                          is_radian: bool | None = None, **kwargs: Any) -> int:  # fmt: skip
        assert is_radian is True
        code = self._ready()
        if code in (0, 2):
            assert self.mode == 1, "set_servo_angle_j needs servo mode (mode 1)"
            self.angles = list(angles) + [0.0] * (7 - len(angles))
            self.calls.append(("set_servo_angle_j", list(angles)))
        return code

    def vc_set_joint_velocity(self, speeds: Any, is_radian: bool | None = None, is_sync: bool = True,
                              duration: float = -1, **kwargs: Any) -> int:  # fmt: skip
        assert is_radian is True
        code = self._ready()
        if code in (0, 2):
            assert self.mode == 4, "vc_set_joint_velocity needs joint velocity mode (mode 4)"
            self.calls.append(("vc_set_joint_velocity", (list(speeds), duration)))
        return code

    def get_joint_states(self, is_radian: bool | None = None, num: int = 3) -> tuple[int, Any]:
        if not self.connected:
            return -1, [[0.0] * 7] * 3
        return (1 if self.error_code else 0), [list(self.angles), [0.0] * 7, [0.0] * 7]

    def get_err_warn_code(self, show: bool = False, lang: str = "en") -> tuple[int, list[int]]:
        return 0, [self.error_code, self.warn_code]

    def set_gripper_mode(self, mode: int, **kwargs: Any) -> int:
        self.calls.append(("set_gripper_mode", mode))
        return 0

    def set_gripper_enable(self, enable: bool, **kwargs: Any) -> int:
        self.calls.append(("set_gripper_enable", enable))
        return 0

    def set_gripper_speed(self, speed: int, **kwargs: Any) -> int:
        self.calls.append(("set_gripper_speed", speed))
        return 0

    def set_gripper_position(self, pos: float, wait: bool = False, speed: Any = None, auto_enable: bool = False,
                             timeout: Any = None, **kwargs: Any) -> int:  # fmt: skip
        self.calls.append(("set_gripper_position", pos))
        if not 0 <= pos <= 850:
            return -8
        self.gripper_target = float(pos)
        return 0

    def get_gripper_position(self, **kwargs: Any) -> tuple[int, float | None]:
        delta = np.clip(self.gripper_target - self.gripper_pos, -self.gripper_step, self.gripper_step)
        new = self.gripper_pos + float(delta)
        if self.gripper_block is not None and delta < 0:
            new = max(new, self.gripper_block)
        self.gripper_pos = new
        return 0, self.gripper_pos

    def get_gripper_err_code(self, **kwargs: Any) -> tuple[int, int]:
        return 0, self.gripper_err

    def disconnect(self) -> None:
        self.calls.append(("disconnect", None))
        self.connected = False
