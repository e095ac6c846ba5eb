"""Scripted tours of the simulator's scenes, recorded into a memory (the paper's log-and-replay trajectories).

The paper teleoperated the robot through each scene and replayed the recorded RGB-D and pose stream into the
memory. Here a script stands in for the operator: it plans on the scene's floor plan (the operator sees the room),
visits one viewpoint per piece of furniture that holds objects, faces it, tilts the wrist camera towards the
objects and pans the base, and drives between viewpoints on a grid path. Steering uses the true base pose (as the
operator's eyes would); the frames go into the memory with SLAM's estimated poses, keyframe flags and pose-graph
updates, exactly as on the robot.

Opt-in for the memory benchmark: a return pass (the viewpoints again in reverse order, then the start: SLAM
closes loops on the places seen before, and the memory sees again where things were), and the scene's human, who
relocates its target after the robot saw it (`TourConfig.relocations`). For each move the record keeps how many
memory voxels stood at the old place (from the simulator's truth, for scoring) when it happened and at the end.

Simplifications: paths keep 0.46 m of clearance (the base's circumscribed radius), so that the base may turn
anywhere; passages narrower than 0.92 m (S3's tight spots, S4's doors) are not driven through, and what lies
behind them is seen only from afar or not at all. Without `relocations` the human never moves anything.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from drivers.interfaces import CollisionStop, JointTrajectory
from drivers.sim.human import Relocation
from drivers.sim.recording import ReplayWriter
from drivers.sim.scene import HumanSpec, Scene, load_scene
from drivers.sim.simulator import Simulator, make_sim
from drivers.sim.slam import SlamConfig
from memory.config import MemoryConfig
from memory.localizer.interfaces import ImageEncoder
from memory.localizer.sim_models import RenderedFrames, normalise_label
from memory.spatial_memory import RmpReport, SpatialMemory
from skills.bench.floorplan import FloorPlan, Viewpoint, order_viewpoints, plan_viewpoints
from skills.perception import integrate_frame, is_slam_frame

# wrist pitch (joint 5, rad) → camera pitch below the horizon (deg), from the robot model at LOOK_AHEAD
_PITCH_TABLE = ((0.3, -6.3), (0.5, 5.2), (0.7, 16.7), (0.9, 28.1), (1.11, 40.2))


@dataclass(frozen=True)
class TourConfig:
    """How a scripted tour drives and records.

    Attributes:
        width, height: camera resolution (the D435i intrinsics scaled).
        cell_m: grid cell of the path planner.
        clearance_m: distance kept from every obstacle footprint.
        standoff_m: preferred distance from a viewpoint to the objects it looks at.
        pan_deg: the base pans ±this at each viewpoint.
        pan_speed: base turn rate while panning (rad/s).
        record_hz: frames recorded per second at viewpoints (5 Hz: SLAM's rate in the paper).
        travel_record_s: one frame every this many seconds while driving between viewpoints.
        speed: driving speed (m/s).
        max_viewpoints: visit at most this many viewpoints (None: all).
        slam_drift: scale of the SLAM model's odometry drift and of its odometry slips (1.0: the simulator's
            default, about 2 % of the distance; the default 0.1 stands for the paper's converged LiDAR-inertial
            SLAM in a lab).
        return_pass: after the last viewpoint, visit the viewpoints again in reverse order and end at the start,
            facing as at the beginning (revisits: loop closures, and removal where something moved).
        relocations: how many times the scene's human relocates its target (the scene's `human` block: its
            target, delay and surfaces, in `after_seen` mode); 0: nobody moves anything.
    """

    width: int = 320
    height: int = 240
    cell_m: float = 0.1
    clearance_m: float = 0.46
    standoff_m: float = 1.1
    pan_deg: float = 30.0
    pan_speed: float = 0.6
    record_hz: float = 5.0
    travel_record_s: float = 2.0
    speed: float = 0.6
    max_viewpoints: int | None = None
    slam_drift: float = 0.1
    return_pass: bool = False
    relocations: int = 0


@dataclass
class RelocationCheck:
    """One move of the human and the memory's voxels at the old place (truth for scoring).

    Attributes:
        relocation: the move (true positions).
        voxels_before: memory voxels at the old place when the move happened (the object as the memory saw it).
        voxels_after: memory voxels there at the end of the tour (stale ones that removal did not clear).
        voxels_new_place: memory voxels at the new place at the end of the tour.
    """

    relocation: Relocation
    voxels_before: int
    voxels_after: int = 0
    voxels_new_place: int = 0


def voxels_at(
    memory: SpatialMemory,
    true_poses: Mapping[int, np.ndarray],
    centre: Sequence[float],
    extents: Sequence[float],
    margin: float,
) -> int:
    """Memory voxels where an object stands or stood (true place): above its support, within `margin` of it.

    A voxel lies where SLAM put it. To compare it with the truth, it is carried into the true world frame through
    the pose error of the last frame that saw it (true pose ∘ integration pose⁻¹), as the localizer benchmark's
    scoring does; voxels of frames without a true pose stay where they are. The box spans the object's height,
    from 2 cm above its support's top (the support's own surface voxels stay out) to one voxel above the object,
    and its horizontal half extent plus `margin`.

    Args:
        memory: the memory.
        true_poses: frame id (observation id) → true camera pose, for scoring.
        centre: the object's true centre (x, y, z).
        extents: its true extents (x, y, z), upright.
        margin: horizontal slack in metres (the voxel grid and the depth noise).
    """
    if len(memory.voxels) == 0:
        return 0
    x, y, z = (float(v) for v in centre)
    pos = memory.voxels.positions()
    near = np.flatnonzero((np.hypot(pos[:, 0] - x, pos[:, 1] - y) < 1.0) & (np.abs(pos[:, 2] - z) < 0.5))
    if near.size == 0:
        return 0
    pos, images = pos[near].astype(np.float64), memory.voxels.image_ids()[near]  # both in key order
    for image in np.unique(images).tolist():
        obs = memory.observations.get(int(image))
        if obs is None or int(image) not in true_poses:
            continue
        error = true_poses[int(image)] @ np.linalg.inv(obs.pose)
        rows = images == image
        pos[rows] = pos[rows] @ error[:3, :3].T + error[:3, 3]
    half_h = float(extents[2]) / 2.0
    radius = max(float(extents[0]), float(extents[1])) / 2.0 + margin
    bottom, top = z - half_h + 0.02, z + half_h + memory.config.voxel_size
    inside = (np.hypot(pos[:, 0] - x, pos[:, 1] - y) <= radius) & (pos[:, 2] >= bottom) & (pos[:, 2] <= top)
    return int(np.count_nonzero(inside))


OLD_PLACE_MARGIN_M = 0.05
"""Horizontal slack of the old-place check: one voxel (the voxels are carried into the true frame first)."""


@dataclass
class TourRecord:
    """A recorded tour: the memory, the rendered frames for the simulated models, and the truth for scoring.

    Attributes:
        scene: the scene name.
        sim: the simulator (its ground truth is for scoring only).
        memory: the memory built from the recorded frames with SLAM poses.
        frames: instance-id images of the recorded frames (for the simulated models).
        true_poses: frame id → true camera pose (scoring only).
        viewpoints: the viewpoints visited.
        n_frames: frames recorded.
        seen_pixels: object name → pixels it covered over all recorded frames (what the tour showed).
        collisions: base collisions during the tour.
        relocations: the human's moves, with the memory's voxels at the old place (scoring).
        rmp: what each pose-graph update did to the tour's memory, in order.
    """

    scene: str
    sim: Simulator
    memory: SpatialMemory
    frames: RenderedFrames
    true_poses: dict[int, np.ndarray] = field(default_factory=dict)
    viewpoints: list[Viewpoint] = field(default_factory=list)
    n_frames: int = 0
    seen_pixels: dict[str, int] = field(default_factory=dict)
    collisions: int = 0
    relocations: list[RelocationCheck] = field(default_factory=list)
    rmp: list[RmpReport] = field(default_factory=list)

    def check_relocations(self) -> None:
        """Count the memory's voxels at the old and new place of every move (at the end of the tour)."""
        for check in self.relocations:
            move = check.relocation
            extents = self.sim.scene.object(move.name).extents
            check.voxels_after = voxels_at(self.memory, self.true_poses, move.from_xyz, extents, OLD_PLACE_MARGIN_M)
            check.voxels_new_place = voxels_at(self.memory, self.true_poses, move.to_xyz, extents, OLD_PLACE_MARGIN_M)


