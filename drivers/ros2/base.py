"""The Ranger Mini over ROS 2: ``geometry_msgs/Twist`` out, ``nav_msgs/Odometry`` in, and a watchdog.

The watchdog is the backend's promise of the `drivers.interfaces.Base` contract: a base stops by itself when
no command arrives for ``command_timeout_s``. It runs on the node's executor thread, on the monotonic clock
(wall time, not robot time: a paused ``/clock`` must not keep the base driving), and sends one zero velocity
when commands stop; :meth:`Ros2Base.stop` (the tree halting) sends one at once. It does not keep sending zeros,
so that a teleoperation joystick on the same topic is not fought with.

Standard messages carry no bumper or collision state, so a contact is inferred from the odometry: a base that
does not follow a command pushed in one direction for ``stall_timeout_s`` (its measured speed under
``stall_fraction`` of the commanded one) is blocked, and `set_velocity` stops it and raises `CollisionStop`, as
the simulator does at a contact (the skills then back off and mark the spot). A base whose odometry goes silent
while it is commanded is lost (`DeviceFault`).
"""

from __future__ import annotations

import contextlib
import math
import threading
import time

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.duration import Duration

from drivers.interfaces import (
    BaseLimits,
    CollisionStop,
    DeviceFault,
    MotionState,
    MotionStatus,
    Pose2D,
    SensorDropout,
    Twist2D,
)
from drivers.ros2.config import BaseConfig
from drivers.ros2.messages import odometry_to_pose2d, odometry_to_twist2d, twist_msg
from drivers.ros2.node import RosNode


def _clip(v: float, limit: float) -> float:
    return max(-limit, min(limit, float(v)))


