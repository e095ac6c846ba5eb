"""Where the wrist camera has looked from close: the latest time each floor cell's top lay within `CLOSE_LOOK_M` of
the camera inside its field of view (our addition to DREAM Sec. III-B's exploration).

The memory's last-seen map says when anything in a cell was seen, from up to its 3 m depth limit. A small
object is a few pixels beyond about 2 m at 320 x 240, and the detector mostly misses it, so a table top seen only
from farther has not been searched. Nor has one the camera passed with its view on the floor: a table's legs seen
from 1 m at the driving pitch make its cells seen, but the top, and what stands on it, lay above the image. The
search for a target (`skills.navigation.search`) counts a table top as searched only where a frame had it this
close, and the point where an object on it would stand (the top the memory's grid has there, or `TOP_HEIGHT_M`
where it has none, plus `OBJECT_RISE_M`) inside the image with nothing in front of it in the frame's depth (from
the west, S2's table_3 shows only past chair_7's back: a look from there has not searched its top).

The record is kept by the leaf across its runs, in world cells of the planning grid's size, and grows with the
frames the memory stores (`CloseViews.update` reads those newer than the last it read): pruning bounds the
memory's history, not this record. What stands between (a wall, a chair's back) hides a top where the frame's
stored depth shows it; a frame whose depth the memory dropped hides nothing.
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

TOP_HEIGHT_M = 0.8
"""Where the memory's grid has no height for a cell, its top is taken this high above the floor (m): a table's
0.75 m, a counter's 0.9 m."""

OCCLUSION_TOLERANCE_M = 0.15
"""A frame's depth nearer than a top's point by more than this (m) hides it (the noise of a depth camera at 2 m
is a few centimetres)."""

OBJECT_RISE_M = 0.04
"""A small object on a top stands about this far (m) above it: the point of it that a frame must hold."""


GROWTH_CELLS = 40
"""Cells added on every side when the record grows (2 m at 5 cm)."""

FRAMES_PER_BATCH = 32
"""Frames whose windows are computed together (32 x 6561 cells of 5 cm within 2 m: a few MB at a time)."""