def instance_labels(sim: Simulator) -> dict[int, str]:
    """Instance id → label as a detector vocabulary would name it ("table_2" → "table", "wall_3" → "wall")."""
    return {i: normalise_label(name) for i, name in sim.ground_truth.instances().items()}


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _pitch_for(down_deg: float) -> float:
    js = [j for j, _ in _PITCH_TABLE]
    ds = [d for _, d in _PITCH_TABLE]
    return float(np.interp(down_deg, ds, js))


class TourDriver:
    """Drives a simulator along a tour and records frames into a memory."""

    def __init__(
        self, record: TourRecord, encoder: ImageEncoder, cfg: TourConfig, writer: ReplayWriter | None = None
    ) -> None:
        self.r = record
        self.writer = writer
        self.sim = record.sim
        self.encoder = encoder
        self.cfg = cfg
        self._last_travel_record = -1e9
        self._labels = record.frames.labels

    # ------------------------------------------------------------ recording
    def record(self) -> None:
        """Store the newest SLAM frame with SLAM's pose and apply the pose-graph updates published so far.

        The memory takes the frames SLAM processes (every third camera frame, 5 Hz), as on the robot: only those
        can be keyframes, whose images the memory keeps. If the newest frame is not one, time runs on to the next.
        """
        sim, r = self.sim, self.r
        self._note_relocations()
        slam = sim.robot.slam
        updates = slam.poll_updates()
        for upd in updates:
            r.rmp.append(r.memory.apply_pose_graph_update(upd.poses))
        if self.writer is not None:
            self.writer.add_updates(updates)
        frame = sim.robot.camera.latest_frame()
        for _ in range(8):  # the memory takes SLAM's frames (5 Hz), the only ones that can be keyframes
            if is_slam_frame(sim, frame):
                break
            sim.step(1.0 / sim.cfg.control_hz)
            frame = sim.robot.camera.latest_frame()
        if frame.frame_id in r.true_poses:
            return
        r.true_poses[frame.frame_id] = sim.ground_truth.camera_pose(frame.frame_id)
        inst = sim.ground_truth.instance_ids(frame.frame_id)
        est = integrate_frame(sim, r.memory, self.encoder, r.frames, frame)
        if self.writer is not None:
            self.writer.add_frame(frame, est, r.true_poses[frame.frame_id])
        r.n_frames += 1
        ids, counts = np.unique(inst, return_counts=True)
        for iid, n in zip(ids.tolist(), counts.tolist(), strict=True):
            label = self._labels.get(iid)
            if label is not None:
                r.seen_pixels[label] = r.seen_pixels.get(label, 0) + int(n)

    def _note_relocations(self) -> None:
        """Remember the human's new moves with the memory's voxels at the old place (it moved out of view)."""
        moves = self.sim.ground_truth.relocations()
        for move in moves[len(self.r.relocations) :]:
            extents = self.sim.scene.object(move.name).extents
            before = voxels_at(self.r.memory, self.r.true_poses, move.from_xyz, extents, OLD_PLACE_MARGIN_M)
            self.r.relocations.append(RelocationCheck(move, before))

    # ------------------------------------------------------------ motion
    def _command(self, vx: float, vy: float, wz: float) -> bool:
        """Send a velocity command; False if the base reported a contact since the last one."""
        try:
            self.sim.robot.base.set_velocity(vx, vy, wz)
        except CollisionStop:
            self.r.collisions += 1
            return False
        return True

    def _step(self, dt: float, travelling: bool) -> None:
        self.sim.step(dt)
        if travelling and self.sim.time - self._last_travel_record >= self.cfg.travel_record_s:
            self._last_travel_record = self.sim.time
            self.record()

    def drive(self, path: list[tuple[float, float]]) -> None:
        """Follow a path (pure pursuit on the true pose) without turning; back off and go on after a contact."""
        cfg = self.cfg
        gt = self.sim.ground_truth
        i = 0
        bumps = 0
        t_end = self.sim.time + 10.0 + 4.0 * len(path) * cfg.cell_m / cfg.speed
        while i < len(path) and self.sim.time < t_end and bumps < 5:
            p = gt.base_pose()
            while i < len(path) - 1 and math.hypot(path[i][0] - p.x, path[i][1] - p.y) < 0.15:
                i += 1
            gx, gy = path[i]
            dx, dy = gx - p.x, gy - p.y
            d = math.hypot(dx, dy)
            if i == len(path) - 1 and d < 0.05:
                break
            v = min(cfg.speed, 1.5 * d) if i == len(path) - 1 else cfg.speed
            c, s = math.cos(p.theta), math.sin(p.theta)
            bx, by = (c * dx + s * dy) / max(d, 1e-9), (-s * dx + c * dy) / max(d, 1e-9)
            if not self._command(v * bx, v * by, 0.0):
                bumps += 1
                self._command(-0.2 * bx, -0.2 * by, 0.0)
                self._step(0.3, travelling=False)
                i = min(i + 1, len(path) - 1)
                continue
            self._step(0.1, travelling=True)
        self.sim.robot.base.stop()

    def turn_to(self, heading: float) -> None:
        """Turn in place to a heading."""
        gt = self.sim.ground_truth
        t_end = self.sim.time + 8.0
        while self.sim.time < t_end:
            dth = _wrap(heading - gt.base_pose().theta)
            if abs(dth) < math.radians(2):
                break
            self._command(0.0, 0.0, float(np.clip(2.0 * dth, -0.8, 0.8)))
            self._step(0.1, travelling=False)
        self.sim.robot.base.stop()
        self.sim.step(0.2)

    def set_pitch(self, joint5: float) -> None:
        """Move the wrist pitch joint (the camera's tilt) and wait for it."""
        arm = self.sim.robot.arm
        q0 = arm.joint_state().positions
        q1 = q0.copy()
        q1[4] = joint5
        if abs(q1[4] - q0[4]) < 1e-3:
            return
        dur = max(0.4, abs(q1[4] - q0[4]) / 1.0)
        arm.execute(JointTrajectory(np.array([0.0, dur]), np.stack([q0, q1])))
        self.sim.step(dur + 0.1)

    def pan(self, centre: float) -> None:
        """Pan the base ±pan_deg around a heading, recording at `record_hz`."""
        cfg = self.cfg
        half = math.radians(cfg.pan_deg)
        self.turn_to(centre - half)
        self.record()
        dt = 1.0 / cfg.record_hz
        gt = self.sim.ground_truth
        t_end = self.sim.time + 2 * half / cfg.pan_speed + 3.0
        while self.sim.time < t_end:
            dth = _wrap(centre + half - gt.base_pose().theta)
            if dth < math.radians(2):
                break
            self._command(0.0, 0.0, cfg.pan_speed)
            self.sim.step(dt)
            self.record()
        self.sim.robot.base.stop()


