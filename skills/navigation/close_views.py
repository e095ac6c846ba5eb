"""Where the wrist camera has looked from close: the latest time each floor cell lay within `CLOSE_LOOK_M` of
the camera inside its horizontal field of view (our addition to DREAM Sec. III-B's exploration).

The memory's last-seen map says when anything in a cell was seen, from up to its 3 m depth limit. A small
object is a few pixels beyond about 2 m at 320 x 240, and the detector mostly misses it, so a table top seen only
from farther has not been searched. The search for a target (`skills.navigation.search`) counts a table top as
searched only where a frame had it this close.

The record is kept by the leaf across its runs, in world cells of the planning grid's size, and grows with the
frames the memory stores (`CloseViews.update` reads those newer than the last it read): pruning bounds the
memory's history, not this record. Walls are not taken into account (a view through a wall counts); the cells
of the memory's maps are what a search looks at, and those were seen.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from memory.maps2d import GridMaps

CLOSE_LOOK_M = 2.0
"""A cell counts as looked at from close where a frame had it this near (m) within its horizontal field of view:
an 8 cm object 2 m away is about 9 pixels wide at 320 x 240, and one farther is mostly missed by the detector.
On S1 #2 the first look saw a table's top from 2.9 m just after the red pepper was put there, and the search for
it never went back."""

STEEP_VIEW = 0.2
"""A camera whose optical axis has less than this horizontal component looks nearly straight down: the floor
around it counts in every direction."""


GROWTH_CELLS = 40
"""Cells added on every side when the record grows (2 m at 5 cm)."""

FRAMES_PER_BATCH = 32
"""Frames whose windows are computed together (32 x 6561 cells of 5 cm within 2 m: a few MB at a time)."""


class CloseViews:
    """The latest time each world cell lay within `radius` of the camera inside its horizontal field of view.

    Args:
        axes: (2, 3) unit vectors of the floor plane (`GridMaps.axes`).
        cell_size: metres per cell (the planning grid's).
        radius: how near a view must be (m).
    """

    def __init__(self, axes: np.ndarray, cell_size: float, radius: float = CLOSE_LOOK_M) -> None:
        self.axes = np.asarray(axes, np.float64)
        self.cell_size = float(cell_size)
        self.radius = float(radius)
        self.times: np.ndarray = np.full((0, 0), np.nan)
        self.corner = np.zeros(2, np.int64)  # world cell index of times[0, 0]
        self.last_id = -1
        r = int(np.ceil(radius / cell_size))
        self._offsets = np.mgrid[-r : r + 1, -r : r + 1].reshape(2, -1).T  # (k, 2) window around a camera

    def update(self, observations: Iterable[Any]) -> int:
        """Add the stored frames newer than the last one added (`obs_id`, `pose`, `intrinsics`, `image_shape`,
        `timestamp` each); returns how many."""
        frames = [o for o in observations if o.obs_id > self.last_id]
        if not frames:
            return 0
        self.last_id = max(o.obs_id for o in frames)
        for start in range(0, len(frames), FRAMES_PER_BATCH):
            self._add(frames[start : start + FRAMES_PER_BATCH])
        return len(frames)

    def _add(self, frames: list[Any]) -> None:
        poses = np.array([o.pose for o in frames], np.float64)
        centre = poses[:, :3, 3] @ self.axes.T  # the cameras on the floor plane
        forward = poses[:, :3, 2] @ self.axes.T
        norm = np.linalg.norm(forward, axis=1, keepdims=True)
        forward /= np.maximum(norm, 1e-9)
        half = np.array([np.arctan2(o.image_shape[1] / 2.0, o.intrinsics[0, 0]) for o in frames])
        cells = np.floor(centre / self.cell_size).astype(np.int64)[:, None, :] + self._offsets[None]  # (f, k, 2)
        offset = (cells + 0.5) * self.cell_size - centre[:, None, :]
        dist = np.linalg.norm(offset, axis=-1)
        ahead = np.einsum("fkd,fd->fk", offset, forward) >= dist * np.cos(half)[:, None]
        seen = (dist <= self.radius) & (ahead | (norm[:, 0] < STEEP_VIEW)[:, None])
        times = np.broadcast_to(np.array([o.timestamp for o in frames], np.float64)[:, None], seen.shape)
        self._record(cells[seen], times[seen])

    def _record(self, cells: np.ndarray, times: np.ndarray) -> None:
        if not cells.size:
            return
        lo = cells.min(axis=0)
        hi = cells.max(axis=0) + 1
        if self.times.size:
            lo = np.minimum(lo, self.corner)
            hi = np.maximum(hi, self.corner + np.array(self.times.shape))
        if not self.times.size or np.any(lo != self.corner) or np.any(hi - lo != np.array(self.times.shape)):
            # grown by a margin, so that a base driving on does not copy the record at every frame
            lo, hi = lo - GROWTH_CELLS, hi + GROWTH_CELLS
            grown = np.full(tuple(int(v) for v in hi - lo), np.nan)
            if self.times.size:
                at = self.corner - lo
                grown[at[0] : at[0] + self.times.shape[0], at[1] : at[1] + self.times.shape[1]] = self.times
            self.times, self.corner = grown, lo
        ij = cells - self.corner
        flat = ij[:, 0] * self.times.shape[1] + ij[:, 1]
        view = self.times.reshape(-1)
        order = np.argsort(times)  # the latest time of each cell is written last
        view[flat[order]] = times[order]

    def on(self, grids: GridMaps) -> np.ndarray:
        """The record on `grids` (of this cell size; NaN where never looked at from close).

        Raises:
            ValueError: `grids` has another cell size.
        """
        if abs(grids.cell_size - self.cell_size) > 1e-9:
            raise ValueError(f"grids of {grids.cell_size} m cells; expected the record's {self.cell_size} m")
        out = np.full(grids.shape, np.nan)
        if not self.times.size:
            return out
        start = np.rint(np.asarray(grids.origin) / self.cell_size).astype(np.int64) - self.corner
        i0, j0 = max(0, -start[0]), max(0, -start[1])
        i1 = min(grids.shape[0], self.times.shape[0] - start[0])
        j1 = min(grids.shape[1], self.times.shape[1] - start[1])
        if i1 > i0 and j1 > j0:
            out[i0:i1, j0:j1] = self.times[start[0] + i0 : start[0] + i1, start[1] + j0 : start[1] + j1]
        return out


def search_staleness(last_seen: np.ndarray, close: np.ndarray, since: float, where: np.ndarray) -> np.ndarray:
    """The staleness map of a search (`revisit_goals`, `ranked_by_gain`) over the cells `where` (the support cells):
    1 where a cell was last seen before `since`, or not looked at from close since then, 0 where it was, NaN
    elsewhere and where never seen.

    Args:
        last_seen: per cell, the latest time anything in it was seen (`Maps2D.last_seen`).
        close: per cell, the latest close look (`CloseViews.on`).
        since: robot time: when a target that has gone was last seen where it was, or -inf for a target never
            seen (a cell looked at from close at any time counts).
        where: (ni, nj) bool, the cells a search looks at.
    """
    looked = (np.nan_to_num(last_seen, nan=-np.inf) >= since) & (np.nan_to_num(close, nan=-np.inf) >= since)
    looked &= ~np.isnan(close)
    stale = np.where(looked, 0.0, 1.0)
    return np.where(np.asarray(where, bool) & ~np.isnan(last_seen), stale, np.nan)


__all__ = ["CLOSE_LOOK_M", "CloseViews", "search_staleness"]
