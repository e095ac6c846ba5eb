"""Time-optimal, jerk-limited arm trajectories with ruckig, sampled as `drivers.interfaces.JointTrajectory`.

Two ways of timing a joint path:

* :func:`rest_to_rest`, for a planner's piecewise-linear path: one ruckig state-to-state calculation per pair of
  consecutive waypoints, at rest at each. Ruckig's phase synchronisation keeps the joints on the straight segment
  between the two (every joint follows the same normalised profile), and stopping at each corner is what keeps
  the arm on the path the planner checked. (Never ruckig's ``intermediate_positions``: that calls a cloud service.)
* :func:`along_path`, for a dense path such as the Cartesian line: the joints follow a cubic spline through the
  points (chord-length parameter s, scipy), and one 1-D ruckig profile on s moves along it without stopping. The
  limits of s come from the spline's derivatives; the samples are then checked against every joint's limits
  (velocity q'ṡ, acceleration q's̈ + q''ṡ², jerk by finite differences) and the profile is slowed and
  recomputed while one is exceeded.

Each sample carries positions and velocities, so a backend interpolates with cubic Hermite segments.
"""

from __future__ import annotations

import itertools
import math
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import ruckig
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from drivers.interfaces import JointTrajectory
from drivers.robot import RobotModel

OK_RESULTS = (ruckig.Result.Working, ruckig.Result.Finished)


@dataclass(frozen=True)
class ArmLimits:
    """Per-joint kinematic limits for timing.

    Attributes:
        velocity: rad/s, shape (6,).
        acceleration: rad/s², shape (6,).
        jerk: rad/s³, shape (6,).
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    @classmethod
    def from_model(
        cls, model: RobotModel, scale: float = 1.0, acceleration_scale: float = 1.0, jerk_scale: float = 1.0
    ) -> ArmLimits:
        """The robot model's limits (2.14 rad/s, 4 rad/s², 40 rad/s³ for the xArm6), each times its scale.

        Raises:
            ValueError: a scale is not in (0, 1].
        """
        for name, value in (("scale", scale), ("acceleration_scale", acceleration_scale), ("jerk_scale", jerk_scale)):
            if not 0.0 < value <= 1.0:
                raise ValueError(f"ArmLimits.from_model: {name} must be in (0, 1]; got {value}")
        return cls(
            np.asarray(model.velocity_limits, dtype=float) * scale,
            np.asarray(model.acceleration_limits, dtype=float) * acceleration_scale,
            np.asarray(model.jerk_limits, dtype=float) * jerk_scale,
        )


class Motion(Protocol):
    """A timed joint motion: its duration, the times a sampling must hit, and its state at a time."""

    @property
    def duration(self) -> float: ...

    @property
    def knots(self) -> list[float]: ...

    def at_time(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


def _calculate(start: ArrayLike, goal: ArrayLike, vel: ArrayLike, acc: ArrayLike, jerk: ArrayLike) -> ruckig.Trajectory:
    """One ruckig state-to-state calculation from rest to rest."""
    a = np.asarray(start, dtype=float).reshape(-1)
    dofs = len(a)
    inp = ruckig.InputParameter(dofs)
    inp.current_position = [float(v) for v in a]
    inp.target_position = [float(v) for v in np.asarray(goal, dtype=float).reshape(-1)]
    inp.max_velocity = [float(v) for v in np.broadcast_to(vel, dofs)]
    inp.max_acceleration = [float(v) for v in np.broadcast_to(acc, dofs)]
    inp.max_jerk = [float(v) for v in np.broadcast_to(jerk, dofs)]
    # Phase synchronisation: every joint follows the same normalised profile, so the arm stays on the straight
    # joint-space segment the planner checked. Ruckig's default (Time) only makes the joints arrive together;
    # measured here, it left a TUCKED-to-basket segment by 0.11 rad, into a table beside the robot.
    inp.synchronization = ruckig.Synchronization.Phase
    traj = ruckig.Trajectory(dofs)
    result = ruckig.Ruckig(dofs).calculate(inp, traj)
    if result not in OK_RESULTS:
        raise ValueError(f"ruckig could not time the motion ({result})")
    return traj


class RestToRest:
    """Consecutive ruckig segments, at rest at every waypoint."""

    def __init__(self, waypoints: Sequence[ArrayLike], limits: ArmLimits) -> None:
        """Time each pair of consecutive waypoints (one ruckig calculation each).

        Raises:
            ValueError: fewer than one waypoint, or ruckig refused the limits.
        """
        points = [np.asarray(w, dtype=float).reshape(-1) for w in waypoints]
        if not points:
            raise ValueError("rest_to_rest needs at least one waypoint")
        self.waypoints = points
        self._segments: list[tuple[float, ruckig.Trajectory]] = []
        t = 0.0
        for a, b in itertools.pairwise(points):
            if np.array_equal(a, b):
                continue
            traj = _calculate(a, b, limits.velocity, limits.acceleration, limits.jerk)
            self._segments.append((t, traj))
            t += float(traj.duration)
        self._duration = t

    @property
    def duration(self) -> float:
        """Seconds from the first waypoint to the last."""
        return self._duration

    @property
    def knots(self) -> list[float]:
        """The times at which the arm rests at a waypoint."""
        return [0.0] + [t0 + float(tr.duration) for t0, tr in self._segments]

    def at_time(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at time ``t`` (clamped to the motion's span)."""
        if not self._segments:
            zero = np.zeros_like(self.waypoints[0])
            return self.waypoints[-1].copy(), zero, zero.copy()
        for t0, traj in self._segments:
            if t <= t0 + float(traj.duration):
                break
        p, v, a = traj.at_time(min(max(t - t0, 0.0), float(traj.duration)))
        return np.array(p), np.array(v), np.array(a)