def _tour_slam(cfg: TourConfig) -> SlamConfig:
    """The SLAM model with its drift and slips scaled by `cfg.slam_drift`."""
    base = SlamConfig()
    k = cfg.slam_drift
    return replace(
        base,
        trans_sigma_per_sqrt_m=base.trans_sigma_per_sqrt_m * k,
        yaw_sigma_deg_per_sqrt_m=base.yaw_sigma_deg_per_sqrt_m * k,
        rot_sigma_per_sqrt_rad=base.rot_sigma_per_sqrt_rad * k,
        scale_sigma=base.scale_sigma * k,
        slip_sigma_m=base.slip_sigma_m * k,
        slip_sigma_deg=base.slip_sigma_deg * k,
    )


def _tour_human(scene: Scene, relocations: int) -> HumanSpec:
    """The scene's human, moving its target `relocations` times after it was seen (nobody when 0)."""
    if relocations <= 0:
        return HumanSpec(mode="never")
    h = scene.human
    return HumanSpec(target=h.target, mode="after_seen", count=relocations, delay_s=h.delay_s, surfaces=h.surfaces)


def _visit(driver: TourDriver, plan: FloorPlan, here: tuple[int, int], vp: Viewpoint) -> tuple[int, int] | None:
    """Drive to a viewpoint, tilt the camera at its objects and pan; returns the cell reached (None: no path)."""
    sim = driver.sim
    path = plan.path(plan.nearest_free(*plan.centre(here)), plan.cell_of(vp.x, vp.y))
    if not path:
        return None
    driver.drive(path)
    p = sim.ground_truth.base_pose()
    cam_h = 0.9
    dist = max(0.3, math.hypot(vp.target[0] - p.x, vp.target[1] - p.y) - 0.3)
    driver.set_pitch(_pitch_for(math.degrees(math.atan2(cam_h - vp.target[2], dist))))
    driver.pan(math.atan2(vp.target[1] - p.y, vp.target[0] - p.x))
    return plan.cell_of(p.x, p.y)


