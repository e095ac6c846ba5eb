# ruff: noqa: N803, N806 - math names (T_world_tcp, R) follow the robotics convention
"""The grasp model: when a closing parallel gripper holds an object, and how wide an object is along an axis.

Geometric only (see docs/simulator.md, "Base, arm, gripper, grasping"): the object must lie between the fingers,
within the pads' width, with its middle reached by the fingers, and fit the opening the gripper had when closing
began; the fingers then centre it between them.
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
        opening: the fingers' opening when closing began (m).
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
