# ruff: noqa: N803, N806 - math names (T_base_tcp, T) follow the robotics convention
"""The scene as the memory knows it, as obstacle boxes for the arm's collision checks.

The memory's occupied voxels near the arm (`memory.SpatialMemory.points_near`, map frame), moved into the robot
base frame with SLAM's base pose (:func:`points_map_to_base`), are binned into cells, 5 cm on the floor plan
and 2 cm upwards (a table top's box then ends within 2 cm of its surface, under a grasp's fingertips). Cells
inside a keep-out sphere are dropped: the object being grasped and the patch of its support it stands on, which
the fingers must be allowed to reach. What is left is merged to keep the box count, and so the check's cost,
low: the occupied cells of one column into one box (a table leg, a shelf's side), then equal columns next to
each other along x and along y into one box (a table top). The floor is one more box, its top at z = 0.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from drivers.robot.model import Box

FLOOR_BOX: Box = ((0.0, 0.0, -0.05), (3.0, 3.0, 0.05), 0.0)
"""The floor under the robot: a 6 x 6 m slab whose top is the floor plane z = 0 (robot base frame)."""

KeepOut = tuple[ArrayLike, float]
"""A sphere (centre xyz in the robot base frame, radius in m) whose cells are not obstacles."""

Run = tuple[int, int, int, int, int, int]
"""Cell index ranges, inclusive: (x0, x1, y0, y1, z0, z1)."""


def points_map_to_base(points_map: ArrayLike, T_map_base: ArrayLike) -> np.ndarray:
    """Points (N, 3) in the map frame expressed in the robot base frame, given the base's 4x4 pose in the map."""
    pts = np.asarray(points_map, dtype=float).reshape(-1, 3)
    T = np.asarray(T_map_base, dtype=float)
    rot, trans = T[:3, :3], T[:3, 3]
    return (pts - trans) @ rot  # R^T (p - t), row-wise


def padded_box(box: Box, padding: float) -> Box:
    """A box widened by `padding` on every side on the floor plan (its height unchanged: a table top's box stays
    under the fingertips that reach over it)."""
    centre, half, yaw = box
    h = np.asarray(half, dtype=float).copy()
    h[:2] += padding
    return (np.asarray(centre, dtype=float), h, yaw)


def boxes_from_points(
    points_base: ArrayLike,
    cell: float = 0.05,
    keep_out: Sequence[KeepOut] = (),
    cell_height: float = 0.02,
    max_range: float = 1.3,
    origin: ArrayLike = (0.0, 0.0, 0.0),
    floor: bool = True,
    floor_height: float = 0.02,
) -> list[Box]:
    """Obstacle boxes (robot base frame) from occupied points, with the floor.

    Args:
        points_base: occupied points (N, 3) in the robot base frame (m).
        cell: the cell size on the floor plan (m).
        cell_height: the cell size upwards (m): finer, so that a table top's box ends within a couple of
            centimetres of its surface, where a grasp's fingertips go.
        keep_out: spheres whose cells are dropped (the target object and its support contact).
        max_range: points further than this from ``origin`` are ignored (m): the arm cannot reach them.
        origin: the centre of that range (m), e.g. the arm base.
        floor: add :data:`FLOOR_BOX`.
        floor_height: points lower than this are the floor, which the floor box covers (m).

    Raises:
        ValueError: the cell size is not positive.
    """
    if not (cell > 0 and cell_height > 0):
        raise ValueError(f"boxes_from_points: the cell sizes must be positive; got {cell} and {cell_height}")
    size = np.array([cell, cell, cell_height])
    pts = np.asarray(points_base, dtype=float).reshape(-1, 3)
    pts = pts[
        (np.linalg.norm(pts - np.asarray(origin, dtype=float), axis=1) <= max_range) & (pts[:, 2] >= floor_height)
    ]
    cells = np.unique(np.floor(pts / size).astype(int), axis=0)
    if len(cells) and keep_out:
        centres = (cells + 0.5) * size
        keep = np.ones(len(cells), dtype=bool)
        for centre, radius in keep_out:
            keep &= np.linalg.norm(centres - np.asarray(centre, dtype=float), axis=1) > radius
        cells = cells[keep]
    boxes = [_run_box(run, size) for run in _merge_rows(_columns(cells))]
    return [FLOOR_BOX, *boxes] if floor else boxes


def _columns(cells: np.ndarray) -> list[Run]:
    """Vertically adjacent cells of each (x, y) column as one run each."""
    by_column: dict[tuple[int, int], list[int]] = defaultdict(list)
    for ix, iy, iz in cells.tolist():
        by_column[(ix, iy)].append(iz)
    runs: list[Run] = []
    for (ix, iy), zs in by_column.items():
        zs.sort()
        z0 = prev = zs[0]
        for z in [*zs[1:], None]:
            if z is not None and z == prev + 1:
                prev = z
                continue
            runs.append((ix, ix, iy, iy, z0, prev))
            if z is not None:
                z0 = prev = z
    return runs


def _merge_rows(runs: list[Run]) -> list[Run]:
    """Runs with the same z range merged along x (same y), then those rows along y (same x range)."""
    merged = _merge_axis(runs, axis=0)
    return _merge_axis(merged, axis=1)


def _merge_axis(runs: list[Run], axis: int) -> list[Run]:
    lo, hi = 2 * axis, 2 * axis + 1
    # Group by everything but the merged axis; within a group, join runs whose ranges touch.
    groups: dict[tuple[int, ...], list[Run]] = defaultdict(list)
    for run in runs:
        key = tuple(v for k, v in enumerate(run) if k not in (lo, hi))
        groups[key].append(run)
    out: list[Run] = []
    for group in groups.values():
        group.sort(key=lambda r: r[lo])
        current = list(group[0])
        for run in group[1:]:
            if run[lo] == current[hi] + 1:
                current[hi] = run[hi]
            else:
                out.append(_as_run(current))
                current = list(run)
        out.append(_as_run(current))
    return out


def _as_run(values: list[int]) -> Run:
    x0, x1, y0, y1, z0, z1 = values
    return (x0, x1, y0, y1, z0, z1)


def _run_box(run: Run, size: np.ndarray) -> Box:
    x0, x1, y0, y1, z0, z1 = run
    lo = np.array([x0, y0, z0], dtype=float) * size
    hi = (np.array([x1, y1, z1], dtype=float) + 1.0) * size
    return ((lo + hi) / 2.0, (hi - lo) / 2.0, 0.0)
