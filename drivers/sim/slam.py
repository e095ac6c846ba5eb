# ruff: noqa: N803, N806 - math names (T_world_camera, R, K) follow the robotics convention
"""A model of the SLAM backend (FAST-LIO2 odometry + RTAB-Map keyframes and pose graph).

It does not look at images. It keeps the robot's true planar pose, integrates a drifting odometry from the true
motion, and publishes what a pose-graph SLAM publishes: a camera pose estimate per frame, keyframes every 0.3 m or
15°, small local corrections of the newest keyframes, odometry slips that local registration catches a few
keyframes later (correcting those keyframes by the slip, often more than 0.1 m), and loop closures that pull the
drift accumulated since an earlier keyframe back out, moving every keyframe in between at once.

Errors are planar (x, y, yaw): the estimate of a camera pose is ``lift(C) @ T_world_camera_true`` where ``C`` is
the SE(2) correction (error) of the base pose at that time.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import Pose2D, PoseGraphUpdate, SlamEstimate


@dataclass(frozen=True)
class SlamConfig:
    """Parameters of the SLAM model.

    Drift is a random walk per metre travelled (standard deviation grows with the square root of the distance):
    ``trans_sigma_per_sqrt_m`` (m/√m, along and across the motion) and ``yaw_sigma_deg_per_sqrt_m`` (°/√m), plus
    a per-run odometry scale error (``scale_sigma``) and a yaw error per radian turned (``rot_sigma_per_sqrt_rad``).
    With the defaults, one metre adds about 2 cm and 0.5° of error; after a 16 m loop the position error is
    typically 0.2 to 0.4 m (about 2 % of the distance), most of it from the yaw error.

    Odometry slips (a wheel slipping, or LiDAR-inertial odometry jumping in a featureless stretch) happen at SLAM
    ticks with probability ``slip_rate_per_m`` per metre travelled since the previous tick: the odometry jumps by
    N(0, ``slip_sigma_m``) along the motion, a third of that across it, and N(0, ``slip_sigma_deg``) in yaw. Local
    registration against the map catches the jump ``slip_detect_keyframes`` keyframes later and moves the
    keyframes made since the slip back by it (a `PoseGraphUpdate` with ``loop_closure=False``), leaving them the
    odometry drift; a loop closure before that removes the slip with the drift. With the defaults a slip happens
    every 20 m on average and half of them exceed 0.1 m, the threshold at which a memory must refresh keyframes.
    """

    trans_sigma_per_sqrt_m: float = 0.02
    yaw_sigma_deg_per_sqrt_m: float = 0.5
    rot_sigma_per_sqrt_rad: float = 0.01
    scale_sigma: float = 0.005
    keyframe_dist_m: float = 0.3
    keyframe_angle_deg: float = 15.0
    frame_jitter_m: float = 0.003
    frame_jitter_deg: float = 0.1
    local_correction_prob: float = 0.3
    local_correction_window: int = 5
    local_correction_sigma_m: float = 0.005
    local_correction_sigma_deg: float = 0.1
    loop_radius_m: float = 1.0
    loop_max_angle_deg: float = 45.0
    loop_min_keyframe_gap: int = 30
    loop_min_path_m: float = 3.0
    loop_detect_prob: float = 0.8
    loop_cooldown_keyframes: int = 10
    loop_residual_m: float = 0.01
    loop_residual_deg: float = 0.2
    slip_rate_per_m: float = 0.05
    slip_sigma_m: float = 0.15
    slip_sigma_deg: float = 1.0
    slip_detect_keyframes: int = 4
    frames_kept: int = 600


def se2_log(p: Pose2D) -> NDArray[np.float64]:
    """The SE(2) logarithm (tangent vector [vx, vy, w])."""
    w = p.theta
    if abs(w) < 1e-9:
        return np.array([p.x, p.y, 0.0])
    a = math.sin(w) / w
    b = (1 - math.cos(w)) / w
    det = a * a + b * b
    vx = (a * p.x + b * p.y) / det
    vy = (-b * p.x + a * p.y) / det
    return np.array([vx, vy, w])


def se2_exp(v: NDArray[np.float64]) -> Pose2D:
    """The SE(2) exponential of a tangent vector [vx, vy, w]."""
    vx, vy, w = float(v[0]), float(v[1]), float(v[2])
    if abs(w) < 1e-9:
        return Pose2D(vx, vy, w)
    a = math.sin(w) / w
    b = (1 - math.cos(w)) / w
    return Pose2D(a * vx - b * vy, b * vx + a * vy, w)


def lift(p: Pose2D) -> NDArray[np.float64]:
    """A planar correction as a 4x4 transform."""
    return p.as_matrix()


@dataclass
class _Keyframe:
    frame_id: int
    index: int
    true_base: Pose2D
    T_base_camera: NDArray[np.float64]
    base_correction: Pose2D  # the drift error at creation (or after the last loop closure), world frame
    path_m: float  # distance travelled at its time
    refinement: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))  # local-correction offset, base frame

    @property
    def correction(self) -> Pose2D:
        """The keyframe's error: estimate = lift(correction) @ T_world_camera_true."""
        t = self.true_base
        return self.base_correction.compose(t).compose(self.refinement).compose(t.inverse())

    def estimate(self) -> NDArray[np.float64]:
        return lift(self.correction) @ self.true_base.as_matrix() @ self.T_base_camera


