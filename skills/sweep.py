"""A look-around sweep, stepped once per tick: turn the base in place with the wrist camera at a pitch.

LookAround, Explore (at its goal) and Reacquire (a sector around the cached target) all look around the same way,
so the motion lives here, as a non-blocking stepper like `skills.base_motion.BaseMotion`: `start()` once,
`step()` every tick until it says done, `stop()` whenever the leaf ends.

A sweep is a list of phases. Each phase tilts the camera to its pitch (`skills.camera_view.move_arm`), turns the
base to its start heading when it has one (a sector's edge), and then turns the base at its speed until it has
covered its span. The turn is measured on SLAM's heading, so a phase covers its span in the map frame however the
base's own odometry drifts. The frames reach the memory through perception, beside the tree; a slow turn gives
overlapping frames (at SLAM's 5 Hz and 0.5 rad/s, 6° apart, a tenth of the camera's field of view).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from drivers.interfaces import Robot, wrap_angle
from skills.camera_view import look_configuration, move_arm
from skills.config import NavigationConfig

TURN_GAIN = 1.5
"""rad/s of turn rate per rad of heading error while turning to a phase's start heading."""

HEADING_TOLERANCE = math.radians(4.0)
"""A phase's start heading is reached within this angle."""


@dataclass(frozen=True)
class SweepPhase:
    """One turn of a sweep.

    Attributes:
        pitch: the camera's pitch below the horizon during the turn (deg).
        speed: the turn rate (rad/s), clipped to the base's limit.
        span: how far to turn (rad); 0 only tilts the camera (and turns to `start_heading`).
        direction: +1 turns counter-clockwise, -1 clockwise.
        start_heading: turn to this map heading (rad) first, or None to start where the base points.
    """

    pitch: float
    speed: float
    span: float
    direction: float = 1.0
    start_heading: float | None = None


def look_around_phases(config: NavigationConfig, span: float = 2 * math.pi) -> list[SweepPhase]:
    """The full look-around: a quick low turn for the floor (skipped when `floor_speed` is 0), then a slower
    raised one for the table tops and beyond.

    Args:
        config: `floor_pitch`, `floor_speed`, `look_pitch`, `look_speed`.
        span: radians each turn covers.
    """
    phases = [SweepPhase(config.look_pitch, config.look_speed, span)]
    if config.floor_speed > 0:
        phases.insert(0, SweepPhase(config.floor_pitch, config.floor_speed, span))
    return phases


def table_top_look(config: NavigationConfig) -> NavigationConfig:
    """The look's parameters at a place whose floor is mapped already (a known place looked at again, the place
    a target was judged gone from): the table-top turn only (`floor_speed` 0). The floor turn maps the floor near
    the base; the table-top turn sees the floor from about 1.2 m out too."""
    return replace(config, floor_speed=0.0)


def sector_phases(centre: float, width: float, pitch: float, speed: float) -> list[SweepPhase]:
    """Face `centre`, then sweep a sector of `width` radians around it (from its right edge to its left).

    Args:
        centre: the sector's middle, a map heading (rad).
        width: the sector's full width (rad).
        pitch: the camera's pitch (deg below the horizon).
        speed: the turn rate (rad/s).
    """
    return [
        SweepPhase(pitch, speed, 0.0, start_heading=centre),
        SweepPhase(pitch, speed, width, 1.0, start_heading=wrap_angle(centre - width / 2)),
    ]


def covering_sector(
    points: np.ndarray, base_xy: tuple[float, float], coverage: float = 0.9, bins: int = 36
) -> tuple[float, float] | None:
    """The narrowest sector of headings from the base that holds `coverage` of the points (a look need not turn
    where nothing is left to see), as (centre, width) in radians; None when no sector under 270° does (or there are
    no points): then the look is a full turn.

    Args:
        points: (k, 2) floor-plan points worth seeing (unknown cells, cells unseen since some moment).
        base_xy: the base's (x, y).
        coverage: the share of the points the sector must hold.
        bins: heading bins of the histogram the sector is made of.
    """
    if len(points) == 0:
        return None
    rel = np.asarray(points, np.float64) - np.asarray(base_xy, np.float64)
    angles = np.mod(np.arctan2(rel[:, 1], rel[:, 0]), 2 * math.pi)
    counts = np.bincount(np.minimum((angles / (2 * math.pi) * bins).astype(int), bins - 1), minlength=bins)
    need = coverage * counts.sum()
    doubled = np.concatenate([counts, counts])
    sums = np.concatenate([[0], np.cumsum(doubled)])
    bin_width = 2 * math.pi / bins
    for span in range(1, int(bins * 0.75)):
        totals = sums[span : span + bins] - sums[:bins]  # sector of `span` bins starting at each bin
        start = int(np.argmax(totals))
        if totals[start] >= need:
            return wrap_angle((start + span / 2) * bin_width), span * bin_width
    return None


