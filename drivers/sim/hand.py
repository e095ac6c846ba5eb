# ruff: noqa: N802, N806 - math names (T_world_tcp, T_tcp) follow the robotics convention
"""The simulated hand: the parallel gripper's fingers and the object they hold.

One concept, split out of the simulator so that the gripper's physics reads on its own: the fingers' opening and
motion status, what they close on (`drivers.sim.grasping.grasp_candidate`), attaching an object, the seeded
per-grasp slip draw and its check, carrying the held object with the TCP, and letting it go (a release or a slip),
after which it lands where it falls (`drivers.sim.landing.land`). The simulator owns one `SimHand`, steps it once
per control tick after the arm, and forwards its gripper commands to it.

The hand knows the robot it is mounted on only through :class:`HandMount` (the time, the configuration, the base
and TCP poses), so this module does not import `drivers.sim.simulator` and the two modules do not import each other.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import MotionState, MotionStatus
from drivers.sim.devices import SimEvent
from drivers.sim.grasping import GraspConfig, PendingSlip, SlipConfig, draw_slip, grasp_candidate, grasp_quality
from drivers.sim.landing import RobotBasket, land
from drivers.sim.world import World

FloatArray = NDArray[np.float64]

#: The generator of one grasp's slip draw, from the object's name and the grasp's number (1, 2, ... per hand).
SlipRng = Callable[[str, int], np.random.Generator]


class HandConfig(Protocol):
    """The hand's parameters (`drivers.sim.simulator.SimConfig` satisfies it)."""

    @property
    def gripper_speed_mps(self) -> float: ...

    @property
    def grasp(self) -> GraspConfig: ...

    @property
    def slip(self) -> SlipConfig: ...


class HandMount(Protocol):
    """What the hand reads of the robot it is mounted on (`drivers.sim.simulator.Simulator` satisfies it).

    Read at every use, not cached: the arm and the base move between the hand's steps, and a test may replace the
    simulator's configuration after building it (e.g. a harsher slip model).
    """

    @property
    def time(self) -> float: ...

    @property
    def cfg(self) -> HandConfig: ...

    def T_world_base(self) -> FloatArray: ...

    def T_world_tcp(self) -> FloatArray: ...