@dataclass(frozen=True)
class _PendingSlip:
    """A slip that local registration has not caught yet."""

    jump: Pose2D  # the slip as an error of the estimate (world frame): estimate_after = jump ∘ estimate_before
    first_keyframe: int  # the index of the first keyframe made after it
    detect_at: int  # caught at the keyframe with this index


@dataclass
class SlamModel:
    """The SLAM model's state. Driven by the simulator; read through `drivers.sim.SimSlam`."""

    cfg: SlamConfig
    rng: np.random.Generator
    truth: Pose2D
    odom: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    path_m: float = 0.0
    keyframes: list[_Keyframe] = field(default_factory=list)
    updates: list[PoseGraphUpdate] = field(default_factory=list)
    frames: OrderedDict[int, SlamEstimate] = field(default_factory=OrderedDict)
    loop_closures: int = 0
    slips: int = 0
    slip_corrections: int = 0
    _scale: float = 1.0
    _map_from_odom: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    _last_loop_index: int = -(10**9)
    _slip_rng: np.random.Generator = field(init=False)  # spawned from `rng` in __post_init__
    _path_at_tick: float = 0.0
    _heading: tuple[float, float] = (1.0, 0.0)  # the direction of the last motion, base frame
    _slip: _PendingSlip | None = None

    def __post_init__(self) -> None:
        self._scale = 1.0 + float(self.rng.normal(0.0, self.cfg.scale_sigma))
        # Slips draw from a child generator: the odometry, jitter and loop-closure draws stay what they were
        # without slips, so a run changes only where a slip happens.
        self._slip_rng = self.rng.spawn(1)[0]
        # The map frame is the world frame: SLAM starts knowing the start pose; odometry starts at zero.
        self._map_from_odom = self.truth.compose(self.odom.inverse())

    # ------------------------------------------------------------------ motion
    def move(self, new_truth: Pose2D) -> None:
        """Advance the true pose and integrate one noisy odometry increment."""
        d = self.truth.inverse().compose(new_truth)
        ds = math.hypot(d.x, d.y)
        dth = d.theta
        cfg = self.cfg
        if ds > 0 or dth != 0:
            st = cfg.trans_sigma_per_sqrt_m * math.sqrt(ds)
            sy = math.radians(cfg.yaw_sigma_deg_per_sqrt_m) * math.sqrt(ds)
            sr = cfg.rot_sigma_per_sqrt_rad * math.sqrt(abs(dth))
            n = self.rng.standard_normal(3)
            noisy = Pose2D(
                d.x * self._scale + st * n[0],
                d.y * self._scale + st * n[1],
                dth + math.hypot(sy, sr) * n[2],
            )
            self.odom = self.odom.compose(noisy)
            if ds > 1e-9:
                self._heading = (d.x / ds, d.y / ds)
        self.truth = new_truth
        self.path_m += ds

    def base_estimate(self) -> Pose2D:
        """The current base pose in the map frame."""
        return self._map_from_odom.compose(self.odom)

    def correction(self) -> Pose2D:
        """The current error transform: estimate ∘ truth⁻¹."""
        return self.base_estimate().compose(self.truth.inverse())

    # ------------------------------------------------------------------ frames
    def observe_frame(
        self, frame_id: int, stamp: float, T_base_camera: NDArray[np.float64], slam_tick: bool
    ) -> SlamEstimate:
        """Attach an estimate to a camera frame; on SLAM ticks (5 Hz) decide keyframes, corrections, loops."""
        cfg = self.cfg
        corr = self.correction()
        n = self.rng.standard_normal(3)
        jitter = Pose2D(cfg.frame_jitter_m * n[0], cfg.frame_jitter_m * n[1], math.radians(cfg.frame_jitter_deg) * n[2])
        T_true = self.truth.as_matrix() @ T_base_camera
        is_kf = False
        if slam_tick:
            corr = self._maybe_slip(corr)
        if slam_tick and self._is_new_keyframe(T_true):
            is_kf = True
            kf = _Keyframe(frame_id, len(self.keyframes), self.truth, T_base_camera.copy(), corr, self.path_m)
            self.keyframes.append(kf)
            est = kf.estimate()  # what SLAM attached at creation; an update below may move the keyframe at once
            if not self._try_loop_closure(frame_id, stamp) and not self._maybe_catch_slip(frame_id, stamp):
                self._maybe_local_correction(frame_id, stamp)
        else:
            # the jitter is a small error of the base pose in its own frame
            est = lift(corr.compose(self.truth).compose(jitter).compose(self.truth.inverse())) @ T_true
        e = SlamEstimate(frame_id, stamp, est, is_kf)
        self.frames[frame_id] = e
        while len(self.frames) > cfg.frames_kept:
            self.frames.popitem(last=False)
        return e

    def _is_new_keyframe(self, T_true: NDArray[np.float64]) -> bool:
        if not self.keyframes:
            return True
        last = self.keyframes[-1]
        T_last = last.true_base.as_matrix() @ last.T_base_camera
        dt = float(np.linalg.norm(T_true[:3, 3] - T_last[:3, 3]))
        R = T_last[:3, :3].T @ T_true[:3, :3]
        ang = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))
        return dt >= self.cfg.keyframe_dist_m or ang >= self.cfg.keyframe_angle_deg

    def _maybe_slip(self, corr: Pose2D) -> Pose2D:
        """At a SLAM tick, perhaps let the odometry slip; returns the (new) current error."""
        cfg = self.cfg
        travelled = self.path_m - self._path_at_tick
        self._path_at_tick = self.path_m
        if travelled <= 0.0 or self._slip is not None or self._slip_rng.random() >= cfg.slip_rate_per_m * travelled:
            return corr
        along, across, yaw = self._slip_rng.standard_normal(3)
        hx, hy = self._heading
        a, c = cfg.slip_sigma_m * along, cfg.slip_sigma_m / 3.0 * across
        self.odom = self.odom.compose(Pose2D(a * hx - c * hy, a * hy + c * hx, math.radians(cfg.slip_sigma_deg) * yaw))
        new = self.correction()
        n = len(self.keyframes)
        self._slip = _PendingSlip(new.compose(corr.inverse()), n, n + cfg.slip_detect_keyframes - 1)
        self.slips += 1
        return new

    def _maybe_catch_slip(self, frame_id: int, stamp: float) -> bool:
        """Local registration catches a pending slip: the keyframes since it move back by the jump."""
        slip = self._slip
        if slip is None or self.keyframes[-1].index < slip.detect_at:
            return False
        self._slip = None
        undo = slip.jump.inverse()
        poses: dict[int, NDArray[np.float64]] = {}
        for kf in self.keyframes[slip.first_keyframe :]:
            kf.base_correction = undo.compose(kf.correction)
            kf.refinement = Pose2D(0.0, 0.0, 0.0)
            poses[kf.frame_id] = kf.estimate()
        self._map_from_odom = undo.compose(self._map_from_odom)
        self.updates.append(PoseGraphUpdate(frame_id, stamp, poses, loop_closure=False))
        self.slip_corrections += 1
        return True

    def _maybe_local_correction(self, frame_id: int, stamp: float) -> None:
        cfg = self.cfg
        if len(self.keyframes) < 2 or self.rng.random() >= cfg.local_correction_prob:
            return
        poses: dict[int, NDArray[np.float64]] = {}
        for kf in self.keyframes[-cfg.local_correction_window :]:
            n = self.rng.standard_normal(3)
            delta = Pose2D(
                cfg.local_correction_sigma_m * n[0],
                cfg.local_correction_sigma_m * n[1],
                math.radians(cfg.local_correction_sigma_deg) * n[2],
            )
            # A refinement in the keyframe's own frame. It replaces the previous one: local registration does not
            # accumulate, the keyframe's drift stays what odometry gave it.
            kf.refinement = delta
            poses[kf.frame_id] = kf.estimate()
        self.updates.append(PoseGraphUpdate(frame_id, stamp, poses, loop_closure=False))

    def _try_loop_closure(self, frame_id: int, stamp: float) -> bool:
        cfg = self.cfg
        cur = self.keyframes[-1]
        if cur.index - self._last_loop_index < cfg.loop_cooldown_keyframes:
            return False
        T_cur = cur.true_base.as_matrix() @ cur.T_base_camera
        best: _Keyframe | None = None
        best_d = cfg.loop_radius_m
        for kf in self.keyframes[: max(0, cur.index - cfg.loop_min_keyframe_gap + 1)]:
            if cur.path_m - kf.path_m < cfg.loop_min_path_m:
                continue
            d = math.hypot(kf.true_base.x - cur.true_base.x, kf.true_base.y - cur.true_base.y)
            if d >= best_d:
                continue
            T_kf = kf.true_base.as_matrix() @ kf.T_base_camera
            cosang = float(np.dot(T_kf[:3, 2], T_cur[:3, 2]))
            if cosang < math.cos(math.radians(cfg.loop_max_angle_deg)):
                continue
            best, best_d = kf, d
        if best is None or self.rng.random() >= cfg.loop_detect_prob:
            return False
        # Pose-graph optimisation, as a linear spread: the residual between the current keyframe's correction and
        # the matched one is removed in proportion to the path length since the match.
        residual = se2_log(best.correction.compose(cur.correction.inverse()))
        span = max(cur.path_m - best.path_m, 1e-6)
        poses: dict[int, NDArray[np.float64]] = {}
        for kf in self.keyframes[best.index + 1 :]:
            s = min(1.0, (kf.path_m - best.path_m) / span)
            kf.base_correction = se2_exp(s * residual).compose(kf.correction)
            kf.refinement = Pose2D(0.0, 0.0, 0.0)
            poses[kf.frame_id] = kf.estimate()
        n = self.rng.standard_normal(3)
        resid = Pose2D(
            cfg.loop_residual_m * n[0], cfg.loop_residual_m * n[1], math.radians(cfg.loop_residual_deg) * n[2]
        )
        # the residual is a small error of the base pose in its own frame
        cur.base_correction = cur.correction.compose(cur.true_base).compose(resid).compose(cur.true_base.inverse())
        cur.refinement = Pose2D(0.0, 0.0, 0.0)
        poses[cur.frame_id] = cur.estimate()
        # The current estimate follows the optimised graph: map ← odom is re-anchored at the current keyframe.
        self._map_from_odom = cur.correction.compose(self.truth).compose(self.odom.inverse())
        self._slip = None  # the loop closure removed a pending slip's error with the drift
        self.updates.append(PoseGraphUpdate(frame_id, stamp, poses, loop_closure=True))
        self._last_loop_index = cur.index
        self.loop_closures += 1
        return True

    def drain_updates(self) -> list[PoseGraphUpdate]:
        """The updates published since the last call."""
        out, self.updates = self.updates, []
        return out

    def keyframe_poses(self) -> dict[int, NDArray[np.float64]]:
        """Current optimised camera-to-map poses of every keyframe."""
        return {kf.frame_id: kf.estimate() for kf in self.keyframes}

    def true_camera_pose(self, frame_id: int) -> NDArray[np.float64] | None:
        """The true camera pose of a keyframe (for scoring), or None if it is no keyframe."""
        for kf in self.keyframes:
            if kf.frame_id == frame_id:
                return kf.true_base.as_matrix() @ kf.T_base_camera
        return None