class CloseViews:
    """The latest time each world cell's top lay within `radius` of the camera inside its field of view.

    Args:
        axes: (2, 3) unit vectors of the floor plane (`GridMaps.axes`).
        cell_size: metres per cell (the planning grid's).
        radius: how near a view must be (m, on the floor plane).
        up: the unit vector normal to the floor (`GridMaps.up`; the cross product of `axes` if not given).
        floor_height: the floor's height along `up` (`GridMaps.floor_height`).
    """

    def __init__(
        self,
        axes: np.ndarray,
        cell_size: float,
        radius: float = CLOSE_LOOK_M,
        up: np.ndarray | None = None,
        floor_height: float = 0.0,
    ) -> None:
        self.axes = np.asarray(axes, np.float64)
        self.up = np.cross(self.axes[0], self.axes[1]) if up is None else np.asarray(up, np.float64)
        self.floor_height = float(floor_height)
        self.cell_size = float(cell_size)
        self.radius = float(radius)
        self.times: np.ndarray = np.full((0, 0), np.nan)
        self.corner = np.zeros(2, np.int64)  # world cell index of times[0, 0]
        self.last_id = -1
        r = int(np.ceil(radius / cell_size))
        self._offsets = np.mgrid[-r : r + 1, -r : r + 1].reshape(2, -1).T  # (k, 2) window around a camera

    def update(self, observations: Iterable[Any], grids: GridMaps | None = None) -> int:
        """Add the stored frames newer than the last one added (`obs_id`, `pose`, `intrinsics`, `image_shape`,
        `timestamp`, `depth_stride` and `decode_depth_strided` each, as `memory.observations.Observation` has);
        returns how many.

        Args:
            observations: the memory's stored observations.
            grids: the memory's 2D maps of this cell size, whose `max_height` says how high each cell's top is
                (`TOP_HEIGHT_M` where it does not say, or without them).

        Raises:
            ValueError: `grids` has another cell size.
        """
        frames = [o for o in observations if o.obs_id > self.last_id]
        if not frames:
            return 0
        self.last_id = max(o.obs_id for o in frames)
        for start in range(0, len(frames), FRAMES_PER_BATCH):
            self._add(frames[start : start + FRAMES_PER_BATCH], grids)
        return len(frames)

    def _add(self, frames: list[Any], grids: GridMaps | None) -> None:
        poses = np.array([o.pose for o in frames], np.float64)
        position = poses[:, :3, 3]
        centre = position @ self.axes.T  # the cameras on the floor plane
        cells = np.floor(centre / self.cell_size).astype(np.int64)[:, None, :] + self._offsets[None]  # (f, k, 2)
        plane = (cells + 0.5) * self.cell_size
        near = np.linalg.norm(plane - centre[:, None, :], axis=-1) <= self.radius
        # Where an object on each cell's top would stand, in each camera's frame.
        height = self.floor_height + self._tops(cells, grids) + OBJECT_RISE_M
        points = plane @ self.axes + height[..., None] * self.up  # (f, k, 3)
        local = np.einsum("fkd,fdc->fkc", points - position[:, None, :], poses[:, :3, :3])
        z = local[..., 2]
        k = np.array([o.intrinsics for o in frames], np.float64)  # (f, 3, 3)
        shape = np.array([o.image_shape[:2] for o in frames], np.float64)  # (f, 2): rows, columns
        with np.errstate(divide="ignore", invalid="ignore"):
            u = k[:, 0, 0, None] * local[..., 0] / z + k[:, 0, 2, None]
            v = k[:, 1, 1, None] * local[..., 1] / z + k[:, 1, 2, None]
        inside = (z > 0) & (u >= 0) & (u < shape[:, 1, None]) & (v >= 0) & (v < shape[:, 0, None])
        candidates = near & inside
        seen = candidates & ~self._hidden(frames, u, v, z, candidates)
        times = np.broadcast_to(np.array([o.timestamp for o in frames], np.float64)[:, None], seen.shape)
        self._record(cells[seen], times[seen])

    def _hidden(self, frames: list[Any], u: np.ndarray, v: np.ndarray, z: np.ndarray, inside: np.ndarray) -> np.ndarray:
        """(f, k) bool: of the points `inside` each frame, those its stored depth shows something in front of
        (nearer by more than `OCCLUSION_TOLERANCE_M`): a chair's back before the table top. A frame whose depth
        the memory dropped hides nothing."""
        hidden = np.zeros(z.shape, bool)
        for n, frame in enumerate(frames):
            depth = frame.decode_depth_strided()
            if depth is None:
                continue
            stride = max(1, int(frame.depth_stride))
            rows, cols = depth.shape
            ok = inside[n]
            i = np.clip((v[n][ok] / stride).astype(np.int64), 0, rows - 1)
            j = np.clip((u[n][ok] / stride).astype(np.int64), 0, cols - 1)
            d = depth[i, j]
            hidden[n, np.flatnonzero(ok)] = (d > 0) & (d < z[n][ok] - OCCLUSION_TOLERANCE_M)
        return hidden

    def _tops(self, cells: np.ndarray, grids: GridMaps | None) -> np.ndarray:
        """(f, k) height above the floor of each world cell's top: the grid's `max_height`, else `TOP_HEIGHT_M`."""
        tops = np.full(cells.shape[:2], TOP_HEIGHT_M)
        if grids is None:
            return tops
        ij = cells - self._origin_of(grids)
        ni, nj = grids.shape
        ok = (ij[..., 0] >= 0) & (ij[..., 0] < ni) & (ij[..., 1] >= 0) & (ij[..., 1] < nj)
        known = np.asarray(grids.max_height, np.float64)[np.clip(ij[..., 0], 0, ni - 1), np.clip(ij[..., 1], 0, nj - 1)]
        return np.where(ok & np.isfinite(known), known, tops)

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

    def _origin_of(self, grids: GridMaps) -> np.ndarray:
        """(2,) the world cell of `grids`'s cell [0, 0].

        Raises:
            ValueError: `grids` has another cell size.
        """
        if abs(grids.cell_size - self.cell_size) > 1e-9:
            raise ValueError(f"grids of {grids.cell_size} m cells; expected the record's {self.cell_size} m")
        return np.rint(np.asarray(grids.origin) / self.cell_size).astype(np.int64)

    def on(self, grids: GridMaps) -> np.ndarray:
        """The record on `grids` (of this cell size; NaN where never looked at from close).

        Raises:
            ValueError: `grids` has another cell size.
        """
        origin = self._origin_of(grids)
        out = np.full(grids.shape, np.nan)
        if not self.times.size:
            return out
        start = origin - self.corner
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


__all__ = ["CLOSE_LOOK_M", "OBJECT_RISE_M", "OCCLUSION_TOLERANCE_M", "TOP_HEIGHT_M", "CloseViews", "search_staleness"]
