"""`SpatialMemory`: the dynamic spatio-semantic voxel memory with RMP, the one object the other rooms use.

Adding a frame (DREAM Sec. III-A): the depth is back-projected with the camera pose (every `depth_stride`-th
pixel, up to `max_depth`), each point takes the feature of its patch, and the points are merged into voxels. Before
the merge, every existing voxel that Eq. (1)-(2) puts between the camera and the observed surface (on the full
depth image) is removed, except those the same frame re-observes, and the removal is recorded (`memory.removals`).
The frame is then stored in the observation store, an intermediate frame with its pose relative to the latest
keyframe, and a pose-graph update goes through RMP (`apply_pose_graph_update`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from memory.config import MemoryConfig
from memory.features import FeatureMap, patch_index
from memory.geometry import backproject, check_intrinsics, orthonormalize_pose
from memory.maps2d import GridMaps, Maps2D, plane_axes
from memory.observations import Observation, ObservationStore, encode_color, encode_depth_mm
from memory.reintegration import Reintegrator
from memory.removals import RemovalLog
from memory.retained import RetainedGeometry
from memory.rmp import RmpBranch, RmpDecision, decide
from memory.snapshot import SnapshotParts, load_snapshot, save_snapshot
from memory.voxel_map import FrameVoxels, VoxelMap, aggregate_frame


@dataclass
class AddResult:
    """What `add_frame` did: the observation id, points used, voxels removed, and voxels after the update."""

    obs_id: int
    n_points: int
    n_removed: int
    n_voxels: int


@dataclass
class RmpReport:
    """What `apply_pose_graph_update` did.

    Attributes:
        decision: the RMP decision.
        n_reintegrated: observations rebuilt (keyframes and intermediate frames).
        seconds: the time it took.
        n_intermediate: of those, intermediate frames (moved with their reference keyframe).
        ignored: ids the update named that are not stored keyframes (never added, pruned, or not keyframes).
    """

    decision: RmpDecision
    n_reintegrated: int
    seconds: float
    n_intermediate: int = 0
    ignored: list[int] = field(default_factory=list)

    @property
    def branch(self) -> RmpBranch:
        """The RMP branch taken."""
        return self.decision.branch


@dataclass
class VoxelHits:
    """The best voxels for a query feature, best first.

    Attributes:
        slots: voxel slot ids (valid until the memory changes).
        scores: inner products with the query.
        positions: (k, 3) voxel positions.
        image_ids: the latest stored image that saw each voxel (-1: none left).
    """

    slots: np.ndarray
    scores: np.ndarray
    positions: np.ndarray
    image_ids: np.ndarray


@dataclass
class ObservationImage:
    """A stored observation decoded: colour (RGB, None if dropped), depth (metres, full size), K and pose."""

    obs_id: int
    timestamp: float
    color: np.ndarray | None
    depth: np.ndarray | None
    intrinsics: np.ndarray
    pose: np.ndarray
    is_keyframe: bool


def to_millimetres(depth: np.ndarray) -> np.ndarray:
    """uint16 millimetres of a depth image in metres (NaN, negative and infinite: 0; beyond 65.534 m: 0)."""
    mm = np.rint(np.nan_to_num(depth, nan=0.0, posinf=0.0, neginf=0.0) * np.float32(1000.0))
    mm[(mm < 0) | (mm >= 65535)] = 0
    return mm.astype(np.uint16)


class SpatialMemory:
    """The voxel memory, the observation store and RMP behind one interface.

    Args:
        config: the configuration (default: the DREAM preset).
    """

    def __init__(self, config: MemoryConfig | None = None) -> None:
        self.config = config or MemoryConfig()
        self.voxels = VoxelMap(self.config.voxel_size, self.config.feature_dim, self.config.feature_dtype)
        self.observations = ObservationStore(self.config)
        #: The floor plan global resets cannot rebuild (`memory.retained`): the 2D maps use it where voxels lack.
        self.retained = RetainedGeometry(plane_axes(np.asarray(self.config.up, np.float64)), self.config.voxel_size)
        self._maps = Maps2D(self.config, self.retained)
        self.removals = RemovalLog()
        self._reintegrator = Reintegrator(self.config, self.voxels, self.observations, self.removals, self._aggregate)
        self._next_id = 0
        self._last_keyframe: int | None = None
        self.last_time = 0.0

    # ------------------------------------------------------------------ adding
    def add_frame(
        self,
        color: np.ndarray,
        depth: np.ndarray,
        intrinsics: np.ndarray,
        pose: np.ndarray,
        timestamp: float,
        features: FeatureMap | None = None,
        is_keyframe: bool = False,
        obs_id: int | None = None,
    ) -> AddResult:
        """Integrate one RGB-D frame and store it.

        Args:
            color: (H, W, 3) uint8 RGB.
            depth: (H, W) depth in metres (0 or NaN: no measurement).
            intrinsics: 3x3 K.
            pose: 4x4 camera-to-world (OpenCV axes); re-orthonormalised.
            timestamp: capture time in seconds.
            features: per-patch features of `color` (None: geometry only, zero features).
            is_keyframe: whether SLAM made this frame a pose-graph node.
            obs_id: the image id (default: one more than the last); must grow.

        Raises:
            ValueError: for inconsistent shapes, a bad pose or intrinsics, or a feature length other than
                `config.feature_dim`.
        """
        cfg = self.config
        color, depth_full, k, pose = self._check_frame(color, depth, intrinsics, pose, features)
        oid = self._next_id if obs_id is None else int(obs_id)
        stride = cfg.depth_stride
        # the points come from exactly the depth that is stored (strided, in mm), so that a refresh can take this
        # frame's contribution back out voxel for voxel
        stored_mm = to_millimetres(depth_full[::stride, ::stride])
        k_strided = k.copy()
        k_strided[:2] /= stride
        sub = stored_mm.astype(np.float32) * np.float32(0.001)
        frame = self._aggregate(sub, k_strided, pose, 1, features, depth_full.shape, stride)
        if len(self.observations) and oid < self._next_id:  # checked before the map changes
            raise ValueError(f"observation id {oid} is not newer than the last one; expected growing ids")
        removed = self.voxels.removal_slots(depth_full, k, pose, cfg.max_depth, cfg.removal_epsilon, frame.keys)
        if cfg.rmp:  # only a refresh reads the records: the DynaMem preset keeps none
            self.removals.record(oid, float(timestamp), self.voxels.keys(removed))
        self.voxels.remove_slots(removed)
        self.voxels.merge(frame, oid, is_keyframe, timestamp)
        feats = None
        if features is not None:
            src = torch.from_numpy(np.ascontiguousarray(features.features))
            feats = src.to(torch.float16 if cfg.feature_dtype == "float16" else torch.float32).numpy()
            if feats is features.features:
                feats = feats.copy()
        obs = Observation(
            obs_id=oid,
            timestamp=float(timestamp),
            pose=pose,
            optimised_pose=pose.copy(),
            intrinsics=k,
            is_keyframe=bool(is_keyframe),
            image_shape=(int(depth.shape[0]), int(depth.shape[1])),
            depth_stride=stride,
            color_jpeg=encode_color(color, cfg.jpeg_quality),
            depth_png=encode_depth_mm(stored_mm),
            features=feats,
        )
        self._attach(obs)
        self.observations.add(obs)
        pruned = self.observations.take_pruned()
        if pruned:
            oldest = next(iter(self.observations), None)
            self.removals.fold(pruned, oldest.timestamp if oldest is not None else None)
        self._next_id = oid + 1
        self.last_time = max(self.last_time, float(timestamp))
        return AddResult(oid, int(frame.counts.sum()), int(removed.size), len(self.voxels))

    def _attach(self, obs: Observation) -> None:
        """Give an observation its reference keyframe and relative pose (a keyframe is its own reference)."""
        if obs.is_keyframe:
            obs.reference, obs.relative = obs.obs_id, np.eye(4)
            self._last_keyframe = obs.obs_id
            return
        ref = self.observations.get(self._last_keyframe) if self._last_keyframe is not None else None
        if ref is None:
            return
        # against the keyframe's latest optimised pose: that is where SLAM puts the keyframe now
        obs.reference = ref.obs_id
        obs.relative = np.linalg.inv(ref.optimised_pose) @ obs.pose

    def _check_frame(
        self,
        color: np.ndarray,
        depth: np.ndarray,
        intrinsics: np.ndarray,
        pose: np.ndarray,
        features: FeatureMap | None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        depth = np.asarray(depth)
        color = np.asarray(color)
        if depth.ndim != 2:
            raise ValueError(f"depth must be an (H, W) image in metres; got shape {depth.shape}")
        if color.shape != (*depth.shape, 3) or color.dtype != np.uint8:
            raise ValueError(
                f"colour must be an (H, W, 3) uint8 RGB image the size of the depth {depth.shape}; "
                f"got {color.shape} {color.dtype}"
            )
        k = np.asarray(intrinsics, dtype=np.float64)
        check_intrinsics(k)
        pose = np.asarray(pose, dtype=np.float64)
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise ValueError(f"pose must be a finite 4x4 camera-to-world matrix; got shape {pose.shape}")
        if features is not None and features.dim != self.config.feature_dim:
            raise ValueError(
                f"features have length {features.dim}; expected config.feature_dim = {self.config.feature_dim}"
            )
        # float32 metres as given (NaN compares false: no point, no removal); only the stored copy is rounded to mm
        return color, np.asarray(depth, dtype=np.float32), k, orthonormalize_pose(pose)

    def _aggregate(
        self,
        depth: np.ndarray,
        k: np.ndarray,
        pose: np.ndarray,
        stride: int,
        features: FeatureMap | np.ndarray | None,
        image_shape: tuple[int, int],
        patch_stride: int,
        keep_points: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> FrameVoxels:
        """Back-project a depth image at `stride` and reduce it to voxels.

        `patch_stride` is the stride of the used pixels in the full image of `image_shape` that the feature patches
        tile (equal to `stride` for a full-size depth; the storage stride for a stored, already strided one).
        `keep_points` maps the (N, 3) world points to a mask of those to use (None: all).
        """
        points, valid = backproject(depth, k, pose, stride, self.config.max_depth)
        keep = keep_points(points) if keep_points is not None else None
        if keep is not None:
            points = points[keep]
        if features is None:
            return aggregate_frame(points, None, None, self.config.voxel_size)
        grid = features.features if isinstance(features, FeatureMap) else features
        pidx = patch_index(image_shape, grid.shape[:2], patch_stride).reshape(-1)[valid]
        if keep is not None:
            pidx = pidx[keep]
        flat = grid.reshape(-1, grid.shape[2])
        if not (flat.dtype == np.float32 and flat.flags["C_CONTIGUOUS"]):  # stored float16: convert in scratch space
            patch_feats = self.voxels.workspace.get("patches", flat.shape[0])
            torch.from_numpy(patch_feats).copy_(torch.from_numpy(np.ascontiguousarray(flat)))
            flat = patch_feats
        return aggregate_frame(points, pidx, flat, self.config.voxel_size)

    # ------------------------------------------------------------------ RMP
    def apply_pose_graph_update(self, poses: Mapping[int, np.ndarray]) -> RmpReport:
        """Take a pose-graph update through RMP.

        Every named stored keyframe records its optimised pose, and every intermediate frame whose reference
        keyframe is stored follows it (reference' · relative). Then, by the RMP decision (see `memory.rmp`):
        global reintegration resets the voxels and rebuilds, in chronological order, every stored observation whose
        pose it can reconstruct (keyframes, and intermediate frames whose reference keyframe is stored); regional
        and local refreshes rebuild each moved keyframe of their window and the intermediate frames attached to it:
        taken out at the old pose, then, oldest first, put back at the new one. Every rebuilt observation re-runs
        its removal (Eq. (1)-(2), on its stored depth, only against older evidence), and none of them brings back
        a voxel that a later observation removed (`memory.removals`). Rebuilt observations take the new pose as
        their integration pose.

        Args:
            poses: observation id → optimised 4x4 camera-to-world pose. Ids that are not stored keyframes are
                listed in the report's `ignored`.
        """
        start = time.perf_counter()
        optimised, ignored = self._record_poses(poses)
        keyframes = self.observations.keyframes()
        decision = decide([o.obs_id for o in keyframes], {o.obs_id: o.pose for o in keyframes}, optimised, self.config)
        reset = decision.branch == RmpBranch.GLOBAL
        targets = self._targets(decision)
        if reset:  # what the rebuild cannot bring back keeps its place on the floor plan (`memory.retained`)
            self.retained.retain(self.voxels, np.fromiter((o.obs_id for o in targets), np.int64, len(targets)))
        if targets:
            ids = {o.obs_id for o in targets}
            first = min(ids)
            # later observations that keep their pose re-run their removal on what the rebuild puts back
            witnesses = [
                o
                for o in self.observations
                if not reset and o.obs_id > first and o.obs_id not in ids and o.depth_png is not None
            ]
            poses_now = {o.obs_id: self._followed_pose(o) for o in targets}
            self._reintegrator.rebuild(targets, {k: v for k, v in poses_now.items() if v is not None}, witnesses, reset)
        elif reset:
            self.voxels.clear()
        n_inter = sum(1 for o in targets if not o.is_keyframe)
        return RmpReport(decision, len(targets), time.perf_counter() - start, n_inter, ignored)

    def _record_poses(self, poses: Mapping[int, np.ndarray]) -> tuple[dict[int, np.ndarray], list[int]]:
        """Give the named stored keyframes their optimised poses and the intermediate frames the poses they follow
        from them; returns (the keyframes' optimised poses, the ids that are not stored keyframes)."""
        optimised: dict[int, np.ndarray] = {}
        ignored: list[int] = []
        for oid, pose in poses.items():
            obs = self.observations.get(int(oid))
            if obs is None or not obs.is_keyframe:
                ignored.append(int(oid))
                continue
            p = orthonormalize_pose(np.asarray(pose, dtype=np.float64))
            optimised[obs.obs_id] = p
            obs.optimised_pose = p.copy()
        for obs in self.observations:
            follow = self._followed_pose(obs)
            if follow is not None and not obs.is_keyframe:
                obs.optimised_pose = follow
        return optimised, sorted(ignored)

    def _targets(self, decision: RmpDecision) -> list[Observation]:
        """The stored observations (with depth) that the decision rebuilds: for the global branch every one whose
        pose can be rebuilt; for the refreshes the moved keyframes of the window and their intermediate frames."""
        if decision.branch == RmpBranch.GLOBAL:
            return [o for o in self.observations if o.depth_png is not None and self._followed_pose(o) is not None]
        if decision.branch not in (RmpBranch.REGIONAL, RmpBranch.LOCAL):
            return []
        moved = set(decision.refresh)
        return [
            o
            for o in self.observations
            if o.depth_png is not None and (o.obs_id in moved or (not o.is_keyframe and o.reference in moved))
        ]

    def _followed_pose(self, obs: Observation) -> np.ndarray | None:
        """The pose the pose graph gives an observation now: a keyframe's optimised pose, an intermediate frame's
        reference' · relative; None when its reference keyframe is gone (or it never had one)."""
        if obs.is_keyframe:
            return obs.optimised_pose
        if obs.reference is None or obs.relative is None:
            return None
        ref = self.observations.get(obs.reference)
        return ref.optimised_pose @ obs.relative if ref is not None else None

    # ------------------------------------------------------------------ queries
    def __len__(self) -> int:
        return len(self.voxels)

    def best_voxels(self, query: np.ndarray, k: int = 10) -> VoxelHits:
        """The `k` voxels whose feature has the highest inner product with `query` (e.g. a text embedding).

        Raises:
            ValueError: if the query length is not `config.feature_dim`.
        """
        q = np.asarray(query, dtype=np.float32).reshape(-1)
        if q.size != self.config.feature_dim:
            raise ValueError(f"query has length {q.size}; expected config.feature_dim = {self.config.feature_dim}")
        slots = self.voxels.slots
        if slots.size == 0:
            empty = np.zeros(0, np.int64)
            return VoxelHits(empty, np.zeros(0, np.float32), np.zeros((0, 3), np.float32), empty)
        scores = self.voxels.scores(q, slots)
        k = min(int(k), slots.size)
        top = np.argpartition(-scores, k - 1)[:k]
        top = top[np.argsort(-scores[top], kind="stable")]
        best = slots[top]
        return VoxelHits(best, scores[top], self.voxels.positions(best), self.latest_image_ids(best))

    def latest_image_ids(self, slots: np.ndarray) -> np.ndarray:
        """For each voxel slot, the newest stored observation with colour that saw it (-1: none left).

        That is the last image that saw the voxel if its colour is still stored, else the last keyframe that saw
        it (keyframes keep their images) if it is still stored.
        """
        last = self.voxels.image_ids(slots)
        kf = self.voxels.keyframe_image_ids(slots)
        out = np.full(last.size, -1, np.int64)
        for i, (a, b) in enumerate(zip(last.tolist(), kf.tolist(), strict=True)):
            for cand in (a, b):
                obs = self.observations.get(cand) if cand >= 0 else None
                if obs is not None and obs.color_jpeg is not None:
                    out[i] = cand
                    break
        return out

    def get_image(self, obs_id: int) -> ObservationImage:
        """A stored observation, decoded (colour None if it was dropped; depth at full size, nearest pixel).

        Raises:
            KeyError: if the observation is not (or no longer) stored.
        """
        obs = self.observations.get(obs_id)
        if obs is None:
            raise KeyError(f"observation {obs_id} is not stored (never added, or pruned)")
        return ObservationImage(
            obs.obs_id,
            obs.timestamp,
            obs.decode_color(),
            obs.decode_depth(),
            obs.intrinsics.copy(),
            obs.optimised_pose.copy(),
            obs.is_keyframe,
        )

    def points_in_box(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(slots, positions) of the voxels whose position lies in the axis-aligned box [lo, hi]."""
        slots = self.voxels.slots
        pos = self.voxels.positions(slots)
        inside = np.all((pos >= np.asarray(lo, np.float32)) & (pos <= np.asarray(hi, np.float32)), axis=1)
        return slots[inside], pos[inside]

    def points_near(self, centre: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """(slots, positions) of the voxels within `radius` metres of `centre`."""
        slots = self.voxels.slots
        pos = self.voxels.positions(slots)
        near = np.sum((pos - np.asarray(centre, np.float32)) ** 2, axis=1) <= radius * radius
        return slots[near], pos[near]

    def last_seen(self, slots: np.ndarray | None = None) -> np.ndarray:
        """Latest observation time of each voxel of `slots` (default: all voxels, in key order)."""
        return self.voxels.times(slots)

    def grid_maps(self, cell_size: float | None = None) -> GridMaps:
        """Obstacle / navigable / frontier grids of the current memory (cached until the memory changes)."""
        return self._maps.grids(self.voxels, cell_size)

    def recency_map(self, now: float | None = None, cell_size: float | None = None, newest: bool = False) -> np.ndarray:
        """V_T = σ(β_T (T* − μ_T)) per cell, T*[x, y] = max_z (now − t); NaN where nothing was seen (`newest`:
        min_z, the time since anything in the cell was seen; see `Maps2D.recency`)."""
        return self._maps.recency(self.voxels, self.last_time if now is None else now, cell_size, newest)

    def last_seen_map(self, cell_size: float | None = None) -> np.ndarray:
        """Per cell, the latest time anything in it was seen; NaN where nothing was (`Maps2D.last_seen`)."""
        return self._maps.last_seen(self.voxels, cell_size)

    def semantic_map(self, query: np.ndarray, cell_size: float | None = None) -> np.ndarray:
        """V_S = σ(β_S (S* − μ_S)) per cell, S*[x, y] = max_z f_q · f; NaN where nothing was seen."""
        return self._maps.semantic(self.voxels, np.asarray(query, np.float32), cell_size)

    # ------------------------------------------------------------------ footprint and snapshots
    def footprint_bytes(self) -> int:
        """The memory's own bytes: voxel arrays, stored compressed images, kept features, records, removal records,
        the scratch buffers of the hot path and the 2D-map caches."""
        return self.footprint()["total"]

    def footprint(self) -> dict[str, int]:
        """Footprint by part, in bytes ("images" counts the stored colour and depth, including the kept strided
        depth of intermediate frames, also given alone as "old_depth")."""
        images = depth_old = features = 0
        for o in self.observations:
            images += len(o.color_jpeg or b"") + len(o.depth_png or b"")
            features += o.features.nbytes if o.features is not None else 0
            if not o.is_keyframe and o.features is None:
                depth_old += len(o.depth_png or b"")
        parts = {
            "voxels": self.voxels.nbytes(),
            "images": images,
            "old_depth": depth_old,
            "features": features,
            "records": self.observations.nbytes() - images - features,
            "removals": self.removals.nbytes(),
            "workspace": self.voxels.workspace.nbytes(),
            "maps2d": self._maps.nbytes(),
            "retained": self.retained.nbytes(),
        }
        parts["total"] = sum(v for k, v in parts.items() if k != "old_depth")
        return parts

    def save(self, path: str | Path) -> None:
        """Write a snapshot of the whole memory to one file, atomically (see `memory.snapshot`)."""
        parts = SnapshotParts(
            config=self.config,
            voxels=self.voxels.state(),
            removals=self.removals.state(),
            observations=list(self.observations),
            next_id=self._next_id,
            last_time=self.last_time,
            last_keyframe=self._last_keyframe,
            newest_pruned_time=self.observations.newest_pruned_time,
            retained=self.retained.state(),
        )
        save_snapshot(Path(path), parts)

    @classmethod
    def load(cls, path: str | Path) -> SpatialMemory:
        """Read a snapshot written by `save`.

        Raises:
            SnapshotError: if the file is missing, truncated or not a memory snapshot.
        """
        parts = load_snapshot(Path(path))
        memory = cls(parts.config)
        memory.voxels.load_state(parts.voxels)
        if parts.removals is not None:
            memory.removals.load_state(parts.removals)
        memory.observations.replace_all(parts.observations)
        memory.observations.newest_pruned_time = parts.newest_pruned_time
        memory._next_id = parts.next_id
        memory.last_time = parts.last_time
        memory._last_keyframe = parts.last_keyframe
        memory.retained.load_state(parts.retained or {})
        return memory
