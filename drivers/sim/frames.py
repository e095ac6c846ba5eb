# ruff: noqa: N803, N806 - math names (T_world_base, T_base_camera) follow the robotics convention
"""The wrist camera's kept frames: a snapshot at capture, an image only when a frame is read.

Split out of the simulator, which decides when the camera captures and what else happens per frame (SLAM, the
human). A capture stores only what the image depends on (the base and camera poses and the objects' layout) and
whether the frame is dropped; `FrameStore.render` ray-casts it and adds depth noise from a generator seeded by the
frame id, so a run's images do not depend on when, or whether, frames are read.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import CameraIntrinsics, RGBDFrame, SensorDropout
from drivers.sim.depth_noise import DepthNoiseConfig, apply_depth_noise
from drivers.sim.render import Layout, Renderer, RenderResult
from drivers.sim.world import World

FloatArray = NDArray[np.float64]

#: The generator of one frame's depth noise, from its frame id.
DepthRng = Callable[[int], np.random.Generator]

#: How many rendered frames are cached (a frame is typically read by a few readers right after its capture).
RENDERS_KEPT = 3


class FrameConfig(Protocol):
    """The camera stream's parameters (`drivers.sim.simulator.SimConfig` satisfies it)."""

    @property
    def camera_dropout_prob(self) -> float: ...

    @property
    def stream_timeout_s(self) -> float: ...

    @property
    def frames_kept(self) -> int: ...

    @property
    def depth(self) -> DepthNoiseConfig: ...


class FrameOwner(Protocol):
    """What the frame store reads of its simulator (`drivers.sim.simulator.Simulator` satisfies it).

    Read at every use, not cached: a test may replace the simulator's configuration after building it.
    """

    @property
    def cfg(self) -> FrameConfig: ...


@dataclass
class _Capture:
    frame_id: int
    stamp: float
    T_world_base: FloatArray
    T_base_camera: FloatArray
    layout: Layout
    dropped: bool


class FrameStore:
    """The camera's newest frames, captured as snapshots and rendered on demand (cached).

    Args:
        world: the world whose objects' layout each capture snapshots.
        renderer: renders a snapshot.
        intrinsics: the camera's intrinsics (at the rendered resolution).
        owner: the simulator, for its configuration (dropout, timeout, frames kept, depth noise).
        dropout_rng: the seeded generator of the per-frame dropout draws (one per capture, in capture order).
        depth_rng: the seeded generator of a frame's depth noise.
    """

    def __init__(
        self,
        world: World,
        renderer: Renderer,
        intrinsics: CameraIntrinsics,
        owner: FrameOwner,
        dropout_rng: np.random.Generator,
        depth_rng: DepthRng,
    ) -> None:
        self._world = world
        self._renderer = renderer
        self._intrinsics = intrinsics
        self._owner = owner
        self._dropout_rng = dropout_rng
        self._depth_rng = depth_rng
        self._count = 0
        self._captures: OrderedDict[int, _Capture] = OrderedDict()
        self._rendered: OrderedDict[int, tuple[RenderResult, NDArray[np.float32]]] = OrderedDict()
        self._layout_cache: Layout | None = None
        self._specular_ids = np.array([i.id for i in world.instances.values() if i.specular], dtype=np.int32)

    @property
    def count(self) -> int:
        """How many frames were captured (the next frame's id)."""
        return self._count

    def capture(self, stamp: float, T_world_base: FloatArray, T_base_camera: FloatArray) -> int:
        """Capture a frame now: snapshot what its image depends on, and draw whether it is dropped.

        Args:
            stamp: robot time of the capture.
            T_world_base: the true base pose (4x4).
            T_base_camera: the camera optical frame in the base frame (4x4).

        Returns:
            The frame's id.
        """
        fid = self._count
        self._count += 1
        dropped = bool(self._dropout_rng.random() < self._owner.cfg.camera_dropout_prob)
        self._captures[fid] = _Capture(fid, stamp, T_world_base, T_base_camera, self._layout(), dropped)
        while len(self._captures) > self._owner.cfg.frames_kept:
            self._captures.popitem(last=False)
        return fid

    def camera_pose(self, frame_id: int) -> FloatArray | None:
        """The true camera-to-world pose of a kept frame (None: not kept)."""
        cap = self._captures.get(frame_id)
        return None if cap is None else cap.T_world_base @ cap.T_base_camera

    def render(self, frame_id: int) -> tuple[RenderResult, NDArray[np.float32]]:
        """The noiseless rendering and the noisy depth of a kept frame (cached; the arrays are read-only).

        Raises:
            SensorDropout: the frame is not kept any more.
        """
        if frame_id in self._rendered:
            return self._rendered[frame_id]
        cap = self._captures.get(frame_id)
        if cap is None:
            raise SensorDropout("camera", f"frame {frame_id} is not kept any more")
        T_wc = cap.T_world_base @ cap.T_base_camera
        r = self._renderer.render(T_wc, self._intrinsics, cap.layout)
        rng = self._depth_rng(frame_id)
        depth = apply_depth_noise(r.depth, r.instance, r.cos_view, self._specular_ids, rng, self._owner.cfg.depth)
        for a in (r.color, r.depth, r.instance, depth):
            a.setflags(write=False)  # frames are shared between readers: nobody may change them
        self._rendered[frame_id] = (r, depth)
        while len(self._rendered) > RENDERS_KEPT:
            self._rendered.popitem(last=False)
        return r, depth

    def latest_id(self, now: float) -> int | None:
        """The id of the frame `latest` would return at `now`, without rendering it (None: it would raise)."""
        for fid in reversed(self._captures):
            cap = self._captures[fid]
            if cap.dropped:
                continue
            if now - cap.stamp > self._owner.cfg.stream_timeout_s:
                return None
            return fid
        return None

    def latest(self, now: float) -> RGBDFrame:
        """The newest kept frame that was not dropped, rendered.

        Raises:
            SensorDropout: no such frame is younger than the stream timeout at `now`.
        """
        for fid in reversed(self._captures):
            cap = self._captures[fid]
            if cap.dropped:
                continue
            if now - cap.stamp > self._owner.cfg.stream_timeout_s:
                break
            r, depth = self.render(fid)
            return RGBDFrame(fid, cap.stamp, r.color, depth, self._intrinsics, cap.T_base_camera.copy())
        raise SensorDropout("camera", f"no camera frame in the last {self._owner.cfg.stream_timeout_s} s")

    def _layout(self) -> Layout:
        """The objects' poses now, shared by the captures until an object moves (the world's layout version)."""
        if self._layout_cache is None or self._layout_cache[0] != self._world.layout_version:
            self._layout_cache = (
                self._world.layout_version,
                {n: o.pose.copy() for n, o in self._world.objects.items()},
            )
        return self._layout_cache
