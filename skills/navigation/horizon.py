"""Receding-horizon execution (DREAM Sec. III-B): follow only the first waypoints, then re-sense and replan.

Far from the target the base follows the first `horizon_waypoints` (16, about 1-1.5 m at 0.1 m cells) so a
changed scene is seen before it matters; within the manipulation range d_m of the target the truncation is
switched off, because replanning there only adds detours near the goal.
"""

from __future__ import annotations

import math

import numpy as np

from skills.config import NavigationConfig


def path_length(waypoints: np.ndarray, start_xy: tuple[float, float] | None = None) -> float:
    """The length (m) of a polyline of (n, 2) world points, from `start_xy` when given."""
    pts = np.asarray(waypoints, np.float64).reshape(-1, 2)
    if start_xy is not None:
        pts = np.vstack([np.asarray(start_xy, np.float64).reshape(1, 2), pts])
    if len(pts) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def truncate_path(
    waypoints: np.ndarray,
    base_xy: tuple[float, float],
    target_xy: tuple[float, float] | None,
    config: NavigationConfig,
) -> np.ndarray:
    """The waypoints to follow before the next replan.

    Args:
        waypoints: (n, 2) world points of the planned path.
        base_xy: the base's position.
        target_xy: the target object's position, or None while exploring (always truncated).
        config: `horizon_waypoints` and `docking_distance` (d_m).

    Raises:
        ValueError: `config.horizon_waypoints` is below 1.
    """
    if config.horizon_waypoints < 1:
        raise ValueError(f"horizon_waypoints must be >= 1, got {config.horizon_waypoints}")
    pts = np.asarray(waypoints, np.float64).reshape(-1, 2)
    if target_xy is not None and math.dist(base_xy, target_xy) <= config.docking_distance:
        return pts
    return pts[: config.horizon_waypoints]


__all__ = ["path_length", "truncate_path"]