def sector_look_phases(config: NavigationConfig, centre: float, width: float) -> list[SweepPhase]:
    """The look-around over a sector only: the floor turn from its right edge to its left (when `floor_speed` is
    not 0), then the raised turn back; the camera's field of view covers half of it beyond each edge.

    Args:
        config: `floor_pitch`, `floor_speed`, `look_pitch`, `look_speed`.
        centre: the sector's middle, a map heading (rad).
        width: its full width (rad).
    """
    right, left = wrap_angle(centre - width / 2), wrap_angle(centre + width / 2)
    if config.floor_speed <= 0:
        return [SweepPhase(config.look_pitch, config.look_speed, width, 1.0, start_heading=right)]
    return [
        SweepPhase(config.floor_pitch, config.floor_speed, width, 1.0, start_heading=right),
        SweepPhase(config.look_pitch, config.look_speed, width, -1.0, start_heading=left),
    ]


class Sweep:
    """Turn the base through the phases, one tick at a time.

    Args:
        robot: the robot's devices (base, arm, SLAM, clock).
        phases: the turns, in order.

    Raises:
        ValueError: no phases, a phase with a negative span or a speed that is not positive.
    """

    def __init__(self, robot: Robot, phases: Sequence[SweepPhase]) -> None:
        if not phases:
            raise ValueError("a sweep needs at least one phase")
        for phase in phases:
            if phase.span < 0 or phase.speed <= 0:
                raise ValueError(f"a sweep phase needs span >= 0 and speed > 0, got {phase}")
        self.robot = robot
        self.phases = list(phases)
        self.index = -1
        self.turned = 0.0
        self.done = False
        self._arm_ready_at = 0.0
        self._heading_pending = False
        self._last_heading = 0.0

    @property
    def phase(self) -> SweepPhase:
        """The phase under way (the last one once done)."""
        return self.phases[max(self.index, 0)]

    def start(self) -> None:
        """Begin the first phase (tilts the camera).

        Raises:
            DriverError: the arm refused the wrist motion.
        """
        self.index = -1
        self.done = False
        self._next_phase()

    def _next_phase(self) -> None:
        self.index += 1
        phase = self.phases[self.index]
        self.turned = 0.0
        self._heading_pending = phase.start_heading is not None
        self._last_heading = self.robot.slam.base_pose().theta
        self._arm_ready_at = self.robot.clock.now() + move_arm(self.robot.arm, look_configuration(phase.pitch))

    def step(self) -> bool:
        """Send this tick's turn command; True once every phase is done (the base is then stopped).

        Raises:
            DriverError: the base reported a contact or a fault (it has stopped).
        """
        if self.done:
            return True
        phase = self.phases[self.index]
        theta = self.robot.slam.base_pose().theta
        limit = self.robot.base.limits.max_wz
        if self._heading_pending:
            assert phase.start_heading is not None
            error = wrap_angle(phase.start_heading - theta)
            if abs(error) > HEADING_TOLERANCE:
                # Turning to the edge of a sector may overlap the camera's tilt: both take a second or two.
                wz = max(-limit, min(limit, TURN_GAIN * error))
                self.robot.base.set_velocity(0.0, 0.0, max(-phase.speed * 2, min(phase.speed * 2, wz)))
                return False
            self._heading_pending = False
            self._last_heading = theta
        if self.robot.clock.now() < self._arm_ready_at:
            self.robot.base.stop()  # frames taken while the camera tilts see the wrong band: wait for it
            return False
        self.turned += abs(wrap_angle(theta - self._last_heading))
        self._last_heading = theta
        if self.turned >= phase.span:
            self.robot.base.stop()
            if self.index + 1 < len(self.phases):
                self._next_phase()
                return False
            self.done = True
            return True
        self.robot.base.set_velocity(0.0, 0.0, phase.direction * min(phase.speed, limit))
        return False

    def stop(self) -> None:
        """Stop the base (a base's stop never raises)."""
        self.robot.base.stop()

    def describe(self) -> str:
        """What the sweep is doing, for a leaf's feedback."""
        phase = self.phase
        if self.done:
            return "swept"
        if self._heading_pending and phase.start_heading is not None:
            return f"turning to {math.degrees(phase.start_heading):.0f}° to look, camera at {phase.pitch:.0f}°"
        if self.robot.clock.now() < self._arm_ready_at:
            return f"tilting the camera to {phase.pitch:.0f}°"
        return (
            f"looking around at {phase.pitch:.0f}°: {math.degrees(self.turned):.0f}/{math.degrees(phase.span):.0f}°"
            f" (turn {self.index + 1}/{len(self.phases)})"
        )


__all__ = [
    "Sweep",
    "SweepPhase",
    "covering_sector",
    "look_around_phases",
    "sector_look_phases",
    "sector_phases",
    "table_top_look",
]
