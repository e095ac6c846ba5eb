"""The steps a manipulation leaf runs one after another, one tick at a time: move the arm, move the gripper, close
on the object, wait for a fresh image, drive the base a little, or decide what comes next.

Pickup and Place are long scripts (look, approach, open, pre-grasp, descend, close, lift, stow...). Each leaf
keeps a queue of `Step`s (`StepQueue`); every tick polls the step at its head, which never blocks: a motion is
started in `start` and watched in `poll`. A step may be a `Decide`, which runs a function once and puts the
steps it returns at the head of the queue: that is how the script branches on what the camera saw, and how a
motion is planned from the configuration the arm has *when it starts*, not when the script was written.

A failing step raises `dream_bt.nodes.action_node.LeafFailure` with a reason the tree can act on; `stop()` stops
whatever the current step started (the arm, the gripper, the base).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from dream_bt.nodes.action_node import LeafFailure
from drivers.interfaces import CollisionStop, DriverError, JointTrajectory, MotionState, Pose2D, Robot
from skills.base_motion import BaseMotion, FollowConfig, MotionResult


@dataclass
class StepContext:
    """What the steps act on.

    Attributes:
        robot: the robot's devices.
        memory: the spatio-semantic memory (its newest images).
        held_width: the gripper's width on the object once a grasp closed on it (None: nothing held).
    """

    robot: Robot
    memory: object
    held_width: float | None = None
    notes: list[str] = field(default_factory=list)

    def now(self) -> float:
        """Robot time (s)."""
        return float(self.robot.clock.now())

    def joints(self) -> np.ndarray:
        """The arm's joint positions now."""
        return np.asarray(self.robot.arm.joint_state().positions, np.float64)


class Step(Protocol):
    """One step of a manipulation script."""

    label: str

    def start(self, ctx: StepContext) -> None:
        """Begin (start a motion); may raise LeafFailure."""

    def poll(self, ctx: StepContext) -> bool:
        """Advance one tick; True when done; may raise LeafFailure."""

    def stop(self, ctx: StepContext) -> None:
        """Stop what `start` began (never raises)."""


def _device_failure(error: DriverError, during: str) -> LeafFailure:
    """A driver's error as the leaf's failure, naming the step it ended (a contact is ``blocked``)."""
    reason = "blocked" if isinstance(error, CollisionStop) else "device"
    return LeafFailure(reason, f"{error.device}, {during}: {error.reason}")


@dataclass
class ArmMove:
    """Plan a trajectory from the arm's configuration at start, execute it, and wait for it to end.

    Attributes:
        label: what the motion is for ("to the pre-grasp").
        plan: the configuration now -> the trajectory (raises LeafFailure when there is none; None: nothing to do,
            the step ends at once).
        watch_held: fail with ``dropped`` as soon as the gripper's width falls this far under the width it held
            the object at (None: not watched; the object is not held yet).
        slack_s: how much longer than the trajectory's duration the motion may take before it times out.
    """

    label: str
    plan: Callable[[np.ndarray], JointTrajectory | None]
    watch_held: float | None = None
    slack_s: float = 2.0
    _deadline: float = 0.0
    _skipped: bool = False

    def start(self, ctx: StepContext) -> None:
        trajectory = self.plan(ctx.joints())
        self._skipped = trajectory is None
        if trajectory is None:
            return
        try:
            ctx.robot.arm.execute(trajectory)
        except DriverError as error:
            raise _device_failure(error, self.label) from None
        self._deadline = ctx.now() + trajectory.duration + self.slack_s

    def poll(self, ctx: StepContext) -> bool:
        if self._skipped:
            return True
        if self.watch_held is not None:
            check_held(ctx, self.watch_held, self.label)
        status = ctx.robot.arm.status()
        if status.state is MotionState.FAILED:
            if status.error is not None:
                raise _device_failure(status.error, self.label)
            raise LeafFailure("device", f"the arm failed {self.label}")
        if status.state is MotionState.STOPPED:
            raise LeafFailure("device", f"the arm stopped before it finished {self.label}")
        if status.done:
            return True
        if ctx.now() > self._deadline:
            raise LeafFailure("timeout", f"the arm did not finish {self.label} in time")
        return False

    def stop(self, ctx: StepContext) -> None:
        ctx.robot.arm.stop()


