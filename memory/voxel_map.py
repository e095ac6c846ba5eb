"""The sparse voxel map: one slot per occupied voxel, found through a sorted index of integer voxel keys.

Each occupied voxel holds its position (the mean of the points assigned to it), its observation count C (points
assigned so far), the id of the last image that saw it and of the last keyframe that saw it, the latest
observation time, and a semantic feature: the weighted mean of the features assigned to its points (weights = point
counts), as in DREAM Sec. III-A. The feature's weight W (points that came with a feature) is kept apart from C:
an observation re-integrated from geometry only (an older intermediate frame keeps no features) adds to C and the
position but must not pull the feature towards zero.

Everything is vectorised: a frame is first reduced to one record per (voxel, feature patch) pair with a single sort
(`aggregate_frame`, in `memory.frame_voxels`), then merged with one `searchsorted` against the index. Slots are
reused through a free list, so removing voxels never moves the feature rows.
"""

import numpy as np
import torch

from memory.frame_voxels import FrameVoxels, aggregate_frame, key_centres, voxel_keys
from memory.geometry import project

__all__ = ["CHUNK_ROWS", "FrameVoxels", "VoxelMap", "Workspace", "aggregate_frame", "key_centres", "voxel_keys"]

CHUNK_ROWS = 128  # voxels per feature chunk: the working set stays in L2 cache


class Workspace:
    """Reusable scratch matrices with D columns (numpy float32, torch float16/float32 views of them).

    Fresh multi-megabyte temporaries cost page faults on every frame (more than the arithmetic on some machines);
    the hot path writes into these buffers instead.
    """

    def __init__(self, dim: int) -> None:
        self.dim = int(dim)
        self._bufs: dict[tuple[str, str], np.ndarray] = {}

    def get(self, name: str, rows: int, dtype: str = "float32") -> np.ndarray:
        """A (rows, D) C-contiguous view of the named buffer (its content is undefined)."""
        buf = self._bufs.get((name, dtype))
        if buf is None or buf.shape[0] < rows:
            buf = np.empty((max(rows, int(rows * 1.5), CHUNK_ROWS), self.dim), dtype=dtype)
            self._bufs[(name, dtype)] = buf
        return buf[:rows]

    def nbytes(self) -> int:
        """Bytes held by the scratch buffers."""
        return sum(b.nbytes for b in self._bufs.values())