def _same_direction(a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
    """Whether two commands push the same way (rotation weighted as a point 0.3 m from the centre)."""
    u = (a[0], a[1], 0.3 * a[2])
    w = (b[0], b[1], 0.3 * b[2])
    nu, nw = math.sqrt(sum(x * x for x in u)), math.sqrt(sum(x * x for x in w))
    return nu > 1e-9 and nw > 1e-9 and sum(x * y for x, y in zip(u, w, strict=True)) / (nu * nw) > 0.5


class Ros2Base:
    """The `drivers.interfaces.Base` protocol over a base driver's ``/cmd_vel`` and ``/odom``.

    Args:
        node: the backend's node (the subscription, publisher and watchdog timer are made on it).
        cfg: topics, limits and timeouts.
    """

    def __init__(self, node: RosNode, cfg: BaseConfig) -> None:
        self._cfg = cfg
        self._limits = BaseLimits(cfg.max_vx, cfg.max_vy, cfg.max_wz)
        self._lock = threading.Lock()
        self._odom: Odometry | None = None
        self._odom_at: float | None = None  # monotonic arrival time of the newest odometry
        self._command_at: float | None = None  # monotonic time of the newest nonzero command
        self._state = MotionState.IDLE
        self._push: tuple[float, tuple[float, float, float]] | None = None  # since when the base has not followed
        self.stalls = 0
        """How many times the base did not follow a command (reported as `CollisionStop`)."""
        self.watchdog_stops = 0
        """How many times the watchdog stopped the base (commands stopped arriving)."""
        self._pub = node.publisher(cfg.cmd_vel, Twist)
        node.subscribe(cfg.odom, Odometry, self._on_odom, "base", "base odometry")
        self._timer = node.timer(1.0 / cfg.watchdog_hz, self._watchdog)
        node.on_close(self._stop_and_flush)

    @property
    def limits(self) -> BaseLimits:
        """The velocity limits; commands beyond them are clipped."""
        return self._limits

    def _on_odom(self, msg: Odometry) -> None:
        with self._lock:
            self._odom, self._odom_at = msg, time.monotonic()

    def _watchdog(self) -> None:
        """Zero velocity once when the newest command is older than the timeout."""
        with self._lock:
            expired = self._command_at is not None and time.monotonic() - self._command_at > self._cfg.command_timeout_s
            if expired:
                self._push = None
                self._command_at = None
                self._state = MotionState.STOPPED
                self.watchdog_stops += 1
        if expired:
            self._pub.publish(twist_msg(0.0, 0.0, 0.0))

    def set_velocity(self, vx: float, vy: float, wz: float) -> None:
        """Command a velocity in the base frame, clipped to the limits; the watchdog stops it if not renewed.

        Raises:
            DeviceFault: no odometry for ``odom_timeout_s`` (the base driver is not running): the base is stopped.
        """
        now = time.monotonic()
        with self._lock:
            odom_at = self._odom_at
        if odom_at is None or now - odom_at > self._cfg.odom_timeout_s:
            self.stop()
            age = "never arrived" if odom_at is None else f"is {now - odom_at:.2f} s old"
            raise DeviceFault(
                "base", f"odometry on {self._cfg.odom.name} {age}; the base driver is not running or lost the base"
            )
        lim = self._limits
        cmd = (_clip(vx, lim.max_vx), _clip(vy, lim.max_vy), _clip(wz, lim.max_wz))
        moving = any(c != 0.0 for c in cmd)
        if moving:
            self._check_stall(now, cmd)
        else:
            self._push = None
        with self._lock:
            self._command_at = now if moving else None
            self._state = MotionState.RUNNING if moving else MotionState.STOPPED
        self._pub.publish(twist_msg(*cmd))

    def _check_stall(self, now: float, cmd: tuple[float, float, float]) -> None:
        """Raise `CollisionStop` (after stopping) when the base has not followed this command's direction for
        ``stall_timeout_s``; a new direction (backing off) starts the wait again.

        Raises:
            CollisionStop: the base is blocked.
        """
        push = self._push
        if push is None or not _same_direction(push[1], cmd) or self._follows(cmd):
            self._push = (now, cmd)
            return
        if now - push[0] < self._cfg.stall_timeout_s:
            return
        self._push = None
        self.stalls += 1
        self.stop()
        raise CollisionStop(
            "base",
            f"the base did not follow the command ({cmd[0]:.2f}, {cmd[1]:.2f} m/s, {cmd[2]:.2f} rad/s) for "
            f"{self._cfg.stall_timeout_s:g} s: blocked",
        )

    def _follows(self, cmd: tuple[float, float, float]) -> bool:
        """Whether the measured velocity is at least ``stall_fraction`` of the command (what is commanded of it)."""
        with self._lock:
            msg = self._odom
        if msg is None:
            return True
        v, f = odometry_to_twist2d(msg), self._cfg.stall_fraction
        speed = math.hypot(cmd[0], cmd[1])
        translates = speed < 0.05 or math.hypot(v.vx, v.vy) >= f * speed
        turns = abs(cmd[2]) < 0.1 or abs(v.wz) >= f * abs(cmd[2])
        return translates and turns

    def stop(self) -> None:
        """Zero velocity at once. Never raises."""
        self._push = None
        with self._lock:
            self._command_at = None
            if self._state is MotionState.RUNNING:
                self._state = MotionState.STOPPED
        with contextlib.suppress(Exception):  # a node already shut down: nothing is driving it any more
            self._pub.publish(twist_msg(0.0, 0.0, 0.0))

    def _stop_and_flush(self) -> None:
        """The node is closing: stop, and give the zero velocity a moment to be acknowledged before it goes."""
        self.stop()
        with contextlib.suppress(Exception):
            self._pub.wait_for_all_acked(Duration(seconds=0.5))

    def odometry(self) -> Pose2D:
        """The base pose in the odometry frame, from the newest ``nav_msgs/Odometry``.

        Raises:
            SensorDropout: no odometry has arrived yet.
        """
        return odometry_to_pose2d(self._newest())

    def velocity(self) -> Twist2D:
        """The measured velocity in the base frame (the odometry's twist).

        Raises:
            SensorDropout: no odometry has arrived yet.
        """
        return odometry_to_twist2d(self._newest())

    def _newest(self) -> Odometry:
        with self._lock:
            msg = self._odom
        if msg is None:
            raise SensorDropout("base", f"no odometry on {self._cfg.odom.name} yet")
        return msg

    def status(self) -> MotionStatus:
        """RUNNING while a nonzero command is in force; STOPPED after stop() or the watchdog; IDLE before."""
        with self._lock:
            return MotionStatus(self._state)
