"""Carrying out an RMP decision: rebuild stored observations at the poses an updated pose graph gives them.

`memory.rmp` decides which observations to rebuild; this module rebuilds them without resurrecting what later
observations removed and without removing what appeared after them:

1. take each one out at its integration pose (global reintegration clears the whole map instead), except in the
   voxel cells that a later removal cleared: its points there are already gone (`memory.removals`);
2. forget their removal records (made at the old poses);
3. oldest first, put each one back: re-run its removal (Eq. (1)-(2), on its stored depth) at the new pose against
   older evidence only, record it, and merge it without the points that lay, at its old pose, in cells that a
   later removal by an observation not being rebuilt cleared (the removed evidence is those points, wherever the
   correction moves them). Between them, every later stored observation that is not rebuilt (a *witness*) re-runs
   its removal on the voxels touched so far, again against older evidence only: the witness's depth, which saw
   the place empty, also removes what the corrected poses put in front of it. Witnesses that were pruned or
   dropped their depth act through their cell records only.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import torch

from memory.config import MemoryConfig
from memory.observations import Observation, ObservationStore
from memory.removals import RemovalLog, RemovalTable
from memory.voxel_map import FrameVoxels, VoxelMap, voxel_keys

PointFilter = Callable[[np.ndarray], np.ndarray]


class Aggregate(Protocol):
    """Voxelise a depth image (`SpatialMemory._aggregate`): depth, K, pose, pixel stride, patch features or None,
    full image shape, patch stride, and a filter from world points to the mask of those to use."""

    def __call__(
        self,
        depth: np.ndarray,
        k: np.ndarray,
        pose: np.ndarray,
        stride: int,
        features: np.ndarray | None,
        image_shape: tuple[int, int],
        patch_stride: int,
        keep_points: PointFilter | None = None,
    ) -> FrameVoxels: ...


Prepared = tuple[Observation, np.ndarray, FrameVoxels, np.ndarray]


@dataclass
class Reintegrator:
    """The parts of a memory that a rebuild changes, and how to voxelise a stored observation."""

    config: MemoryConfig
    voxels: VoxelMap
    observations: ObservationStore
    removals: RemovalLog
    aggregate: Aggregate

    def stored_frame(self, obs: Observation, pose: np.ndarray, features: np.ndarray | None) -> FrameVoxels | None:
        """A stored observation's voxels at `pose` (None without stored depth)."""
        depth = obs.decode_depth_strided()
        if depth is None:
            return None
        return self.aggregate(depth, obs.strided_intrinsics(), pose, 1, features, obs.image_shape, obs.depth_stride)

    def rebuild(
        self, targets: list[Observation], poses: dict[int, np.ndarray], witnesses: list[Observation], reset: bool
    ) -> None:
        """Rebuild `targets` (stored, with depth) at `poses` (id → new pose); see the module docstring.

        Args:
            targets: the observations to rebuild.
            poses: the new pose of each target.
            witnesses: later stored observations with depth that are not rebuilt (their pose stands).
            reset: clear the map first (global reintegration) instead of taking the targets out.
        """
        if reset:
            self.voxels.clear()
        else:
            self._take_out(targets)
        self.removals.drop({o.obs_id for o in targets})
        kept = self.removals.table()
        order = sorted(targets, key=lambda o: o.obs_id)
        later = sorted(witnesses, key=lambda o: o.obs_id)
        touched = np.zeros(0, bool)  # slots merged into so far (a witness looks only at these voxels)
        size = max((o.features.shape[0] * o.features.shape[1] for o in order if o.features is not None), default=0)
        buffers = [np.empty((size, self.config.feature_dim), np.float32) for _ in range(3)]  # merging + two ahead
        with ThreadPoolExecutor(max_workers=1) as pool:

            def submit(i: int) -> Future[Prepared | None]:
                return pool.submit(self._prepare, order[i], poses[order[i].obs_id], buffers[i % 3], kept)

            pending = [submit(i) for i in range(min(2, len(order)))]
            w = 0
            for i in range(len(order)):
                ready = pending.pop(0).result()
                if i + 2 < len(order):
                    pending.append(submit(i + 2))
                while w < len(later) and later[w].obs_id < order[i].obs_id:
                    self._witness(later[w], touched)
                    w += 1
                if ready is not None:
                    self._put_back(ready)
                    if later:
                        touched = self._mark(touched, ready[2].keys)
            for witness in later[w:]:
                self._witness(witness, touched)

    def _take_out(self, targets: list[Observation]) -> None:
        """Step 1 of a refresh: each target out at its integration pose, then the voxels whose latest evidence was
        a target get, as their latest time, a bound on what is left in them.

        The bound is the time of the newest observation that is not rebuilt and is older than that target
        (stored, or the newest pruned one): the evidence left is at most that recent, so a rebuilt observation
        newer than it may remove the voxel, as it did when it was first added.
        """
        before = self.removals.table()
        keys = []
        for obs in targets:
            old = self.stored_frame(obs, obs.pose, obs.features)
            if old is not None:
                old = old.subset(~before.removed_after(old.keys, obs.timestamp))
                self.voxels.unmerge(old)
                keys.append(old.keys)
        if not keys:
            return
        _, slots = self.voxels.lookup(np.unique(np.concatenate(keys)))
        ids = {o.obs_id for o in targets}
        latest = self.voxels.image_ids(slots)
        stale = np.isin(latest, np.fromiter(ids, np.int64, len(ids)))
        slots, latest = slots[stale], latest[stale]
        if slots.size == 0:
            return
        others = np.array([o.timestamp for o in self.observations if o.obs_id not in ids])
        others = np.sort(np.append(others, self.observations.newest_pruned_time))
        target_time = {o.obs_id: o.timestamp for o in targets}
        t_latest = np.array([target_time[i] for i in latest.tolist()])
        below = np.searchsorted(others, t_latest, side="left") - 1  # the newest other strictly older
        bound = np.where(below >= 0, others[np.maximum(below, 0)], -np.inf)
        self.voxels.set_latest(slots, bound, np.full(slots.size, -1, np.int64))

    def _prepare(self, obs: Observation, pose: np.ndarray, buffer: np.ndarray, kept: RemovalTable) -> Prepared | None:
        """Decode an observation and voxelise it at `pose` (independent of the map: runs in the helper thread).

        A point is left out when, at the observation's old pose, it lay in a cell that a later removal cleared
        (`kept`): the removed evidence is the point, wherever the correction moves it. `buffer` receives the
        float32 features (it must not be in use by a frame still being merged).
        """
        depth = obs.decode_depth_strided()
        if depth is None:
            return None
        feats = None
        if obs.features is not None:  # float16 → float32 in a private buffer (this runs beside the merge)
            flat = obs.features.reshape(-1, obs.features.shape[-1])
            if buffer.shape[0] < flat.shape[0] or buffer.shape[1] != flat.shape[1]:
                buffer = np.empty(flat.shape, np.float32)
            feats = buffer[: flat.shape[0]]
            torch.from_numpy(feats).copy_(torch.from_numpy(flat))
            feats = feats.reshape(obs.features.shape)
        back = obs.pose @ np.linalg.inv(pose)  # new world position -> where the point was integrated
        rot, shift = back[:3, :3].astype(np.float32), back[:3, 3].astype(np.float32)
        size = self.voxels.voxel_size

        def keep(points: np.ndarray) -> np.ndarray:
            return ~kept.removed_after(voxel_keys(points @ rot.T + shift, size), obs.timestamp)

        frame = self.aggregate(depth, obs.strided_intrinsics(), pose, 1, feats, obs.image_shape, obs.depth_stride, keep)
        return obs, pose, frame, depth

    def _put_back(self, ready: Prepared) -> None:
        """Step 3 for one target: its removal at the new pose, then its merge (see the module docstring)."""
        obs, pose, frame, depth = ready
        self._remove_seen_empty(obs, depth, pose, keep=frame.keys)
        self.voxels.merge(frame, obs.obs_id, obs.is_keyframe, obs.timestamp)
        self.observations.set_pose(obs.obs_id, pose)

    def _mark(self, touched: np.ndarray, keys: np.ndarray) -> np.ndarray:
        """`touched` with the slots of `keys` set (grown as the map grew)."""
        _, slots = self.voxels.lookup(keys)
        if slots.size and slots.max() >= touched.size:
            grown = np.zeros(int(slots.max()) + 1 + 1024, bool)
            grown[: touched.size] = touched
            touched = grown
        touched[slots] = True
        return touched

    def _witness(self, obs: Observation, touched: np.ndarray) -> None:
        """A later observation's removal, re-run on the voxels the rebuild touched so far (older evidence only)."""
        slots = self.voxels.alive_slots(touched)  # a touched voxel removed since is skipped
        if slots.size == 0:
            return
        depth = obs.decode_depth_strided()
        if depth is not None:
            self._remove_seen_empty(obs, depth, obs.pose, candidates=slots)

    def _remove_seen_empty(
        self,
        obs: Observation,
        depth: np.ndarray,
        pose: np.ndarray,
        keep: np.ndarray | None = None,
        candidates: np.ndarray | None = None,
    ) -> None:
        """Eq. (1)-(2) for a stored observation at `pose`, against older evidence only, and its removal recorded.

        Args:
            obs: the observation (its time bounds what it may remove; its id names the record).
            depth: its stored strided depth.
            pose: the pose to project with (the corrected one for a rebuilt observation).
            keep: voxel keys the observation itself re-observes (never removed).
            candidates: only these slots are considered (a witness re-checks what the rebuild touched).
        """
        cfg = self.config
        removed = self.voxels.removal_slots(
            depth,
            obs.strided_intrinsics(),
            pose,
            cfg.max_depth,
            cfg.removal_epsilon,
            spare_keys=keep,
            older_than=obs.timestamp,
            candidates=candidates,
        )
        self.removals.record(obs.obs_id, obs.timestamp, self.voxels.keys(removed))
        self.voxels.remove_slots(removed)
