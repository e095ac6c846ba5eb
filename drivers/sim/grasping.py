# ruff: noqa: N803, N806 - math names (T_world_tcp, R) follow the robotics convention
"""The grasp model: when a closing parallel gripper holds an object, how well, and how wide an object is along an
axis.

Geometric (see docs/simulator.md, "Base, arm, gripper, grasping"): the object must lie between the fingers, within
the pads' width, with its middle reached by the fingers, and fit the opening the gripper had when closing began; the
fingers then centre it between them. A grasp that holds may still slip: its probability grows with how far the
object's centre lies from the pads' centre and how tightly it fits the opening (`grasp_quality`, `SlipConfig`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from drivers.sim.world import ObjectState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GraspConfig:
    """When a closing gripper holds an object (all in the TCP frame: z approach, y closing, x along the pads).

    Attributes:
        center_tol_x_m: the object's centre may lie this far from the TCP along the pads' width.
        reach_window_m: (lo, hi) allowed offset of the object's centre along the approach axis: above `hi` only the
            fingertips touch its top and it slips; below `lo` the pads close above its middle.
        squeeze_m: how far the fingers close past the object's width when they stall on it.
        capture_radius_m: objects whose centre is farther from the TCP are not considered.
    """

    center_tol_x_m: float = 0.02
    reach_window_m: tuple[float, float] = (-0.03, 0.015)
    squeeze_m: float = 0.001
    capture_radius_m: float = 0.15


@dataclass(frozen=True)
class SlipConfig:
    """How likely a grasp that holds is to slip, and when a slipping object drops.

    The grasp's error is e = sqrt(e_x² + e_z² + e_w²), each term 0 for an ideal grasp and 1 at the grasp test's
    limit: e_x = |x| / `GraspConfig.center_tol_x_m` (the object's centre off the pads' centre along their width),
    e_z = z / hi for z > 0 (the fingers reach short of its middle) or z / lo for z < 0 (past it), with (lo, hi) =
    `GraspConfig.reach_window_m`, and e_w = (w - `fit_ok_m`)+ / (max opening - `fit_ok_m`) (an object nearly as wide
    as the open gripper is held by the pads' edges). The slip probability is ``p_max * min(e, 1) ** exponent``.

    Attributes:
        p_max: the slip probability of a grasp at the test's limits.
        exponent: how sharply it rises with the error (2: a grasp at half the tolerance slips a quarter as often).
        fit_ok_m: objects up to this wide fit the gripper without a fit error.
        drop_after_m: a slipping object drops when the TCP has moved a distance drawn uniformly from this range
            (world frame: lifting, moving the arm, or driving the base all count) from where it grasped.
    """

    p_max: float = 0.95
    exponent: float = 2.0
    fit_ok_m: float = 0.078
    drop_after_m: tuple[float, float] = (0.02, 0.30)


@dataclass(frozen=True)
class GraspQuality:
    """How well a grasp holds: its geometric errors and the probability that it slips.

    Attributes:
        offset_x_m: the object's centre from the pads' centre along their width (TCP x).
        offset_z_m: the object's centre from the TCP along the approach (TCP z; > 0: beyond the TCP).
        width_m: the object's width across the fingers.
        error: the combined normalised error e (0: ideal, 1: at the grasp test's limits).
        slip_probability: the probability that it slips.
    """

    offset_x_m: float
    offset_z_m: float
    width_m: float
    error: float
    slip_probability: float


def grasp_quality(
    pose: FloatArray, T_world_tcp: FloatArray, width: float, max_width: float, grasp: GraspConfig, slip: SlipConfig
) -> GraspQuality:
    """The quality of a grasp that holds an object centred between the fingers at `pose` (see `SlipConfig`).

    Args:
        pose: the object's 4x4 world pose as held.
        T_world_tcp: the TCP pose at the grasp.
        width: the object's width across the fingers (m).
        max_width: the gripper's largest opening (m).
        grasp: the grasp test's tolerances (the errors' scales).
        slip: the slip model.
    """
    c = T_world_tcp[:3, :3].T @ (pose[:3, 3] - T_world_tcp[:3, 3])
    lo, hi = grasp.reach_window_m
    e_x = abs(float(c[0])) / grasp.center_tol_x_m
    e_z = float(c[2]) / hi if c[2] > 0 else float(c[2]) / lo
    e_w = max(0.0, width - slip.fit_ok_m) / max(max_width - slip.fit_ok_m, 1e-9)
    e = math.sqrt(e_x**2 + e_z**2 + e_w**2)
    p = slip.p_max * min(e, 1.0) ** slip.exponent
    return GraspQuality(float(c[0]), float(c[2]), width, e, p)


def extent_along(shape: str, ext: tuple[float, float, float], R: FloatArray, axis: FloatArray) -> float:
    """The full width of an object along a world axis (its support function, both sides)."""
    a = R.T @ axis  # the axis in the object's frame
    h = np.array(ext) / 2
    if shape == "box":
        return float(2 * np.sum(np.abs(a) * h))
    if shape == "cylinder":
        return float(2 * (math.hypot(a[0] * h[0], a[1] * h[1]) + abs(a[2]) * h[2]))
    return float(2 * math.sqrt(float(np.sum((a * h) ** 2))))


def grasp_candidate(
    objects: Iterable[ObjectState], T_world_tcp: FloatArray, opening: float, max_width: float, cfg: GraspConfig
) -> tuple[str, float, FloatArray] | tuple[None, str, None]:
    """The object the closing fingers would hold: (name, width, its pose centred between the fingers), or
    (None, why not, None).

    Args:
        objects: the world's objects (held ones are skipped).
        T_world_tcp: the TCP pose (z approach, y closing, x along the pads).
        opening: the fingers' widest opening since they last closed (m).
        max_width: the gripper's largest opening (m); an object as wide does not fit.
        cfg: the grasp tolerances.
    """
    g = cfg
    R, p = T_world_tcp[:3, :3], T_world_tcp[:3, 3]
    close_axis = R[:, 1]
    best: tuple[str, float, FloatArray] | None = None
    why = "no object between the fingers"
    best_d = g.capture_radius_m
    for st in objects:
        if st.held:
            continue
        c_world = st.pose[:3, 3]
        d = float(np.linalg.norm(c_world - p))
        if d > g.capture_radius_m:
            continue
        c = R.T @ (c_world - p)
        w = extent_along(st.spec.shape, st.spec.extents, st.pose[:3, :3], close_axis)
        if abs(c[1]) - w / 2 > opening / 2:
            continue  # not between the fingers
        if abs(c[0]) > g.center_tol_x_m + 0.5 * extent_along(st.spec.shape, st.spec.extents, st.pose[:3, :3], R[:, 0]):
            continue  # beside the pads
        if not (g.reach_window_m[0] <= c[2] <= g.reach_window_m[1]):
            why = f"the fingers do not reach the middle of {st.name} (offset {c[2]:+.3f} m along the approach)"
            continue
        if abs(c[0]) > g.center_tol_x_m:
            why = f"the pads meet {st.name} off its centre ({c[0]:+.3f} m)"
            continue
        if not st.spec.graspable:
            why = f"{st.name} is not graspable"
            continue
        if w + 2 * abs(c[1]) > opening + 1e-9 or w >= max_width:
            why = f"{st.name} ({w * 1000:.0f} mm across) does not fit between the open fingers"
            continue
        if d < best_d:
            # A parallel gripper centres the object between its fingers as it closes.
            new_pose = st.pose.copy()
            new_pose[:3, 3] = c_world - close_axis * c[1]
            best, best_d = (st.name, w, new_pose), d
    if best is None:
        return None, why, None
    return best


@dataclass(frozen=True)
class PendingSlip:
    """A grasp drawn to slip: the object drops once the TCP has moved `after_m` from where it grasped.

    Attributes:
        name: the held object.
        start: the TCP's world position at the grasp.
        after_m: the drawn distance.
        quality: the grasp's quality (its slip probability).
    """

    name: str
    start: FloatArray
    after_m: float
    quality: GraspQuality

    def due(self, tcp: FloatArray) -> bool:
        """Whether the TCP, now at `tcp` (world), has moved far enough for the object to drop."""
        return float(np.linalg.norm(tcp - self.start)) >= self.after_m


def draw_slip(
    name: str, quality: GraspQuality, tcp: FloatArray, rng: np.random.Generator, slip: SlipConfig
) -> PendingSlip | None:
    """Whether a grasp slips (with `quality.slip_probability`), and when; both draws are always made, so that a
    generator seeded per grasp gives the same drop distance whatever the probability."""
    slips = rng.random() < quality.slip_probability
    after = float(rng.uniform(*slip.drop_after_m))
    return PendingSlip(name, np.array(tcp, dtype=float), after, quality) if slips else None
