"""What a look around from a place would show: the unknown floor in its line of sight (our addition to DREAM's
frontier ranking, `skills.navigation.frontier`, with `NavigationConfig.frontier_gain`; off by default).

A frontier cell's exploration score (w V_T + (1 - w) V_S) is the same 1/2 plus the semantic half for every frontier
(a frontier was never seen, so its V_T is 1), and ranking by it less the path's length makes exploration greedy:
the nearest frontier wins, however little lies behind it (on S4 the base looked into the shadows behind the
benches of the first room for five minutes). The gain of a frontier cell is the area of unknown cells a look from
it would see: rays from the cell, from `near` to `far` metres, each stopped by the first obstacle cell. A frontier
behind a bench's leg shows a few square decimetres, a door into an unseen room several square metres.

It measured worse on the navigation benchmark (S3 0/5 against 2/5), and did not take the base through S4's narrow
doors: drift closes them on the map (a 0.65 m door showed a 0.35 m gap, all of it inside the inflation), whatever
their gain.

Outside the grid counts as unknown: the memory's grid spans only what the camera has seen, so the room beyond a
door lies past its edge. A wall the camera has not seen yet does not stop a ray: a frontier at the building's edge
is overestimated until the wall is in the map.
"""

from __future__ import annotations

import math

import numpy as np

from skills.navigation.costmap import Costmap

GAIN_RAYS = 48
"""Rays per cell (7.5° apart: 0.4 m apart at 3 m, a little less than a door's width)."""

GAIN_NEAR_M = 0.5
"""The look sees no floor nearer than this (the wrist camera's view at the floor pitch)."""

GAIN_FAR_M = 3.0
"""A look around maps the floor out to about this range (`skills.leaves.explore.LOOK_RANGE_M`)."""

SEARCH_SPEED_M_S = 0.3
"""The base's mean speed along a search path (m/s): cruise speed less the slowing near furniture and the turns
(a benchmark trial drives about 45 m in 300 s, looks included)."""

LOOK_TIME_S = 10.0
"""What a look at a goal costs (s): a sector at 0.5 rad/s with the tilt and the turn to its edge."""

CHUNK_CELLS = 256
"""Cells traced at once (bounds the arrays to a few megabytes)."""


def visible_unknown(
    costmap: Costmap,
    cells: np.ndarray,
    near: float = GAIN_NEAR_M,
    far: float = GAIN_FAR_M,
    rays: int = GAIN_RAYS,
    unknown: np.ndarray | None = None,
) -> np.ndarray:
    """(k,) square metres of unknown floor that a look around from each cell would see.

    Args:
        costmap: the planning grid (its `grids.unknown` and `grids.obstacle` are read).
        cells: (k, 2) [i, j] cells of the grid to look from.
        near: the nearest distance a look sees (m).
        far: the farthest (m).
        rays: rays per cell, evenly spread over the full circle.
        unknown: (ni, nj) bool, the cells to count as unknown (the grid's own unknown cells if not given).

    Raises:
        ValueError: `near` is negative or not below `far`, or `rays` is under 8.
    """
    if not 0.0 <= near < far:
        raise ValueError(f"the gain's range must satisfy 0 <= near < far, got near={near}, far={far}")
    if rays < 8:
        raise ValueError(f"the gain needs at least 8 rays per cell, got {rays}")
    cells = np.asarray(cells, np.int64).reshape(-1, 2)
    if not len(cells):
        return np.zeros(0)
    grids = costmap.grids
    step = grids.cell_size
    # Sample every cell along a ray from the base outward: an obstacle nearer than `near` still hides what is
    # beyond it, so the samples start at the base; only those from `near` on count.
    radii = (np.arange(math.ceil(far / step)) + 0.5) * step
    angles = np.arange(rays) * (2 * math.pi / rays)
    offsets = np.stack([np.outer(np.cos(angles), radii), np.outer(np.sin(angles), radii)], axis=-1)  # (R, S, 2)
    # A sample at radius r stands for the ring sector r dθ dr around it.
    area = np.where(radii >= near, radii * (2 * math.pi / rays) * step, 0.0)
    unknown = np.asarray(grids.unknown if unknown is None else unknown, bool)
    obstacle = np.asarray(grids.obstacle, bool)
    ni, nj = unknown.shape
    out = np.zeros(len(cells))
    for start in range(0, len(cells), CHUNK_CELLS):
        chunk = cells[start : start + CHUNK_CELLS]
        centres = costmap.world_of(chunk)  # (k, 2)
        points = centres[:, None, None, :] + offsets[None]  # (k, R, S, 2)
        flat = points.reshape(-1, 2)
        ij = grids.to_cell(np.column_stack([flat, np.full(len(flat), grids.floor_height)])).reshape(
            *points.shape[:3], 2
        )
        i, j = ij[..., 0], ij[..., 1]
        inside = (i >= 0) & (i < ni) & (j >= 0) & (j < nj)
        ic, jc = np.clip(i, 0, ni - 1), np.clip(j, 0, nj - 1)
        blocked = inside & obstacle[ic, jc]
        seen = np.cumsum(blocked, axis=2) == 0  # samples before the ray's first obstacle
        hidden = np.where(inside, unknown[ic, jc], True)
        out[start : start + len(chunk)] = ((seen & hidden) * area[None, None, :]).sum(axis=(1, 2))
    return out


def gain_rate(
    gain: np.ndarray, path_m: np.ndarray, speed: float = SEARCH_SPEED_M_S, look_s: float = LOOK_TIME_S
) -> np.ndarray:
    """What a look shows per second of getting there and looking: `gain` over the path at `speed` plus `look_s`
    (a greedy coverage order: a whole room across the map outranks a speck next to the base)."""
    return np.asarray(gain, np.float64) / (np.asarray(path_m, np.float64) / speed + look_s)


__all__ = ["GAIN_FAR_M", "GAIN_NEAR_M", "GAIN_RAYS", "LOOK_TIME_S", "SEARCH_SPEED_M_S", "gain_rate", "visible_unknown"]