class PathMotion:
    """A 1-D ruckig profile along a cubic spline through dense joint points (chord-length parameter)."""

    def __init__(self, path: Sequence[ArrayLike], limits: ArmLimits, dt: float = 0.01, retries: int = 8) -> None:
        """Fit the spline and find the fastest profile that keeps every joint within ``limits`` on the samples.

        Raises:
            ValueError: the path is empty, or no profile within the limits was found after ``retries`` slowdowns.
        """
        points = [np.asarray(p, dtype=float).reshape(-1) for p in path]
        if not points:
            raise ValueError("along_path needs at least one point")
        kept = [points[0]] + [b for a, b in itertools.pairwise(points) if np.linalg.norm(b - a) > 1e-9]
        self.start, self.end = points[0], points[-1]
        chords = np.array([np.linalg.norm(b - a) for a, b in itertools.pairwise(kept)])
        self.length = float(chords.sum())
        self._spline: CubicSpline | None = None
        self._s: ruckig.Trajectory | None = None
        if len(kept) < 2:
            return
        s = np.concatenate([[0.0], np.cumsum(chords)])
        # Two points: a straight line; a cubic through them would be the same line, but needs the natural ends.
        self._spline = CubicSpline(s, np.stack(kept), bc_type="natural" if len(kept) < 4 else "not-a-knot")
        grid = np.linspace(0.0, self.length, max(50, 10 * len(kept)))
        d1 = np.max(np.abs(self._spline(grid, 1)), axis=0)
        v_s = float(np.min(limits.velocity / np.maximum(d1, 1e-9)))
        a_s = float(np.min(limits.acceleration / np.maximum(d1, 1e-9)))
        j_s = float(np.min(limits.jerk / np.maximum(d1, 1e-9)))
        for _ in range(retries):
            self._s = _calculate([0.0], [self.length], v_s, a_s, j_s)
            ratio = max_limit_ratios(self, limits, dt / 2.0)
            if max(ratio) <= 1.0:
                return
            # A profile with limits (f v, f² a, f³ j) is the same profile slowed by f: every joint's velocity
            # scales by f, its acceleration by f² and its jerk by f³.
            f = 0.98 * min(1.0, 1.0 / ratio[0], 1.0 / math.sqrt(ratio[1]), 1.0 / math.cbrt(ratio[2]))
            v_s, a_s, j_s = v_s * f, a_s * f * f, j_s * f**3
        raise ValueError(f"along_path: no profile within the joint limits after {retries} slowdowns")

    @property
    def duration(self) -> float:
        """Seconds from the first point to the last."""
        return 0.0 if self._s is None else float(self._s.duration)

    @property
    def knots(self) -> list[float]:
        """The start and the end."""
        return [0.0, self.duration]

    def at_time(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at time ``t`` (clamped to the motion's span)."""
        if self._spline is None or self._s is None:
            zero = np.zeros_like(self.start)
            return self.end.copy(), zero, zero.copy()
        if t >= self.duration:
            zero = np.zeros_like(self.end)
            return self.end.copy(), zero, zero.copy()
        (s,), (sd,), (sdd,) = self._s.at_time(max(t, 0.0))
        s = min(max(s, 0.0), self.length)
        d1 = self._spline(s, 1)
        return self._spline(s), d1 * sd, d1 * sdd + self._spline(s, 2) * sd * sd


def max_limit_ratios(motion: Motion, limits: ArmLimits, dt: float) -> tuple[float, float, float]:
    """The largest |velocity|, |acceleration| and |jerk| over the samples as fractions of the limits (1: at a limit).

    Velocity and acceleration are the motion's own; jerk is the finite difference of the sampled accelerations.
    """
    times = sample_times(motion, dt)
    states = [motion.at_time(float(t)) for t in times]
    vel = np.array([v for _, v, _ in states])
    acc = np.array([a for _, _, a in states])
    jerk = np.diff(acc, axis=0) / np.diff(times)[:, None] if len(times) > 1 else np.zeros((1, acc.shape[1]))
    return (
        float(np.max(np.abs(vel) / limits.velocity)),
        float(np.max(np.abs(acc) / limits.acceleration)),
        float(np.max(np.abs(jerk) / limits.jerk)),
    )


def sample_times(motion: Motion, dt: float) -> np.ndarray:
    """Times at most ``dt`` apart from 0 to the motion's end, every knot included (evenly between knots)."""
    knots = motion.knots
    times = [np.array([0.0])]
    for t0, t1 in itertools.pairwise(knots):
        if t1 - t0 > 1e-9:
            n = max(1, math.ceil((t1 - t0) / dt - 1e-9))
            times.append(np.linspace(t0, t1, n + 1)[1:])
    return np.concatenate(times)


def to_trajectory(motion: Motion, start: ArrayLike, dt: float) -> JointTrajectory:
    """Sample ``motion`` every ``dt`` (at most) as positions and velocities; the first point is exactly ``start``."""
    times = sample_times(motion, dt)
    states = [motion.at_time(float(t)) for t in times]
    positions = np.array([p for p, _, _ in states])
    velocities = np.array([v for _, v, _ in states])
    positions[0] = np.asarray(start, dtype=float)
    velocities[0] = 0.0
    velocities[-1] = 0.0
    return JointTrajectory(times, positions, velocities)


def rest_to_rest(waypoints: Sequence[ArrayLike], limits: ArmLimits, dt: float = 0.01) -> JointTrajectory:
    """A trajectory through ``waypoints``, at rest at each, time-optimal within ``limits``, sampled every ``dt``.

    Raises:
        ValueError: no waypoints, or ruckig refused the limits.
    """
    return to_trajectory(RestToRest(waypoints, limits), waypoints[0], dt)


def along_path(path: Sequence[ArrayLike], limits: ArmLimits, dt: float = 0.01) -> JointTrajectory:
    """A trajectory along a dense joint path without stopping, every joint within ``limits``, sampled every ``dt``.

    Raises:
        ValueError: an empty path, or no profile within the limits.
    """
    return to_trajectory(PathMotion(path, limits, dt), path[0], dt)


def measure_calculate_us(
    limits: ArmLimits, lower: ArrayLike, upper: ArrayLike, repeats: int = 200, seed: int = 0
) -> list[float]:
    """Wall times of single 6-DoF rest-to-rest ruckig calculations between seeded random configurations (µs).

    Args:
        limits: the limits to time with.
        lower, upper: the joint position range the configurations are drawn from (rad).
        repeats: how many calculations.
        seed: the seed of the configurations.
    """
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(np.asarray(lower, dtype=float), -np.pi), np.minimum(np.asarray(upper, dtype=float), np.pi)
    otg = ruckig.Ruckig(6)
    inp = ruckig.InputParameter(6)
    inp.max_velocity = list(limits.velocity)
    inp.max_acceleration = list(limits.acceleration)
    inp.max_jerk = list(limits.jerk)
    traj = ruckig.Trajectory(6)
    out = []
    for _ in range(repeats):
        inp.current_position = list(rng.uniform(lo, hi))
        inp.target_position = list(rng.uniform(lo, hi))
        start = time.perf_counter_ns()
        otg.calculate(inp, traj)
        out.append((time.perf_counter_ns() - start) / 1000.0)
    return out


def median_calculate_us(limits: ArmLimits, lower: ArrayLike, upper: ArrayLike, repeats: int = 200) -> float:
    """The median of :func:`measure_calculate_us` (µs)."""
    return statistics.median(measure_calculate_us(limits, lower, upper, repeats))