def check_held(ctx: StepContext, tolerance: float, during: str) -> None:
    """Fail with ``dropped`` when the gripper has closed more than `tolerance` past the width it held the object
    at: the fingers, no longer stopped by the object, went on closing (the object slipped out)."""
    if ctx.held_width is None:
        return
    width = float(ctx.robot.gripper.width())
    if width < ctx.held_width - tolerance:
        ctx.held_width = None
        raise LeafFailure(
            "dropped",
            f"the object slipped out of the gripper {during}: the fingers closed to {width * 1000:.0f} mm",
        )


@dataclass
class GripperTo:
    """Move the fingers to a width and wait (open before a grasp, open to let go)."""

    label: str
    width: float
    timeout_s: float = 3.0
    _deadline: float = 0.0

    def start(self, ctx: StepContext) -> None:
        try:
            ctx.robot.gripper.move_to(self.width)
        except DriverError as error:
            raise _device_failure(error, self.label) from None
        self._deadline = ctx.now() + self.timeout_s

    def poll(self, ctx: StepContext) -> bool:
        status = ctx.robot.gripper.status()
        if status.state is MotionState.FAILED and status.error is not None:
            raise _device_failure(status.error, self.label)
        if status.done:
            if self.width >= ctx.robot.gripper.range_m[1] - 1e-6:
                ctx.held_width = None  # opened fully: nothing is held any more
            return True
        if ctx.now() > self._deadline:
            raise LeafFailure("timeout", f"the gripper did not finish {self.label} in time")
        return False

    def stop(self, ctx: StepContext) -> None:
        ctx.robot.gripper.stop()


@dataclass
class CloseOnObject:
    """Close the gripper in small steps while watching its width (DREAM Sec. III-C).

    Each step commands `step` metres narrower than the width now; a step that moves the fingers less than `stall`
    means they met the object: it is held at that width. Reaching the mechanical limit without a stall means the
    fingers closed on nothing (``grasp_failed``).

    Attributes:
        step: the closing increment (m; the paper's 5 mm).
        stall: under this motion a step counts as stopped by the object (m).
        squeeze: after the stall, the fingers are told to close this much further, so that they keep their grip
            and close visibly if the object slips out later (m).
    """

    label: str
    step: float = 0.005
    stall: float = 0.001
    squeeze: float = 0.01
    timeout_s: float = 6.0
    _before: float = 0.0
    _deadline: float = 0.0

    def start(self, ctx: StepContext) -> None:
        self._deadline = ctx.now() + self.timeout_s
        self._command(ctx)

    def _command(self, ctx: StepContext) -> None:
        low = ctx.robot.gripper.range_m[0]
        self._before = float(ctx.robot.gripper.width())
        try:
            ctx.robot.gripper.move_to(max(low, self._before - self.step))
        except DriverError as error:
            raise _device_failure(error, self.label) from None

    def poll(self, ctx: StepContext) -> bool:
        gripper = ctx.robot.gripper
        if not gripper.status().done:
            if ctx.now() > self._deadline:
                raise LeafFailure("timeout", "the gripper did not finish closing in time")
            return False
        width = float(gripper.width())
        low = gripper.range_m[0]
        if self._before - width < self.stall and width > low + self.stall:
            ctx.held_width = width
            gripper.move_to(max(low, width - self.squeeze))
            ctx.notes.append(f"closed on the object at {width * 1000:.0f} mm")
            return True
        if width <= low + self.stall:
            raise LeafFailure("grasp_failed", "the gripper closed on nothing: the object was not between the fingers")
        self._command(ctx)
        return False

    def stop(self, ctx: StepContext) -> None:
        if ctx.held_width is None:
            ctx.robot.gripper.stop()  # a held object stays squeezed; only an unfinished close is stopped


@dataclass
class AwaitImage:
    """Wait until the memory holds `count` images taken at or after `since` (robot time; None: when the step
    starts, i.e. once the motion before it has ended): what the camera shows now, seen more than once (a detector
    or a verifier misses now and then). The first one's id goes to `found`."""

    label: str
    since: float | None
    found: Callable[[int], None]
    count: int = 3
    timeout_s: float = 3.0
    _deadline: float = 0.0

    def start(self, ctx: StepContext) -> None:
        if self.since is None:
            self.since = ctx.now()
        self._deadline = ctx.now() + self.timeout_s

    def poll(self, ctx: StepContext) -> bool:
        from skills.observe import recent_image_ids

        ids = recent_image_ids(ctx.memory, since=self.since, count=None)
        if len(ids) >= self.count:
            self.found(ids[-1])
            return True
        if ctx.now() > self._deadline:
            raise LeafFailure("device", f"no camera image reached the memory {self.label}")
        return False

    def stop(self, ctx: StepContext) -> None:
        pass


