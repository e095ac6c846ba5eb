"""A frame reduced to voxels: integer voxel keys, and one record per (voxel, feature patch) pair in CSR form.

`aggregate_frame` reduces a frame's world points (and the feature patch of each point) to voxels with a single
sort; `FrameVoxels` holds the result and evaluates the per-voxel feature sums in row chunks, so that no
frame-sized feature matrix is ever materialised. `memory.voxel_map` merges such frames into the map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

_AXIS_BITS = 16
_OFFSET = 1 << (_AXIS_BITS - 1)
_AXIS_MASK = (1 << _AXIS_BITS) - 1
_PATCH_BITS = 15


try:  # the kernel behind scipy's CSR @ dense, writing into a buffer we own (no fresh pages per frame)
    from scipy.sparse._sparsetools import csr_matvecs as _csr_matvecs
except ImportError:  # pragma: no cover - a future scipy without it falls back to the public operator
    _csr_matvecs = None


@dataclass
class FrameVoxels:
    """One frame reduced to its voxels: sorted unique keys, per-voxel sums, and the feature sums on demand.

    The feature sum of voxel v is the sum over the (voxel, patch) pairs of v of (points in the pair) x (patch
    feature): a sparse (voxels x patches) count matrix in CSR form times the patch features, evaluated in row
    chunks by `feature_sums` so that no frame-sized feature matrix is ever materialised.

    Attributes:
        keys: (n,) sorted int64 voxel keys.
        counts: (n,) points per voxel (float32).
        pos_sum: (n, 3) sum of the points' coordinates (float32).
        indptr, pair_patch, pair_count: the CSR count matrix (None without features).
        patch_features: (P, D) float32 C-contiguous patch features (None without features).
    """

    keys: np.ndarray
    counts: np.ndarray
    pos_sum: np.ndarray
    indptr: np.ndarray | None = None
    pair_patch: np.ndarray | None = None
    pair_count: np.ndarray | None = None
    patch_features: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.keys.size)

    @property
    def has_features(self) -> bool:
        """Whether the frame carries features."""
        return self.patch_features is not None

    def subset(self, keep: np.ndarray) -> FrameVoxels:
        """The frame restricted to the voxels where `keep` (a bool mask over `keys`) is True."""
        if bool(keep.all()):
            return self
        if self.indptr is None or self.pair_patch is None or self.pair_count is None:
            return FrameVoxels(self.keys[keep], self.counts[keep], self.pos_sum[keep])
        lengths = np.diff(self.indptr)[keep]
        starts = self.indptr[:-1][keep]
        indptr = np.zeros(lengths.size + 1, np.int32)
        np.cumsum(lengths, out=indptr[1:])
        # the pair indices of the kept rows: each row's run start plus 0 .. length-1
        pairs = np.repeat(starts - indptr[:-1], lengths) + np.arange(int(indptr[-1]))
        return FrameVoxels(
            self.keys[keep],
            self.counts[keep],
            self.pos_sum[keep],
            indptr=indptr,
            pair_patch=self.pair_patch[pairs],
            pair_count=self.pair_count[pairs],
            patch_features=self.patch_features,
        )

    def feature_sums(
        self, lo: int, hi: int, out: np.ndarray, weights: np.ndarray | None = None, accumulate: bool = False
    ) -> np.ndarray:
        """Write (or add, with `accumulate`) the feature sums of voxels [lo, hi) into `out[: hi - lo]`.

        Args:
            lo, hi: the voxel range.
            out: float32 (≥ hi - lo, D) C-contiguous buffer.
            weights: per-pair weights replacing the point counts (e.g. counts pre-divided by a voxel total).
            accumulate: add to `out` instead of overwriting it.

        Returns:
            The view `out[: hi - lo]`.
        """
        assert self.indptr is not None and self.pair_patch is not None and self.pair_count is not None
        assert self.patch_features is not None
        rows = out[: hi - lo]
        p0, p1 = int(self.indptr[lo]), int(self.indptr[hi])
        data = (self.pair_count if weights is None else weights)[p0:p1].astype(np.float32, copy=False)
        dim = self.patch_features.shape[1]
        if _csr_matvecs is not None:
            if not accumulate:
                rows.fill(0.0)
            _csr_matvecs(
                hi - lo,
                self.patch_features.shape[0],
                dim,
                self.indptr[lo : hi + 1] - p0,
                self.pair_patch[p0:p1],
                data,
                self.patch_features.reshape(-1),
                rows.reshape(-1),
            )
        else:  # pragma: no cover
            m = sp.csr_matrix(
                (data, self.pair_patch[p0:p1], self.indptr[lo : hi + 1] - p0),
                shape=(hi - lo, self.patch_features.shape[0]),
            )
            if accumulate:
                rows += m @ self.patch_features
            else:
                rows[:] = m @ self.patch_features
        return rows


def voxel_keys(points: np.ndarray, voxel_size: float) -> np.ndarray:
    """Integer keys of the voxels containing `points` (16 bits per axis: ±1638 m at 5 cm).

    Raises:
        ValueError: if a point lies outside the representable range.
    """
    idx = np.floor(points / np.float32(voxel_size)).astype(np.int64)
    if idx.size and (idx.min() < -_OFFSET or idx.max() >= _OFFSET):
        raise ValueError(
            f"a point lies more than {_OFFSET * voxel_size:.0f} m from the world origin; "
            "expected poses in metres around the origin"
        )
    idx += _OFFSET
    return (idx[:, 0] << (2 * _AXIS_BITS)) | (idx[:, 1] << _AXIS_BITS) | idx[:, 2]


def key_centres(keys: np.ndarray, voxel_size: float) -> np.ndarray:
    """(n, 3) float32 centres of the voxels with the given keys."""
    ijk = np.stack(
        [(keys >> (2 * _AXIS_BITS)) & _AXIS_MASK, (keys >> _AXIS_BITS) & _AXIS_MASK, keys & _AXIS_MASK], axis=1
    )
    return ((ijk - _OFFSET).astype(np.float32) + 0.5) * np.float32(voxel_size)


def aggregate_frame(
    points: np.ndarray,
    point_patch: np.ndarray | None,
    patch_features: np.ndarray | None,
    voxel_size: float,
) -> FrameVoxels:
    """Reduce a frame's world points (and the feature patch of each point) to voxels.

    One sort of the (voxel key, patch) pair of every point gives the pairs with their point counts, grouped by
    voxel: the CSR count matrix of `FrameVoxels`.

    Args:
        points: (N, 3) float32 world points.
        point_patch: (N,) flat patch index of each point, or None without features.
        patch_features: (P, D) float32 C-contiguous patch features, or None.
        voxel_size: voxel edge in metres.
    """
    keys = voxel_keys(points, voxel_size)
    with_features = point_patch is not None and patch_features is not None
    n_patch = int(patch_features.shape[0]) if patch_features is not None else 1
    if with_features and n_patch > (1 << _PATCH_BITS):
        raise ValueError(f"a feature map has {n_patch} patches; expected at most {1 << _PATCH_BITS}")
    pair = keys << _PATCH_BITS
    if point_patch is not None and with_features:
        pair |= point_patch
    order = np.argsort(pair)
    sorted_pair = pair[order]
    n = sorted_pair.size
    is_new = np.empty(n, dtype=bool)
    if n:
        is_new[0] = True
        np.not_equal(sorted_pair[1:], sorted_pair[:-1], out=is_new[1:])
    pair_starts = np.flatnonzero(is_new)
    upair = sorted_pair[pair_starts]
    pair_count = np.diff(np.append(pair_starts, n)).astype(np.float32)
    pair_key = upair >> _PATCH_BITS
    new_voxel = np.empty(pair_key.size, dtype=bool)
    if pair_key.size:
        new_voxel[0] = True
        np.not_equal(pair_key[1:], pair_key[:-1], out=new_voxel[1:])
    vox_starts = np.flatnonzero(new_voxel)
    ukeys = pair_key[vox_starts]
    if vox_starts.size == 0:
        return FrameVoxels(ukeys, np.zeros(0, np.float32), np.zeros((0, 3), np.float32))
    counts = np.add.reduceat(pair_count, vox_starts)
    pos_sum = np.add.reduceat(points[order], pair_starts[vox_starts], axis=0).astype(np.float32, copy=False)
    if not with_features:
        return FrameVoxels(ukeys, counts, pos_sum)
    assert patch_features is not None
    return FrameVoxels(
        ukeys,
        counts,
        pos_sum,
        indptr=np.append(vox_starts, upair.size).astype(np.int32),
        pair_patch=(upair & ((1 << _PATCH_BITS) - 1)).astype(np.int32),
        pair_count=pair_count,
        patch_features=np.ascontiguousarray(patch_features, dtype=np.float32),
    )