class VoxelMap:
    """A sparse voxel map with per-voxel position, count, image ids, time and semantic feature.

    Args:
        voxel_size: voxel edge in metres.
        feature_dim: feature length D.
        feature_dtype: "float16" or "float32" storage of the voxel features.
        capacity: initial number of slots (grows by 25 % as needed).
    """

    def __init__(self, voxel_size: float, feature_dim: int, feature_dtype: str = "float16", capacity: int = 4096):
        self.voxel_size = float(voxel_size)
        self.feature_dim = int(feature_dim)
        self._dtype = np.dtype(feature_dtype)
        self._torch_dtype = torch.float16 if self._dtype == np.float16 else torch.float32
        self.version = 0
        self.workspace = Workspace(self.feature_dim)
        self._allocate(capacity)

    # ---------------------------------------------------------------- storage
    def _allocate(self, capacity: int) -> None:
        self._keys = np.zeros(capacity, np.int64)
        self._alive = np.zeros(capacity, bool)
        self._count = np.zeros(capacity, np.float32)
        self._fweight = np.zeros(capacity, np.float32)
        self._image = np.full(capacity, -1, np.int64)
        self._kf_image = np.full(capacity, -1, np.int64)
        self._time = np.zeros(capacity, np.float64)
        self._pos = np.zeros((capacity, 3), np.float32)
        self._feat = np.zeros((capacity, self.feature_dim), self._dtype)
        self._hw = 0  # high-water mark of used slots
        self._free = np.zeros(0, np.int64)
        self._index_keys = np.zeros(0, np.int64)
        self._index_slots = np.zeros(0, np.int64)

    def _grow(self, needed: int) -> None:
        cap = self._keys.size
        if needed <= cap:
            return
        new_cap = max(needed, int(cap * 1.25) + 1024)
        for name in ("_keys", "_alive", "_count", "_fweight", "_image", "_kf_image", "_time", "_pos", "_feat"):
            old = getattr(self, name)
            fill = -1 if name in ("_image", "_kf_image") else 0
            new = np.full((new_cap, *old.shape[1:]), fill, dtype=old.dtype)
            new[:cap] = old
            setattr(self, name, new)

    def _take_slots(self, n: int) -> np.ndarray:
        from_free = min(n, self._free.size)
        slots = self._free[self._free.size - from_free :]
        self._free = self._free[: self._free.size - from_free]
        rest = n - from_free
        if rest:
            self._grow(self._hw + rest)
            slots = np.concatenate([slots, np.arange(self._hw, self._hw + rest, dtype=np.int64)])
            self._hw += rest
        return slots

    def clear(self) -> None:
        """Remove every voxel (the storage is kept for reuse)."""
        self._alive[:] = False
        self._count[:] = 0
        self._fweight[:] = 0
        self._hw = 0
        self._free = np.zeros(0, np.int64)
        self._index_keys = np.zeros(0, np.int64)
        self._index_slots = np.zeros(0, np.int64)
        self.version += 1

    # ---------------------------------------------------------------- updates
    def lookup(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(found mask, slots of the found keys) for sorted or unsorted `keys`."""
        n = self._index_keys.size
        if n == 0:
            return np.zeros(keys.size, bool), np.zeros(0, np.int64)
        pos = np.searchsorted(self._index_keys, keys)
        pos_c = np.minimum(pos, n - 1)
        found = self._index_keys[pos_c] == keys
        return found, self._index_slots[pos_c[found]]

    def merge(self, frame: FrameVoxels, image_id: int, is_keyframe: bool, timestamp: float) -> None:
        """Merge a frame's voxels: counts add, position and feature become count-weighted means.

        mean' = (C mean + sum) / (C + n) for every voxel of the frame (C = 0 for a new one), computed in chunks
        of `CHUNK_ROWS` voxels; the feature uses its own weight W in place of C, and a frame without features
        leaves features and W as they are. The image id and time of a voxel change only if `timestamp` is at
        least its latest time; the keyframe id becomes the larger of the old and `image_id` (ids grow with time).
        """
        n_frame = len(frame)
        if n_frame == 0:
            return
        found, slots = self.lookup(frame.keys)
        new = ~found
        new_keys = frame.keys[new]
        new_slots = self._take_slots(new_keys.size)
        all_slots = np.empty(n_frame, np.int64)
        all_slots[found] = slots
        all_slots[new] = new_slots
        old_c = np.zeros(n_frame, np.float32)
        old_c[found] = self._count[slots]
        total = old_c + frame.counts
        self._pos[all_slots] = (self._pos[all_slots] * old_c[:, None] + frame.pos_sum) / total[:, None]
        self._count[all_slots] = total
        if frame.has_features:
            old_w = np.zeros(n_frame, np.float32)
            old_w[found] = self._fweight[slots]
            total_w = old_w + frame.counts
            self._merge_features(frame, all_slots, old_w, total_w, subtract=False)
            self._fweight[all_slots] = total_w
        else:
            self._feat[new_slots] = 0
            self._fweight[new_slots] = 0
        if new_keys.size:
            self._keys[new_slots] = new_keys
            self._alive[new_slots] = True
            ins = np.searchsorted(self._index_keys, new_keys)
            self._index_keys = np.insert(self._index_keys, ins, new_keys)
            self._index_slots = np.insert(self._index_slots, ins, new_slots)
            self._image[new_slots] = image_id
            self._time[new_slots] = timestamp
            self._kf_image[new_slots] = image_id if is_keyframe else -1
        # the latest evidence wins (reintegrating an old keyframe does not make a voxel look recent)
        if slots.size:
            newer = slots[self._time[slots] <= timestamp]
            self._image[newer] = image_id
            self._time[newer] = timestamp
            if is_keyframe:
                self._kf_image[slots] = np.maximum(self._kf_image[slots], image_id)
        self.version += 1

    def _merge_features(
        self, frame: FrameVoxels, all_slots: np.ndarray, old_c: np.ndarray, total: np.ndarray, subtract: bool
    ) -> None:
        """feature[slot] = (C feature[slot] ± sum) / total, chunk by chunk (`subtract` for `unmerge`).

        Per chunk: gather the stored rows, scale them by C / total into a float32 buffer, let the sparse kernel add
        the frame's count-weighted patch features (pre-scaled by ±1 / total) on top, store back.
        """
        assert frame.indptr is not None and frame.pair_count is not None
        ws = self.workspace
        ft = torch.from_numpy(self._feat)
        acc_np = ws.get("sums", CHUNK_ROWS)
        stored_np = ws.get("stored", CHUNK_ROWS, self._dtype.name)
        acc_t, stored_t = torch.from_numpy(acc_np), torch.from_numpy(stored_np)
        inv_total = (1.0 / np.maximum(total, 1e-6)).astype(np.float32)
        keep_scale = torch.from_numpy((old_c * inv_total).astype(np.float32))
        pair_voxel = np.repeat(np.arange(len(frame)), np.diff(frame.indptr))
        weights = frame.pair_count * inv_total[pair_voxel]
        if subtract:
            weights = -weights
        for lo in range(0, all_slots.size, CHUNK_ROWS):
            hi = min(lo + CHUNK_ROWS, all_slots.size)
            c = hi - lo
            idx = torch.from_numpy(all_slots[lo:hi])
            st, acc = stored_t[:c], acc_t[:c]
            torch.index_select(ft, 0, idx, out=st)
            torch.mul(st, keep_scale[lo:hi, None], out=acc)
            frame.feature_sums(lo, hi, acc_np, weights=weights, accumulate=True)
            st.copy_(acc)
            ft.index_copy_(0, idx, st)

    def unmerge(self, frame: FrameVoxels) -> int:
        """Take a frame's contribution back out (the inverse of `merge`, up to later removals).

        Voxels whose count drops to zero are removed; a voxel whose feature weight drops to zero keeps its
        geometry with a zero feature. Times and image ids are left as they are. Voxels of the frame that are no
        longer in the map are skipped (the caller skips those removed and re-created since, see
        `memory.removals`).

        Returns:
            The number of voxels removed.
        """
        found, slots = self.lookup(frame.keys)
        if slots.size == 0:
            return 0
        old_c = np.zeros(len(frame), np.float32)
        old_c[found] = self._count[slots]
        new_c = old_c - frame.counts
        keep = found & (new_c > 0.5)
        drop = found & ~keep
        all_slots = np.zeros(len(frame), np.int64)
        all_slots[found] = slots
        ks, kc = all_slots[keep], new_c[keep]
        self._pos[ks] = (self._pos[ks] * old_c[keep][:, None] - frame.pos_sum[keep]) / kc[:, None]
        self._count[ks] = kc
        if frame.has_features and ks.size:
            old_w = np.zeros(len(frame), np.float32)
            old_w[found] = self._fweight[slots]
            new_w = old_w - frame.counts
            keep_w = keep & (new_w > 0.5)
            emptied = all_slots[keep & ~keep_w]
            # rows not kept are written to a scratch slot: they get dropped (or zeroed) right after
            scratch = self._take_slots(1)
            rows = all_slots.copy()
            rows[~keep_w] = scratch[0]
            self._merge_features(frame, rows, old_w, np.where(keep_w, new_w, 1.0), subtract=True)
            self._fweight[all_slots[keep_w]] = new_w[keep_w]
            self._feat[emptied] = 0
            self._fweight[emptied] = 0
            self._free = np.concatenate([self._free, scratch])
        self.remove_slots(slots[~keep[found]])
        self.version += 1
        return int(drop.sum())

    def set_latest(self, slots: np.ndarray, times: np.ndarray, image_ids: np.ndarray) -> None:
        """Overwrite the latest observation time and image id of `slots` (a refresh that took the latest
        evidence out)."""
        self._time[slots] = times
        self._image[slots] = image_ids
        self.version += 1

    def remove_slots(self, slots: np.ndarray) -> None:
        """Delete the voxels in `slots` (their slots go to the free list)."""
        if slots.size == 0:
            return
        pos = np.searchsorted(self._index_keys, self._keys[slots])
        self._index_keys = np.delete(self._index_keys, pos)
        self._index_slots = np.delete(self._index_slots, pos)
        self._alive[slots] = False
        self._count[slots] = 0
        self._fweight[slots] = 0
        self._free = np.concatenate([self._free, slots])
        self.version += 1

    def removal_slots(
        self,
        depth: np.ndarray,
        k: np.ndarray,
        pose: np.ndarray,
        max_depth: float,
        epsilon: float,
        spare_keys: np.ndarray | None = None,
        older_than: float | None = None,
        candidates: np.ndarray | None = None,
    ) -> np.ndarray:
        """Slots of the voxels that Eq. (1)-(2) removes for this depth image.

        A voxel whose position projects to pixel (h, w) inside the image at depth d is removed when
        0 < d < min(max_depth, D[h, w] + ε). Pixels without a measurement (D = 0) remove nothing.

        Args:
            depth: (H, W) depth in metres (the resolution that `k` describes).
            k: intrinsics of `depth`.
            pose: camera-to-world pose.
            max_depth: the 3 m of Eq. (2).
            epsilon: ε of Eq. (2).
            spare_keys: sorted keys that the same frame re-observes (they are occupied by definition and keep their
                history instead of being removed and re-added).
            older_than: only voxels whose latest evidence is older than this time can go (re-integrating an old
                observation must not remove what appeared after it); None: any voxel.
            candidates: only these slots are tested (default: every voxel).
        """
        slots = self._index_slots if candidates is None else candidates
        if older_than is not None:
            slots = slots[self._time[slots] < older_than]
        if slots.size == 0:
            return slots
        h, w, d = project(self._pos[slots], k, pose)
        height, width = depth.shape[:2]
        inside = (d > 0) & (d < max_depth) & (h >= 0) & (h < height) & (w >= 0) & (w < width)
        cand = np.flatnonzero(inside)
        dd = depth[h[cand], w[cand]]
        limit = np.minimum(np.float32(max_depth), dd + np.float32(epsilon))
        hit = cand[(dd > 0) & (d[cand] < limit)]
        out = slots[hit]
        if spare_keys is not None and spare_keys.size and out.size:
            keys = self._keys[out]
            pos = np.minimum(np.searchsorted(spare_keys, keys), spare_keys.size - 1)
            out = out[spare_keys[pos] != keys]
        return out

    # ---------------------------------------------------------------- queries
    def __len__(self) -> int:
        return int(self._index_keys.size)

    @property
    def slots(self) -> np.ndarray:
        """Slots of all voxels, in key order (a copy)."""
        return self._index_slots.copy()

    def alive_slots(self, mask: np.ndarray) -> np.ndarray:
        """The occupied slots among those set in `mask` (a bool array over slots, any length)."""
        n = min(mask.size, self._alive.size)
        return np.flatnonzero(mask[:n] & self._alive[:n])

    def keys(self, slots: np.ndarray) -> np.ndarray:
        """Voxel keys of `slots`."""
        return self._keys[slots]

    def positions(self, slots: np.ndarray | None = None) -> np.ndarray:
        """(n, 3) mean point positions of `slots` (default: all voxels, in key order)."""
        return self._pos[self._index_slots if slots is None else slots]

    def centres(self, slots: np.ndarray | None = None) -> np.ndarray:
        """(n, 3) voxel centres of `slots` (default: all voxels, in key order)."""
        return key_centres(self._keys[self._index_slots if slots is None else slots], self.voxel_size)

    def counts(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Observation counts (points assigned) of `slots`."""
        return self._count[self._index_slots if slots is None else slots]

    def times(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Latest observation times of `slots`."""
        return self._time[self._index_slots if slots is None else slots]

    def image_ids(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Id of the last image that saw each voxel of `slots`."""
        return self._image[self._index_slots if slots is None else slots]

    def keyframe_image_ids(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Id of the last keyframe that saw each voxel of `slots` (-1: none)."""
        return self._kf_image[self._index_slots if slots is None else slots]

    def feature_weights(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Points that came with a feature, per voxel of `slots` (the weight of the feature mean)."""
        return self._fweight[self._index_slots if slots is None else slots]

    def features(self, slots: np.ndarray | None = None) -> np.ndarray:
        """(n, D) stored features of `slots` (storage dtype)."""
        return self._feat[self._index_slots if slots is None else slots]

    def scores(self, query: np.ndarray, slots: np.ndarray | None = None) -> np.ndarray:
        """Inner products of the feature of each voxel of `slots` (default: all, key order) with `query`."""
        slots = self._index_slots if slots is None else slots
        q = torch.from_numpy(np.ascontiguousarray(query, dtype=np.float32))
        ft = torch.from_numpy(self._feat)
        out = np.empty(slots.size, np.float32)
        chunk = 8192
        for start in range(0, slots.size, chunk):
            idx = torch.from_numpy(slots[start : start + chunk])
            rows = torch.from_numpy(self.workspace.get("query", idx.numel(), self._dtype.name))
            torch.index_select(ft, 0, idx, out=rows)
            if self._torch_dtype != torch.float32:
                rows32 = torch.from_numpy(self.workspace.get("query32", idx.numel()))
                rows32.copy_(rows)
                rows = rows32
            out[start : start + chunk] = (rows @ q).numpy()
        return out

    def nbytes(self) -> int:
        """Bytes held by the map's arrays (allocated capacity, not only the occupied part)."""
        arrays = (
            self._keys,
            self._alive,
            self._count,
            self._fweight,
            self._image,
            self._kf_image,
            self._time,
            self._pos,
            self._feat,
        )
        return int(
            sum(a.nbytes for a in arrays) + self._free.nbytes + self._index_keys.nbytes + self._index_slots.nbytes
        )

    # ---------------------------------------------------------------- snapshot support
    def state(self) -> dict[str, np.ndarray]:
        """The occupied voxels as compact arrays (for snapshots)."""
        s = self._index_slots
        return {
            "keys": self._keys[s],
            "count": self._count[s],
            "fweight": self._fweight[s],
            "image": self._image[s],
            "kf_image": self._kf_image[s],
            "time": self._time[s],
            "pos": self._pos[s],
            "feat": self._feat[s],
        }

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Replace the content with arrays written by `state` (a state without "fweight" takes the counts)."""
        n = int(state["keys"].size)
        self._allocate(max(n, 1024))
        order = np.argsort(state["keys"], kind="stable")
        self._keys[:n] = state["keys"][order]
        self._alive[:n] = True
        self._count[:n] = state["count"][order]
        self._fweight[:n] = state.get("fweight", state["count"])[order]
        self._image[:n] = state["image"][order]
        self._kf_image[:n] = state["kf_image"][order]
        self._time[:n] = state["time"][order]
        self._pos[:n] = state["pos"][order]
        self._feat[:n] = state["feat"][order].astype(self._dtype)
        self._hw = n
        self._index_keys = self._keys[:n].copy()
        self._index_slots = np.arange(n, dtype=np.int64)
        self.version += 1