@dataclass
class BaseTo:
    """Drive the base straight to a nearby pose (the last few decimetres of docking), slowly.

    With `best_effort`, a contact or a stall on the way ends the step where the base stands (after its back-off):
    the drive was to get nearer, and what the arm can reach from there is for the next steps to find out.
    """

    label: str
    goal: Pose2D
    speed: float = 0.15
    best_effort: bool = False
    timeout_s: float = 15.0
    _motion: BaseMotion | None = None
    _deadline: float = 0.0

    def start(self, ctx: StepContext) -> None:
        robot = ctx.robot
        config = FollowConfig(cruise_speed=self.speed, min_speed=min(0.08, self.speed), goal_tolerance=0.03)
        self._motion = BaseMotion(robot.base, robot.slam, robot.clock, config)
        self._motion.follow(np.array([[self.goal.x, self.goal.y]]), heading=self.goal.theta)
        self._deadline = ctx.now() + self.timeout_s

    def poll(self, ctx: StepContext) -> bool:
        assert self._motion is not None
        try:
            result = self._motion.step()
        except DriverError as error:
            raise _device_failure(error, self.label) from None
        if result is MotionResult.BLOCKED:
            if self.best_effort:
                ctx.notes.append(f"stopped {self.label}: {self._motion.blocked_reason}")
                return True
            raise LeafFailure("blocked", f"the base could not drive {self.label}: {self._motion.blocked_reason}")
        if result is MotionResult.ARRIVED:
            return True
        if ctx.now() > self._deadline:
            self._motion.stop()
            raise LeafFailure("timeout", f"the base did not finish {self.label} in time")
        return False

    def stop(self, ctx: StepContext) -> None:
        if self._motion is not None:
            self._motion.stop()
        else:
            ctx.robot.base.stop()


@dataclass
class Decide:
    """Run `decide` once; the steps it returns run next (before the rest of the queue)."""

    label: str
    decide: Callable[[StepContext], Iterable[Step]]
    produced: list[Step] = field(default_factory=list)

    def start(self, ctx: StepContext) -> None:
        self.produced = list(self.decide(ctx))

    def poll(self, ctx: StepContext) -> bool:
        return True

    def stop(self, ctx: StepContext) -> None:
        pass


class StepQueue:
    """The steps still to run, the head one running."""

    def __init__(self, steps: Iterable[Step] = ()) -> None:
        self._queue: deque[Step] = deque(steps)
        self._current: Step | None = None

    @property
    def current(self) -> Step | None:
        """The step running now (None: between steps or done)."""
        return self._current

    def __len__(self) -> int:
        return len(self._queue) + (self._current is not None)

    def extend(self, steps: Iterable[Step]) -> None:
        """Add steps at the end."""
        self._queue.extend(steps)

    def tick(self, ctx: StepContext, max_steps: int = 8) -> bool:
        """Advance: start the head step if none runs, poll it, and go on to the next when it is done (steps that
        finish at once, like a `Decide`, do not cost a tick each, up to `max_steps` in one tick).

        Returns:
            True when every step is done.

        Raises:
            LeafFailure: a step failed (it has been stopped).
        """
        for _ in range(max_steps):
            if self._current is None:
                if not self._queue:
                    return True
                self._current = self._queue.popleft()
                try:
                    self._current.start(ctx)
                except LeafFailure:
                    self.stop(ctx)
                    raise
            try:
                done = self._current.poll(ctx)
            except LeafFailure:
                self.stop(ctx)
                raise
            if not done:
                return False
            if isinstance(self._current, Decide):
                self._queue.extendleft(reversed(self._current.produced))
            self._current = None
        return not self._queue and self._current is None

    def stop(self, ctx: StepContext) -> None:
        """Stop the running step and drop the rest."""
        if self._current is not None:
            self._current.stop(ctx)
        self._current = None
        self._queue.clear()


__all__ = [
    "ArmMove",
    "AwaitImage",
    "BaseTo",
    "CloseOnObject",
    "Decide",
    "GripperTo",
    "Step",
    "StepContext",
    "StepQueue",
    "check_held",
]
