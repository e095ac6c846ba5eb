"""Driving the base one tick at a time: pure pursuit on an omnidirectional base, turns where there is room.

These tests drive a kinematic stand-in for the base (it integrates the commanded velocity, and can be told to
report a contact), so they check the controller alone; the skill tests drive the simulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import BaseLimits, CollisionStop, MotionState, MotionStatus, Pose2D, Twist2D
from skills.base_motion import BaseMotion, FollowConfig, MotionResult

ORIGIN = Pose2D(0.0, 0.0, 0.0)


class FakeBase:
    """An ideal omnidirectional base: the commanded velocity, held for one step."""

    def __init__(self, pose: Pose2D = ORIGIN) -> None:
        self.pose = pose
        self.command = (0.0, 0.0, 0.0)
        self.contact_at: float | None = None  # x where it touches something
        self.commands: list[tuple[float, float, float]] = []

    @property
    def limits(self) -> BaseLimits:
        return BaseLimits()

    def set_velocity(self, vx: float, vy: float, wz: float) -> None:
        if self.contact_at is not None and self.pose.x >= self.contact_at:
            raise CollisionStop("base", "the base touched a box and stopped")
        self.command = (vx, vy, wz)
        self.commands.append(self.command)

    def stop(self) -> None:
        self.command = (0.0, 0.0, 0.0)

    def odometry(self) -> Pose2D:
        return self.pose

    def velocity(self) -> Twist2D:
        return Twist2D(*self.command)

    def status(self) -> MotionStatus:
        return MotionStatus(MotionState.RUNNING if any(self.command) else MotionState.SUCCEEDED)

    def advance(self, dt: float) -> None:
        vx, vy, wz = self.command
        self.pose = self.pose.compose(Pose2D(vx * dt, vy * dt, wz * dt))


class FakeSlam:
    def __init__(self, base: FakeBase) -> None:
        self.base = base

    def base_pose(self) -> Pose2D:
        return self.base.pose


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def drive(motion: BaseMotion, base: FakeBase, clock: FakeClock, seconds: float = 30.0) -> MotionResult:
    result = MotionResult.RUNNING
    while clock.t < seconds:
        result = motion.step()
        if result is not MotionResult.RUNNING:
            return result
        base.advance(0.1)
        clock.t += 0.1
    return result


def make(pose: Pose2D = ORIGIN) -> tuple[BaseMotion, FakeBase, FakeClock]:
    base, clock = FakeBase(pose), FakeClock()
    return BaseMotion(base, FakeSlam(base), clock), base, clock  # type: ignore[arg-type]


def test_the_base_follows_a_path_to_its_end_and_stops() -> None:
    motion, base, clock = make()
    path = np.array([[0.5, 0.0], [1.0, 0.5], [1.0, 1.5], [2.0, 1.5]])
    motion.follow(path)
    assert drive(motion, base, clock) is MotionResult.ARRIVED
    assert math.hypot(base.pose.x - 2.0, base.pose.y - 1.5) <= FollowConfig().goal_tolerance
    assert base.command == (0.0, 0.0, 0.0)
    # every command stayed within the base's limits, and the base turned along its travel (it ends heading +x)
    limits = BaseLimits()
    assert all(abs(vx) <= limits.max_vx + 1e-9 and abs(vy) <= limits.max_vy + 1e-9 for vx, vy, _ in base.commands)
    assert any(wz > 0.1 for _, _, wz in base.commands) and any(wz < -0.1 for _, _, wz in base.commands)
    assert abs(base.pose.theta) < math.radians(30)


def test_it_faces_a_point_at_the_end_and_turns_in_place() -> None:
    motion, base, clock = make()
    motion.follow(np.array([[1.0, 0.0]]), face=(1.0, 2.0))
    assert drive(motion, base, clock) is MotionResult.ARRIVED
    facing = math.atan2(2.0 - base.pose.y, 1.0 - base.pose.x)
    assert abs(base.pose.theta - facing) <= FollowConfig().heading_tolerance
    motion.turn(heading=-math.pi / 2)
    assert drive(motion, base, clock, seconds=clock.t + 10) is MotionResult.ARRIVED
    assert abs(base.pose.theta + math.pi / 2) <= FollowConfig().heading_tolerance
    assert math.hypot(base.pose.x - 1.0, base.pose.y) < 0.1  # turning did not move it


def test_it_does_not_swing_its_corners_where_there_is_no_room() -> None:
    motion, base, clock = make()
    # 0.3 m from furniture everywhere: it keeps its heading until the end of the path, then turns
    motion.follow(np.array([[1.0, 0.0], [1.0, 1.0]]), clearance=lambda x, y: 0.3)
    headings = []
    while motion.step() is MotionResult.RUNNING and clock.t < 20:
        headings.append(base.pose.theta)
        base.advance(0.1)
        clock.t += 0.1
    assert max(abs(h) for h in headings[:15]) < 1e-6
    # and it went slowly there
    assert max(math.hypot(vx, vy) for vx, vy, _ in base.commands) <= FollowConfig().cruise_speed * 0.3 / 0.6 + 1e-6


def test_a_contact_ends_the_motion_as_blocked_and_stops_the_base() -> None:
    motion, base, clock = make()
    base.contact_at = 0.5
    motion.follow(np.array([[2.0, 0.0]]))
    assert drive(motion, base, clock) is MotionResult.BLOCKED
    assert "touched a box" in motion.blocked_reason and base.command == (0.0, 0.0, 0.0)


def test_no_progress_for_a_while_is_blocked_too() -> None:
    motion, base, clock = make()
    motion.follow(np.array([[2.0, 0.0]]))
    base.advance = lambda dt: None  # type: ignore[method-assign]  # wheels spinning in place
    assert drive(motion, base, clock) is MotionResult.BLOCKED
    assert "no progress" in motion.blocked_reason
    assert clock.t <= FollowConfig().stall_time + 0.5


def test_after_a_contact_the_base_backs_off_before_it_reports_blocked() -> None:
    motion, base, clock = make()
    touched: list[float] = []
    command = base.set_velocity

    def touch_once(vx: float, vy: float, wz: float) -> None:
        if base.pose.x >= 0.5 and not touched:
            touched.append(base.pose.x)
            base.command = (0.0, 0.0, 0.0)  # the base stopped at the contact
            raise CollisionStop("base", "the base touched a table leg and stopped")
        command(vx, vy, wz)

    base.set_velocity = touch_once  # type: ignore[method-assign]
    motion.follow(np.array([[2.0, 0.0]]))
    assert drive(motion, base, clock) is MotionResult.BLOCKED
    assert motion.contact_pose is not None and motion.contact_pose.x == touched[0]
    # it reversed slowly for a second: 0.15 m back from where it touched, without turning
    assert touched[0] - base.pose.x == pytest.approx(
        FollowConfig().backoff_speed * FollowConfig().backoff_time, abs=0.03
    )
    assert base.command == (0.0, 0.0, 0.0)