class SimHand:
    """The fingers of a parallel gripper and the object they hold. Deterministic for a given `slip_rng`.

    Commands (`move`, `stop`) change the target at once; the fingers move, grasp, release and slip only in `step`.

    Args:
        mount: the robot the hand is on (time, configuration, base and TCP poses).
        world: the world whose objects the fingers grasp and move.
        basket: the robot's rear basket (where a let-go object may land).
        events: the list the hand appends its events to ("grasp", "grasp_failed", "release", "slipped").
        grip_range: the fingers' (closed, open) opening (m); they start open.
        slip_rng: the seeded generator of each grasp's slip draw.
    """

    def __init__(
        self,
        mount: HandMount,
        world: World,
        basket: RobotBasket,
        events: list[SimEvent],
        grip_range: tuple[float, float],
        slip_rng: SlipRng,
    ) -> None:
        self._mount = mount
        self._world = world
        self._basket = basket
        self._events = events
        self._range = grip_range
        self._slip_rng = slip_rng
        self._w = grip_range[1]
        self._target = self._w
        self._status = MotionStatus(MotionState.IDLE)
        self._close_start_w = self._w
        self._held: str | None = None
        self._held_width = 0.0
        self._T_tcp_obj: FloatArray | None = None
        self._grasps = 0
        self._slip: PendingSlip | None = None

    # ------------------------------------------------------------------ state
    @property
    def range(self) -> tuple[float, float]:
        """The fingers' (closed, open) opening (m)."""
        return self._range

    @property
    def width(self) -> float:
        """The fingers' opening now (m)."""
        return float(self._w)

    @property
    def status(self) -> MotionStatus:
        """The fingers' motion status."""
        return self._status

    @property
    def held(self) -> str | None:
        """The name of the object between the fingers, if any."""
        return self._held

    def grasp_candidate(self) -> tuple[str, float, FloatArray] | tuple[None, str, None]:
        """The object the closing fingers would hold: (name, width, new object pose), or (None, why, None)."""
        return grasp_candidate(
            self._world.objects.values(),
            self._mount.T_world_tcp(),
            self._close_start_w,
            self._range[1],
            self._mount.cfg.grasp,
        )

    # ------------------------------------------------------------------ commands
    def move(self, width: float) -> None:
        """Open or close the fingers towards `width` (m).

        Args:
            width: the target opening (m).

        Raises:
            ValueError: the width is outside the gripper's range.
        """
        lo, hi = self._range
        if not (lo - 1e-9 <= width <= hi + 1e-9):
            raise ValueError(f"gripper width {width} m is outside [{lo}, {hi}]")
        self._target = float(width)
        self._status = MotionStatus(MotionState.RUNNING)

    def stop(self) -> None:
        """Stop the fingers where they are."""
        self._target = self._w
        if self._status.state is MotionState.RUNNING:
            self._status = MotionStatus(MotionState.STOPPED)

    # ------------------------------------------------------------------ physics
    def step(self, dt: float) -> None:
        """One control tick, after the arm moved: the fingers move (and grasp or release), the held object
        follows the TCP, and a slipping one drops once the TCP has carried it its drawn distance.

        Args:
            dt: the tick's length (s).
        """
        self._move_fingers(dt)
        self._follow_tcp()
        self._check_slip()

    def _move_fingers(self, dt: float) -> None:
        if self._status.state is not MotionState.RUNNING:
            return
        step = self._mount.cfg.gripper_speed_mps * dt
        w, target = self._w, self._target
        if target > w:  # opening
            self._w = min(target, w + step)
            # What the fingers can close on is what fits between them at their widest since they last closed,
            # however many commands the closing then takes (a skill closes in 5 mm steps).
            self._close_start_w = self._w
            if self._held is not None and self._w > self._held_width + 0.004:
                self._let_go("release", "")
        else:
            if self._held is not None:  # stalled on the held object
                self._status = MotionStatus(MotionState.SUCCEEDED)
                return
            new_w = max(target, w - step)
            # Contact happens when the fingers reach the width of an object between them.
            name, info, pose = self.grasp_candidate()
            if name is not None and isinstance(info, float) and pose is not None and new_w <= info:
                self._w = max(info - self._mount.cfg.grasp.squeeze_m, self._range[0])
                self._attach(name, pose, info)
                self._status = MotionStatus(MotionState.SUCCEEDED)
                return
            self._w = new_w
            if new_w <= target + 1e-12 and new_w <= 0.005 + self._range[0]:
                self._event("grasp_failed", str(info))
        if abs(self._w - self._target) < 1e-9:
            self._status = MotionStatus(MotionState.SUCCEEDED)

    def _attach(self, name: str, pose: FloatArray, width: float) -> None:
        """The fingers hold `name`, centred between them at `pose`, and its slip is drawn."""
        self._held = name
        self._held_width = width
        T_tcp = self._mount.T_world_tcp()
        self._T_tcp_obj = np.linalg.inv(T_tcp) @ pose
        self._world.objects[name].held = True
        self._world.move_object(name, pose, "gripper")
        self._event("grasp", f"{name} ({width * 1000:.0f} mm)")
        # Whether (and when) it slips is drawn now, per grasp, from its own seeded generator.
        self._grasps += 1
        cfg = self._mount.cfg
        quality = grasp_quality(pose, T_tcp, width, self._range[1], cfg.grasp, cfg.slip)
        self._slip = draw_slip(name, quality, T_tcp[:3, 3], self._slip_rng(name, self._grasps), cfg.slip)

    def _follow_tcp(self) -> None:
        """Carry the held object rigidly with the TCP (moving it only when it moved, to keep the layout)."""
        if self._held is None or self._T_tcp_obj is None:
            return
        pose = self._mount.T_world_tcp() @ self._T_tcp_obj
        if not np.allclose(pose, self._world.objects[self._held].pose, atol=1e-9):
            self._world.move_object(self._held, pose, "gripper")

    def _check_slip(self) -> None:
        """Drop a slipping object once the TCP has carried it its drawn distance; the fingers, no longer stalled
        on it, close on to the commanded width (which is how a watching skill sees it go)."""
        slip = self._slip
        if slip is None or self._held != slip.name or not slip.due(self._mount.T_world_tcp()[:3, 3]):
            return
        self._slip = None
        moved = float(np.linalg.norm(self._mount.T_world_tcp()[:3, 3] - slip.start))
        self._let_go("slipped", f"after {moved:.2f} m (p={slip.quality.slip_probability:.2f})")
        self._close_start_w = self._w  # nothing wider than the fingers now are can be caught again
        if self._target < self._w - 1e-9:
            self._status = MotionStatus(MotionState.RUNNING)

    def _let_go(self, kind: str, why: str) -> None:
        """The held object leaves the gripper and lands where it falls (`drivers.sim.landing.land`)."""
        name = self._held
        if name is None:
            return
        self._world.objects[name].held = False
        self._held = None
        self._T_tcp_obj = None
        self._slip = None
        pose, support, _ = land(self._world, self._basket, self._mount.T_world_base(), name)
        self._world.move_object(name, pose, support)
        self._event(kind, f"{name} -> {support}" + (f" ({why})" if why else ""))

    def _event(self, kind: str, detail: str) -> None:
        self._events.append(SimEvent(self._mount.time, kind, detail))
