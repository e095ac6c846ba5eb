"""The observation store: every integrated frame with its pose, time, keyframe flag and intrinsics.

Payloads are kept compressed: colour as JPEG, depth as 16-bit PNG in millimetres at the integration stride, and
the per-patch feature map in the storage dtype. Retention (DREAM Sec. III-A, keyframe-guided pruning):

- features are kept only for keyframes and the last `w_rt` observations; older non-keyframes keep geometry only:
  pose, intrinsics, time and the strided depth (their colour goes unless `retain_all_images`, their depth only
  when `retain_old_depth` is False), so that RMP can rebuild them at a corrected pose;
- with `prune`, the history holds at most `l_mc` observations (the oldest non-keyframes go first) and at most `l_k`
  keyframes (the oldest go first).

The DynaMem preset keeps everything.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np

from memory.config import MemoryConfig

_RECORD_BYTES = 2 * 128 + 72 + 64  # two 4x4 float64 poses, K, scalars
_RELATIVE_BYTES = 128  # the 4x4 float64 pose relative to the reference keyframe


@dataclass
class Observation:
    """One integrated frame.

    Attributes:
        obs_id: the image id that voxels refer to (grows with time).
        timestamp: capture time in seconds.
        pose: the camera-to-world pose its data was last integrated with.
        optimised_pose: the latest pose from the pose graph (equal to `pose` until an update names it).
        intrinsics: 3x3 K of the full-resolution image.
        is_keyframe: whether SLAM made it a pose-graph node.
        image_shape: (H, W) of the full-resolution image.
        depth_stride: the stride of the stored depth image.
        color_jpeg: JPEG bytes of the RGB image, or None once dropped.
        depth_png: 16-bit PNG bytes (mm) of the strided depth, or None once dropped.
        features: (gh, gw, D) patch features, or None once dropped.
        reference: the keyframe this frame's pose is kept relative to (itself for a keyframe; the latest keyframe
            when an intermediate frame was added; None before any keyframe).
        relative: the pose relative to the reference keyframe's pose (reference⁻¹ · pose), or None: a pose-graph
            correction of the keyframe moves the frame to reference' · relative (DREAM Sec. III-A: "each stored
            observation keeps the pose and frame-transform information needed to reconstruct its camera pose").
    """

    obs_id: int
    timestamp: float
    pose: np.ndarray
    optimised_pose: np.ndarray
    intrinsics: np.ndarray
    is_keyframe: bool
    image_shape: tuple[int, int]
    depth_stride: int
    color_jpeg: bytes | None = None
    depth_png: bytes | None = None
    features: np.ndarray | None = field(default=None, repr=False)
    reference: int | None = None
    relative: np.ndarray | None = field(default=None, repr=False)

    def nbytes(self) -> int:
        """Bytes this record holds (record, compressed images, features)."""
        total = _RECORD_BYTES + (_RELATIVE_BYTES if self.relative is not None else 0)
        total += len(self.color_jpeg) if self.color_jpeg is not None else 0
        total += len(self.depth_png) if self.depth_png is not None else 0
        total += self.features.nbytes if self.features is not None else 0
        return total

    def decode_color(self) -> np.ndarray | None:
        """The RGB uint8 image, or None if it was dropped."""
        if self.color_jpeg is None:
            return None
        bgr = cv2.imdecode(np.frombuffer(self.color_jpeg, np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"observation {self.obs_id}: the stored colour JPEG is corrupt")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)

    def decode_depth_strided(self) -> np.ndarray | None:
        """The stored depth (metres, float32) at `depth_stride`, or None if it was dropped."""
        if self.depth_png is None:
            return None
        mm = cv2.imdecode(np.frombuffer(self.depth_png, np.uint8), cv2.IMREAD_UNCHANGED)
        if mm is None:
            raise ValueError(f"observation {self.obs_id}: the stored depth PNG is corrupt")
        return mm.astype(np.float32) * np.float32(0.001)

    def decode_depth(self) -> np.ndarray | None:
        """The stored depth (metres) brought back to the full image size (nearest pixel), or None."""
        sub = self.decode_depth_strided()
        if sub is None:
            return None
        if self.depth_stride == 1:
            return sub
        full = np.repeat(np.repeat(sub, self.depth_stride, axis=0), self.depth_stride, axis=1)
        return np.ascontiguousarray(full[: self.image_shape[0], : self.image_shape[1]])

    def strided_intrinsics(self) -> np.ndarray:
        """K of the strided depth image (pixel (h', w') there is pixel (s h', s w') of the full image)."""
        k = self.intrinsics.copy()
        k[:2] /= self.depth_stride
        return k


def encode_color(color: np.ndarray, quality: int) -> bytes:
    """JPEG bytes of an RGB uint8 image."""
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(color, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ValueError("the colour image could not be JPEG-encoded; expected an (H, W, 3) uint8 RGB image")
    return buf.tobytes()


def encode_depth_mm(depth_mm: np.ndarray) -> bytes:
    """Fast 16-bit PNG bytes of a uint16 depth image (mm)."""
    ok, buf = cv2.imencode(
        ".png", depth_mm, [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_RLE]
    )
    if not ok:
        raise ValueError("the depth image could not be PNG-encoded; expected an (H, W) uint16 image")
    return buf.tobytes()


class ObservationStore:
    """Chronological observations with the retention and pruning policy of the configuration."""

    def __init__(self, config: MemoryConfig) -> None:
        self.config = config
        self._obs: OrderedDict[int, Observation] = OrderedDict()
        self._bytes = 0
        self._n_keyframes = 0
        self.pruned: list[int] = []  # ids pruned since the last `take_pruned`
        self.newest_pruned_time = -np.inf  # the latest time of any pruned observation

    def __len__(self) -> int:
        return len(self._obs)

    def __contains__(self, obs_id: object) -> bool:
        return obs_id in self._obs

    def __iter__(self) -> Iterator[Observation]:
        return iter(self._obs.values())

    def get(self, obs_id: int) -> Observation | None:
        """The observation with this id, or None if it was never stored or was pruned."""
        return self._obs.get(int(obs_id))

    @property
    def n_keyframes(self) -> int:
        """Keyframes currently stored."""
        return self._n_keyframes

    def keyframes(self) -> list[Observation]:
        """The stored keyframes, oldest first."""
        return [o for o in self._obs.values() if o.is_keyframe]

    def nbytes(self) -> int:
        """Bytes held by all stored observations."""
        return self._bytes

    def add(self, obs: Observation) -> None:
        """Store an observation, then apply feature retention and pruning.

        Raises:
            ValueError: if the id is not newer than every stored id.
        """
        if self._obs and obs.obs_id <= next(reversed(self._obs)):
            raise ValueError(f"observation id {obs.obs_id} is not newer than the last one; expected growing ids")
        self._obs[obs.obs_id] = obs
        self._bytes += obs.nbytes()
        self._n_keyframes += int(obs.is_keyframe)
        self._retain()
        if self.config.prune:
            self._prune()

    def _retain(self) -> None:
        """Drop features (and colour) of the non-keyframe that just left the last-w_rt buffer."""
        cfg = self.config
        if cfg.retain_all_features and cfg.retain_all_images and cfg.retain_old_depth:
            return
        if len(self._obs) <= cfg.w_rt:
            return
        # the observation w_rt places back from the newest
        it = reversed(self._obs.values())
        for _ in range(cfg.w_rt):
            next(it)
        old = next(it)
        if old.is_keyframe:
            return
        before = old.nbytes()
        if not cfg.retain_all_features:
            old.features = None
        if not cfg.retain_all_images:
            old.color_jpeg = None
        if not cfg.retain_old_depth:
            old.depth_png = None
        self._bytes += old.nbytes() - before

    def _remove(self, obs_id: int) -> None:
        obs = self._obs.pop(obs_id)
        self._bytes -= obs.nbytes()
        self._n_keyframes -= int(obs.is_keyframe)
        self.pruned.append(obs_id)
        self.newest_pruned_time = max(self.newest_pruned_time, obs.timestamp)

    def _prune(self) -> None:
        cfg = self.config
        overflow = len(self._obs) - cfg.l_mc
        if overflow > 0:
            # intermediate frames first, oldest first; the newest w_rt stay as the real-time buffer
            candidates = [o.obs_id for o in list(self._obs.values())[: max(0, len(self._obs) - cfg.w_rt)]]
            for obs_id in candidates:
                if overflow == 0:
                    break
                if not self._obs[obs_id].is_keyframe:
                    self._remove(obs_id)
                    overflow -= 1
            # keyframes only when the keyframe count exceeds l_k
            while overflow > 0 and self._n_keyframes > cfg.l_k:
                self._remove(next(o.obs_id for o in self._obs.values() if o.is_keyframe))
                overflow -= 1
        while self._n_keyframes > cfg.l_k:
            self._remove(next(o.obs_id for o in self._obs.values() if o.is_keyframe))

    def take_pruned(self) -> list[int]:
        """Ids pruned since the last call (and forget them)."""
        out, self.pruned = self.pruned, []
        return out

    def replace_all(self, observations: list[Observation]) -> None:
        """Replace the content (snapshot loading); no retention or pruning is applied."""
        self._obs = OrderedDict((o.obs_id, o) for o in observations)
        self._bytes = sum(o.nbytes() for o in observations)
        self._n_keyframes = sum(int(o.is_keyframe) for o in observations)
        self.pruned = []
        self.newest_pruned_time = -np.inf

    def set_pose(self, obs_id: int, pose: np.ndarray) -> None:
        """Record that an observation is now integrated with `pose`."""
        obs = self._obs[obs_id]
        obs.pose = pose.copy()
        obs.optimised_pose = pose.copy()
