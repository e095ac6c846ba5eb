"""Perception beside the tree, in the simulator: SLAM's frames go into the memory, pose-graph updates into RMP.

On the robot, every RGB-D frame that SLAM processes (5 Hz in the paper) is integrated into the memory with its
estimated pose, and every pose-graph update goes to RMP. In the simulator this runs in the tick's thread,
stepped by the simulated clock, so that a seeded run is reproducible. The simulated perception models read
the rendered frame's instance ids (simulated perception's ground truth) through `RenderedFrames`, which keeps
only the frames whose image the memory still stores.
"""

from __future__ import annotations

from drivers.interfaces import RGBDFrame, SlamEstimate
from drivers.sim.recording import ReplayWriter
from drivers.sim.simulator import Simulator
from memory.localizer.interfaces import ImageEncoder, ImageView
from memory.localizer.sim_models import RenderedFrames
from memory.spatial_memory import SpatialMemory


def is_slam_frame(sim: Simulator, frame: RGBDFrame) -> bool:
    """Whether SLAM processes this camera frame (only those get estimates and can be keyframes)."""
    return frame.frame_id % sim.cfg.slam_every_n_frames == 0


def integrate_frame(
    sim: Simulator, memory: SpatialMemory, encoder: ImageEncoder, frames: RenderedFrames, frame: RGBDFrame
) -> SlamEstimate:
    """Add one SLAM frame to the memory with SLAM's pose and the encoder's patch features.

    Returns:
        SLAM's estimate for the frame.
    """
    estimate = sim.robot.slam.estimate(frame.frame_id)
    frames.add(frame.frame_id, sim.ground_truth.instance_ids(frame.frame_id))
    view = ImageView(frame.frame_id, frame.color, frame.depth, frame.K, estimate.T_map_camera)
    memory.add_frame(
        frame.color,
        frame.depth,
        frame.K,
        estimate.T_map_camera,
        frame.stamp,
        encoder.encode_patches(view),
        is_keyframe=estimate.is_keyframe,
        obs_id=frame.frame_id,
    )
    # The simulated models only need the frames whose image the memory still stores.
    stored = {o.obs_id for o in memory.observations if o.color_jpeg is not None}
    frames.forget([i for i in frames.ids() if i not in stored])
    return estimate


class SimPerception:
    """Feeds a memory from a simulator: call :meth:`update` after every simulator step.

    Args:
        sim: the simulator.
        memory: the memory to feed.
        encoder: the image encoder (the simulated one reads `frames`).
        frames: the rendered-frame store shared with the simulated models.
        recorder: writes every integrated frame and pose-graph update in the replay layout (None: nothing).
    """

    def __init__(
        self,
        sim: Simulator,
        memory: SpatialMemory,
        encoder: ImageEncoder,
        frames: RenderedFrames,
        recorder: ReplayWriter | None = None,
    ) -> None:
        self.sim = sim
        self.memory = memory
        self.encoder = encoder
        self.frames = frames
        self.recorder = recorder
        self.last_frame_id: int | None = None
        self.integrated = 0

    def update(self) -> int | None:
        """Apply new pose-graph updates, and integrate the newest frame if SLAM processed it and it is new.

        Returns:
            the id of the frame integrated, or None.
        """
        updates = self.sim.robot.slam.poll_updates()
        for update in updates:
            self.memory.apply_pose_graph_update(update.poses)
        if self.recorder is not None and updates:
            self.recorder.add_updates(updates)
        # The frame is rendered only when it will be integrated: two camera frames in three are not SLAM's.
        newest = self.sim.latest_frame_id()
        if newest is None or newest == self.last_frame_id or newest % self.sim.cfg.slam_every_n_frames:
            if newest is None:
                self.sim.robot.camera.latest_frame()  # raises the camera's own SensorDropout, as before
            return None
        frame = self.sim.robot.camera.latest_frame()
        estimate = integrate_frame(self.sim, self.memory, self.encoder, self.frames, frame)
        if self.recorder is not None:  # the run as a replayable RGB-D log: what the memory was given
            self.recorder.add_frame(frame, estimate)
        self.last_frame_id = frame.frame_id
        self.integrated += 1
        return frame.frame_id