def _return_to_start(driver: TourDriver, plan: FloorPlan, here: tuple[int, int], joint5: float) -> None:
    """Drive back to the start and look as at the beginning (where SLAM's first keyframes were made)."""
    sim = driver.sim
    path = plan.path(plan.nearest_free(*plan.centre(here)), plan.start_cell)
    if path:
        driver.drive(path)
    driver.set_pitch(joint5)
    driver.pan(sim.scene.start.theta)


def record_tour(
    scene: str,
    encoder_factory: Callable[[RenderedFrames], ImageEncoder],
    seed: int = 0,
    cfg: TourConfig | None = None,
    memory_config: MemoryConfig | None = None,
    log_dir: Path | None = None,
) -> TourRecord:
    """Drive the scripted tour of a scene and build its memory.

    Args:
        scene: "S1".."S4" or a scene path.
        encoder_factory: builds the image encoder from the rendered-frame store (the simulated encoder reads it).
        seed: the simulator's seed (SLAM drift, depth noise, the human's choices).
        cfg: tour parameters.
        memory_config: the memory's configuration (its `feature_dim` must be the encoder's).
        log_dir: also write the recorded frames, SLAM poses and pose-graph updates there, in the replay layout
            (`dream-bt replay` reads it), with the true poses beside them.

    Raises:
        SceneError: the scene file is malformed.
        ValueError: the scene's start pose collides with an obstacle.
    """
    cfg = cfg or TourConfig()
    world = load_scene(scene)
    human = _tour_human(world, cfg.relocations)
    sim = make_sim(world, seed=seed, width=cfg.width, height=cfg.height, human=human, slam=_tour_slam(cfg))
    frames = RenderedFrames(instance_labels(sim))
    encoder = encoder_factory(frames)
    mem_cfg = memory_config or MemoryConfig(feature_dim=encoder.dim)
    record = TourRecord(sim.scene.name, sim, SpatialMemory(mem_cfg), frames)
    plan = FloorPlan(sim, cfg.cell_m, cfg.clearance_m)
    vps = order_viewpoints(plan, plan_viewpoints(sim, plan, cfg.standoff_m))
    if cfg.max_viewpoints is not None:
        vps = vps[: cfg.max_viewpoints]
    writer = ReplayWriter(log_dir, write_true_poses=True) if log_dir is not None else None
    driver = TourDriver(record, encoder, cfg, writer)
    joint5 = float(sim.robot.arm.joint_state().positions[4])
    driver.record()
    here = plan.start_cell
    for vp in vps:
        reached = _visit(driver, plan, here, vp)
        if reached is not None:
            here = reached
            record.viewpoints.append(vp)
    if cfg.return_pass:
        for vp in record.viewpoints[-2::-1]:
            here = _visit(driver, plan, here, vp) or here
        _return_to_start(driver, plan, here, joint5)
        driver.record()  # the pose-graph updates of the last frames
    if writer is not None:
        writer.close()
    record.check_relocations()
    return record
