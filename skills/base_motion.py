"""Driving the omnidirectional base one tick at a time: follow waypoints, turn in place, stop.

The controllers read the base pose from SLAM (`Slam.base_pose`, the map frame the memory and the plans live in)
and send one velocity command per tick (`Base.set_velocity`, held by the base for `command_timeout_s`, so a
halted tree leaves a base that stops by itself too). They never block: `step()` sends the next command and says
where the motion stands.

Following is pure pursuit on an omnidirectional base (the Ranger Mini drives sideways): the velocity points at a
carrot `lookahead` ahead on the path, in the map frame, turned into the base frame; the speed is the cruise
speed, scaled down near obstacles (`slow_clearance`) and at the end of the path, within `BaseLimits`. The heading
is controlled apart from the translation: it turns towards `face` (a point) or `heading`, or by default along the
direction of travel, so that the wrist camera (which looks ahead) sees the path before the base drives it, and the
base's narrow side leads through doors. The base is rectangular, so it turns only where its circumscribed circle
is clear (`turn_clearance`); elsewhere it keeps its heading and finishes the turn where there is room, or at the
end.

A contact (`CollisionStop`), or no progress for `stall_time` seconds, ends the motion as BLOCKED so the leaf can
replan. After a contact the base first backs off (Nav2's BackUp recovery): it reverses the command that met it,
slowly, for `backoff_time`, so the replan starts from a pose that is not touching anything; `contact_pose` keeps
where the contact was. A second contact while backing off ends the back-off at once.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from drivers.interfaces import Base, Clock, CollisionStop, DriverError, Pose2D, Slam, wrap_angle
from drivers.robot.model import FOOTPRINT_M

ClearanceFn = Callable[[float, float], float]
"""Metres from a map point (x, y) to the nearest known obstacle (inf when none is known)."""


HEADING_LAG_STOP = math.radians(45.0)
"""Following a heading profile, the speed falls linearly to a crawl as the heading lags this far behind it."""


class MotionResult(enum.Enum):
    """Where a base motion stands after a tick."""

    RUNNING = "running"
    ARRIVED = "arrived"
    BLOCKED = "blocked"


@dataclass(frozen=True)
class FollowConfig:
    """Path following.

    Attributes:
        cruise_speed: speed on open floor (m/s), clipped to the base's limits.
        min_speed: the lowest speed near obstacles (m/s).
        lookahead: distance of the pursuit point ahead on the path (m).
        slow_clearance: under this clearance (m) the speed falls towards `min_speed`.
        turn_clearance: the base turns only where its centre is at least this far from obstacles (m): the
            circumscribed radius of the 0.74 x 0.50 m footprint plus a margin.
        goal_tolerance: the path's end is reached within this distance (m).
        heading_tolerance: a turn is done within this angle (rad).
        turn_gain: rad/s of turn rate per rad of heading error.
        stall_time: seconds without 2 cm of progress before the motion is BLOCKED.
        backoff_time: seconds of reversing after a contact (0: none).
        backoff_speed: the back-off's speed (m/s); its turn rate is limited to 2 rad/s per m/s of it.
    """

    cruise_speed: float = 0.5
    min_speed: float = 0.15
    lookahead: float = 0.35
    slow_clearance: float = 0.6
    turn_clearance: float = 0.5
    goal_tolerance: float = 0.08
    heading_tolerance: float = math.radians(5.0)
    turn_gain: float = 1.5
    stall_time: float = 3.0
    backoff_time: float = 1.0
    backoff_speed: float = 0.15


class BaseMotion:
    """One motion of the base at a time, stepped once per tick.

    Args:
        base: the base device.
        slam: SLAM, for the base pose in the map frame.
        clock: robot time.
        config: the following parameters.
    """

    def __init__(self, base: Base, slam: Slam, clock: Clock, config: FollowConfig | None = None) -> None:
        self.base = base
        self.slam = slam
        self.clock = clock
        self.config = config or FollowConfig()
        self.waypoints = np.zeros((0, 2))
        self.face: tuple[float, float] | None = None
        self.heading: float | None = None
        self.along_path = True
        self.headings: np.ndarray | None = None
        self._near = 0
        self._travel: float | None = None
        self.clearance: ClearanceFn | None = None
        self.index = 0
        self.active = False
        self.blocked_reason = ""
        self.contact_pose: Pose2D | None = None
        self._best_progress = (math.inf, 0.0)  # (distance to go, robot time it was reached)
        self._backoff: tuple[float, tuple[float, float, float]] | None = None  # (until, command)

    # ------------------------------------------------------------------ commands
    def follow(
        self,
        waypoints: np.ndarray,
        *,
        face: tuple[float, float] | None = None,
        heading: float | None = None,
        clearance: ClearanceFn | None = None,
        along_path: bool = True,
        headings: np.ndarray | None = None,
    ) -> None:
        """Start following (n, 2) map waypoints.

        Args:
            waypoints: the path, in the map frame.
            face: turn to face this point (the target), or
            heading: turn to this heading (rad), or
            headings: (n,) the heading at each waypoint (a `skills.navigation.footprint.HeadingProfile`: checked
                against the map, so the base turns wherever it says, and slows while its heading lags), or, with
                none of these,
            along_path: turn along the direction of travel (False: keep the heading).
            clearance: the distance to obstacles at a point (slows the base, and turns only where there is room).

        Raises:
            ValueError: `headings` does not have one heading per waypoint.
        """
        self.waypoints = np.asarray(waypoints, np.float64).reshape(-1, 2)
        if headings is not None and len(headings) != len(self.waypoints):
            raise ValueError(f"{len(headings)} headings for {len(self.waypoints)} waypoints")
        self.headings = None if headings is None else np.asarray(headings, np.float64)
        self._near = 0
        self.face = face
        self.heading = heading
        self.along_path = along_path
        self._travel = None
        self.clearance = clearance
        self.index = 0
        self.active = True
        self.blocked_reason = ""
        self.contact_pose = None
        self._backoff = None
        self._best_progress = (math.inf, self.clock.now())

    def turn(self, *, face: tuple[float, float] | None = None, heading: float | None = None) -> None:
        """Start turning in place to face a point or to a heading."""
        self.follow(np.zeros((0, 2)), face=face, heading=heading, along_path=False)

    def stop(self) -> None:
        """Stop at once (never raises)."""
        self.active = False
        self._backoff = None
        self.base.stop()

    # ------------------------------------------------------------------ one tick
    def pose(self) -> Pose2D:
        """The base pose in the map frame (SLAM's estimate)."""
        return self.slam.base_pose()

    def remaining(self, pose: Pose2D | None = None) -> float:
        """Metres left along the path."""
        pose = pose or self.pose()
        pts = self.waypoints[self.index :]
        if not len(pts):
            return 0.0
        first = math.hypot(pts[0][0] - pose.x, pts[0][1] - pose.y)
        return first + float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())

    def step(self) -> MotionResult:
        """Send this tick's command.

        Returns:
            RUNNING, ARRIVED (the path's end reached and the turn done; the base is told to stop), or BLOCKED (a
            contact or a stall; the base is stopped and `blocked_reason` says why).
        """
        if not self.active:
            return MotionResult.ARRIVED
        if self._backoff is not None:
            return self._back_off()
        pose = self.pose()
        vx_map, vy_map, at_end = self._translation(pose)
        clear = self.clearance(pose.x, pose.y) if self.clearance is not None else math.inf
        wz, turned = self._turn_rate(pose, at_end, clear)
        if at_end and turned:
            self.stop()
            return MotionResult.ARRIVED
        if self._stalled(pose):
            self.stop()
            self.blocked_reason = f"no progress for {self.config.stall_time:.0f} s at ({pose.x:.2f}, {pose.y:.2f})"
            return MotionResult.BLOCKED
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        vx, vy = c * vx_map + s * vy_map, -s * vx_map + c * vy_map
        vx, vy, wz = self._clip(vx, vy, wz)
        try:
            self.base.set_velocity(vx, vy, wz)
        except CollisionStop as stop:
            return self._contact(stop, pose, (vx, vy, wz))
        except DriverError:
            self.stop()
            raise
        return MotionResult.RUNNING

    def _contact(self, stop: CollisionStop, pose: Pose2D, command: tuple[float, float, float]) -> MotionResult:
        """A contact: remember where, then back off along the reverse of the command that met it (or stop there).
        That command, not the last one sent: a base already touching something when the motion starts has sent
        none yet, and would never back off."""
        cfg = self.config
        self.blocked_reason = stop.reason
        self.contact_pose = pose
        vx, vy, wz = command
        speed = math.hypot(vx, vy)
        if cfg.backoff_time <= 0 or (speed < 1e-6 and abs(wz) < 1e-6):
            self.stop()
            return MotionResult.BLOCKED
        scale = cfg.backoff_speed / speed if speed > 1e-6 else 0.0
        back_wz = -wz * min(1.0, 2.0 * cfg.backoff_speed / max(abs(wz), 1e-6)) if abs(wz) > 1e-6 else 0.0
        self._backoff = (self.clock.now() + cfg.backoff_time, (-vx * scale, -vy * scale, back_wz))
        return MotionResult.RUNNING

    def contact_point(self) -> tuple[float, float] | None:
        """After a contact (not a stall), where the base's edge met something: the edge of the footprint in the
        direction it was driving, just beyond (None when there is no contact or no direction to tell it by).
        Marked as an obstacle (`PlanningMap.mark_contact`), it makes the replan go around what the map did not
        show (a table's thin edge, a leg, a shelf's open side)."""
        if self.contact_pose is None or self.blocked_reason.startswith("no progress"):
            return None
        pose = self.contact_pose  # where it touched, before backing off
        pts = self.waypoints[self.index :]
        if not len(pts):
            return None
        dx, dy = float(pts[0][0] - pose.x), float(pts[0][1] - pose.y)
        norm = math.hypot(dx, dy)
        if norm < 1e-6:
            return None
        dx, dy = dx / norm, dy / norm
        # How far the rectangle reaches in that direction (its support function), then just beyond.
        rel = math.atan2(dy, dx) - pose.theta
        reach = abs(math.cos(rel)) * FOOTPRINT_M[0] / 2 + abs(math.sin(rel)) * FOOTPRINT_M[1] / 2 + 0.05
        return pose.x + reach * dx, pose.y + reach * dy

    def _back_off(self) -> MotionResult:
        assert self._backoff is not None
        until, command = self._backoff
        if self.clock.now() >= until:
            self.stop()
            return MotionResult.BLOCKED
        try:
            self.base.set_velocity(*command)
        except CollisionStop as stop:
            self.blocked_reason = f"{self.blocked_reason}; backing off: {stop.reason}"
            self.stop()
            return MotionResult.BLOCKED
        return MotionResult.RUNNING

    def _translation(self, pose: Pose2D) -> tuple[float, float, bool]:
        cfg = self.config
        pts = self.waypoints
        if not len(pts):
            return 0.0, 0.0, True
        # Advance past waypoints the base has come near, then aim at a carrot `lookahead` further on.
        while self.index < len(pts) - 1 and math.hypot(pts[self.index][0] - pose.x, pts[self.index][1] - pose.y) < (
            cfg.lookahead
        ):
            self.index += 1
        goal = pts[-1]
        to_goal = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        if self.index == len(pts) - 1 and to_goal <= cfg.goal_tolerance:
            return 0.0, 0.0, True
        carrot = pts[self.index]
        dx, dy = carrot[0] - pose.x, carrot[1] - pose.y
        d = math.hypot(dx, dy)
        if d < 1e-9:
            return 0.0, 0.0, False
        speed = cfg.cruise_speed
        if self.clearance is not None:
            clear = self.clearance(pose.x, pose.y)
            if clear < cfg.slow_clearance:
                speed = max(cfg.min_speed, speed * clear / cfg.slow_clearance)
        if self.headings is not None:
            # The profile's heading fits here, a lagging one may not: slow down until the turn catches up.
            lag = abs(wrap_angle(self._profile_heading(pose) - pose.theta))
            speed *= max(0.0, 1.0 - lag / HEADING_LAG_STOP) if math.isfinite(lag) else 1.0
        # Slow down to stop on the goal: v = sqrt(2 a d) with a gentle deceleration, and never overshoot a tick.
        speed = min(speed, math.sqrt(2.0 * 0.5 * self.remaining(pose)), 1.2 * to_goal + 0.05)
        if to_goal > 2 * cfg.lookahead:  # the last stretch keeps the heading it arrived with
            self._travel = math.atan2(dy, dx)
        return speed * dx / d, speed * dy / d, False

    def _profile_heading(self, pose: Pose2D) -> float:
        """The profile's heading at the waypoint nearest the base (searched a little behind the carrot)."""
        assert self.headings is not None
        lo = max(self._near, self.index - 12)
        pts = self.waypoints[lo : self.index + 1]
        self._near = lo + int(np.argmin(np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)))
        return float(self.headings[self._near])

    def _profiled(self, pose: Pose2D) -> bool:
        """Whether a heading profile covers the base's stretch of the path (NaN: where the profile gave up)."""
        return self.headings is not None and len(self.headings) > 0 and math.isfinite(self._profile_heading(pose))

    def _desired_heading(self, pose: Pose2D) -> float | None:
        if self._profiled(pose):
            return self._profile_heading(pose)
        if self.face is not None:
            fx, fy = self.face
            if math.hypot(fx - pose.x, fy - pose.y) < 0.05:
                return None
            return math.atan2(fy - pose.y, fx - pose.x)
        if self.heading is not None:
            return self.heading
        return self._travel if self.along_path else None

    def _turn_rate(self, pose: Pose2D, at_end: bool, clearance: float) -> tuple[float, bool]:
        cfg = self.config
        want = self._desired_heading(pose)
        if want is None:
            return 0.0, True
        error = wrap_angle(want - pose.theta)
        if abs(error) <= cfg.heading_tolerance:
            return 0.0, True
        if clearance < cfg.turn_clearance and not at_end and not self._profiled(pose):
            return 0.0, False  # no room to swing the corners: turn later (a heading profile has checked its turns)
        return cfg.turn_gain * error, False

    def _clip(self, vx: float, vy: float, wz: float) -> tuple[float, float, float]:
        lim = self.base.limits
        # Scale the translation as a whole, so the direction is kept.
        scale = max(abs(vx) / lim.max_vx if lim.max_vx else 0.0, abs(vy) / lim.max_vy if lim.max_vy else 0.0, 1.0)
        return vx / scale, vy / scale, float(np.clip(wz, -lim.max_wz, lim.max_wz))

    def _stalled(self, pose: Pose2D) -> bool:
        now = self.clock.now()
        left = self.remaining(pose)
        want = self._desired_heading(pose)
        if want is not None:
            left += 0.3 * abs(wrap_angle(want - pose.theta))  # turning is progress too
        best, since = self._best_progress
        if left < best - 0.02:
            self._best_progress = (left, now)
            return False
        return now - since > self.config.stall_time


__all__ = ["BaseMotion", "ClearanceFn", "FollowConfig", "MotionResult"]
