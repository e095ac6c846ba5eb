"""The floor plan a global reintegration cannot rebuild: the geometry last seen by observations no longer stored.

Loop-aware global reintegration (DREAM Sec. III-A) resets the voxel memory and rebuilds it from the stored
observations. Keyframe-guided pruning keeps at most l_k = 100 keyframes, so once a trial has run long enough the
rebuild covers only the last part of the trajectory: on S3 the known floor fell from 115 m² to 70 m² in one
reset, and exploration reopened the frontiers it had closed.

This record (our addition) keeps, at each reset, the positions and times of the voxels whose latest evidence was
an observation that the rebuild cannot bring back (pruned, or an intermediate frame whose keyframe was pruned). It
holds geometry only (no features, no images: the localizer never sees it), and the 2D maps use it only in cells
where the memory's own voxels have nothing (`memory.maps2d.Maps2D`): whatever the memory sees again replaces it.
Its points stay at the poses they were integrated with (the pose graph no longer knows the frames behind them).
Entries in columns the memory has voxels in at a later reset are dropped then, so the record is bounded by the
floor area the robot has seen.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from memory.voxel_map import VoxelMap


@dataclass
class RetainedGeometry:
    """Positions and last-seen times of voxels that no stored observation can rebuild.

    Args:
        axes: (2, 3) unit vectors of the floor plane (`memory.maps2d.plane_axes`).
        voxel_size: the column size (m) within which the memory's voxels supersede retained points.
    """

    axes: np.ndarray
    voxel_size: float
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    times: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float64))
    #: Grows at every change, so that a cache of maps built with the record can tell it is out of date.
    version: int = 0

    def __len__(self) -> int:
        return int(self.times.size)

    def _columns(self, positions: np.ndarray) -> np.ndarray:
        ij = np.floor((np.asarray(positions, np.float64) @ self.axes.T) / self.voxel_size).astype(np.int64)
        return ij[:, 0] * (1 << 32) + ij[:, 1]

    def retain(self, voxels: VoxelMap, rebuilt_ids: np.ndarray) -> int:
        """Before a reset: keep the voxels whose latest image is not among `rebuilt_ids`, and drop the entries
        whose column the voxels occupy now (what the memory saw since supersedes them).

        Args:
            voxels: the voxel map about to be cleared.
            rebuilt_ids: ids of the observations the reset rebuilds.

        Returns:
            The number of voxels newly retained.
        """
        slots = voxels.slots
        positions = voxels.positions(slots).astype(np.float32)
        times = voxels.times(slots).astype(np.float64)
        keep = ~np.isin(voxels.image_ids(slots), np.asarray(rebuilt_ids, np.int64))
        # older entries in columns the voxels occupy now are superseded by what the memory saw since
        older = ~np.isin(self._columns(self.positions), self._columns(positions))
        self.positions = np.concatenate([self.positions[older], positions[keep]])
        self.times = np.concatenate([self.times[older], times[keep]])
        self.version += 1
        return int(keep.sum())

    def nbytes(self) -> int:
        """Bytes held by the record."""
        return int(self.positions.nbytes + self.times.nbytes)

    def state(self) -> dict[str, np.ndarray]:
        """The arrays of a snapshot (`memory.snapshot`)."""
        return {"positions": self.positions, "times": self.times}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what `state` gave (a snapshot without a record leaves it empty)."""
        self.positions = np.asarray(state.get("positions", np.zeros((0, 3))), np.float32).reshape(-1, 3)
        self.times = np.asarray(state.get("times", np.zeros(0)), np.float64).reshape(-1)
        self.version += 1


__all__ = ["RetainedGeometry"]
