# ruff: noqa: N806 - math names (T_map_base) follow the robotics convention
"""``dream-bt sim-node``: the simulator as a ROS 2 node, on the topics of the robot's drivers (docs/ros2.md).

It steps the simulator on the wall clock (``--rate`` times real time) and publishes what the robot's drivers
publish, with the names, types and QoS of ``drivers/ros2/topics.yaml`` (or ``--topics FILE``):

* the base's odometry (``nav_msgs/Odometry``, ``odom`` -> ``base_link``) and the SLAM odometry (the same drifting
  odometry, as RTAB-Map re-publishes FAST-LIO2's), every control tick (20 Hz);
* the joint states of the arm and the gripper's ``drive_joint`` (``sensor_msgs/JointState``), every tick;
* the wrist camera's SLAM frames (every ``slam_every_n_frames``-th frame: 5 Hz), colour ``rgb8``, aligned depth
  ``16UC1`` (millimetres, as realsense2_camera) and ``sensor_msgs/CameraInfo``;
* the SLAM graph path (``nav_msgs/Path``, the keyframes' optimised base poses in the map frame, stamped with their
  frames' stamps), whenever a keyframe is added or the graph moves;
* ``/clock`` (``rosgraph_msgs/Clock``), for an executive with ``use_sim_time: true``;
* the perception sidecar (``sim_perception`` in the topics file): each published frame's instance-id image
  (``mono16``, stamped as the colour image) and, latched, the instance table (``std_msgs/String``, JSON). That is
  what the simulated perception models read (docs/localizer.md); a real robot's segmentation node would publish
  the like. It is the one simplification: the executive never reads the simulator itself.

It obeys ``geometry_msgs/Twist`` (the base), ``trajectory_msgs/JointTrajectory`` for the arm (an empty one holds
position) and for the gripper's joint, as xarm_ros2's trajectory controllers do. Stamps are robot time plus the
wall time the node started, so that at ``--rate 1`` they read as the system clock.

Commands arrive on the node's executor thread and are queued; the main loop applies them between control ticks,
so that the simulator is only ever touched by one thread.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import CameraInfo, Image
from sensor_msgs.msg import JointState as JointStateMsg
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from drivers.interfaces import DriverError, JointTrajectory, Pose2D, Twist2D
from drivers.ros2.config import Ros2Config, Topic, load_ros2_config
from drivers.ros2.gripper import joint_to_width, width_to_joint
from drivers.ros2.messages import (
    depth_to_image,
    duration_to_sec,
    intrinsics_to_camera_info,
    matrix_to_pose,
    rgb_to_image,
    sec_to_stamp,
)
from drivers.ros2.node import RosNode
from drivers.sim.simulator import Simulator

CLOCK_TOPIC = Topic("/clock")
LENIENT_START_RAD = 0.3
"""A trajectory whose first point (at time 0) is this close to the arm is reached from where the arm is first, as
a ros2_control joint trajectory controller interpolates from its current state."""


def odometry_msg(pose: Pose2D, twist: Twist2D, stamp: float, frame_id: str, child: str) -> Odometry:
    """A planar pose and velocity as ``nav_msgs/Odometry``."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = sec_to_stamp(stamp), frame_id, child
    msg.pose.pose = matrix_to_pose(pose.as_matrix())
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(twist.vx), float(twist.vy)
    msg.twist.twist.angular.z = float(twist.wz)
    return msg


def trajectory_from_msg(msg: JointTrajectoryMsg, names: tuple[str, ...]) -> JointTrajectory:
    """A ``trajectory_msgs/JointTrajectory`` in the order of `names` (velocities only when every point has them).

    Raises:
        ValueError: a joint of `names` missing from the message, or times that do not increase.
    """
    index = {n: i for i, n in enumerate(msg.joint_names)}
    missing = [n for n in names if n not in index]
    if missing:
        raise ValueError(f"trajectory without {', '.join(missing)}")
    cols = [index[n] for n in names]
    times = np.array([duration_to_sec(p.time_from_start) for p in msg.points], dtype=float)
    positions = np.array([[p.positions[c] for c in cols] for p in msg.points], dtype=float)
    have_velocities = all(len(p.velocities) == len(msg.joint_names) for p in msg.points)
    velocities = np.array([[p.velocities[c] for c in cols] for p in msg.points]) if have_velocities else None
    return JointTrajectory(times, positions, velocities)


class SimNode:
    """The simulator behind the robot's topics.

    Args:
        sim: the simulator (this object's thread is the only one that touches it).
        node: the node to publish and subscribe on.
        cfg: the topics (the robot's names, or a test's prefixed copy).
        rate: robot seconds per wall second.
    """

    def __init__(self, sim: Simulator, node: RosNode, cfg: Ros2Config, rate: float = 1.0) -> None:
        if rate <= 0:
            raise ValueError(f"the realtime factor must be positive, not {rate}")
        self.sim, self.node, self.cfg, self.rate = sim, node, cfg, rate
        self.epoch = time.time()
        self._lock = threading.Lock()
        self._commands: list[Callable[[], None]] = []
        self._stop = threading.Event()
        self._last_frame: int | None = None
        self._keyframes = 0
        self._stamps: dict[int, float] = {}  # keyframe frame id -> its frame's robot time
        self._supports = {name: sim.ground_truth.object_support(name) for name in sim.ground_truth.object_names()}
        self.published_frames = 0
        self.rejected: list[str] = []
        """Commands the simulated controllers refused, in words (also logged)."""
        n = node.publisher
        self._odom = n(cfg.base.odom, Odometry)
        self._slam_pose = n(cfg.slam.pose, Odometry)
        self._path = n(cfg.slam.path, PathMsg)
        self._joints = n(cfg.arm.joint_states, JointStateMsg)
        self._gripper_joints = (
            n(cfg.gripper.joint_states, JointStateMsg) if cfg.gripper.joint_states != cfg.arm.joint_states else None
        )
        self._color = n(cfg.camera.color, Image)
        self._depth = n(cfg.camera.depth, Image)
        self._info = n(cfg.camera.info, CameraInfo)
        self._instances = n(cfg.sim_perception.instance_ids, Image)
        self._labels = n(cfg.sim_perception.labels, String)
        self._clock = n(CLOCK_TOPIC, ClockMsg)
        node.subscribe(cfg.base.cmd_vel, Twist, self._on_twist, "sim", "base velocity command")
        node.subscribe(cfg.arm.trajectory, JointTrajectoryMsg, self._on_arm, "sim", "arm trajectory")
        node.subscribe(cfg.gripper.trajectory, JointTrajectoryMsg, self._on_gripper, "sim", "gripper trajectory")
        self._publish_labels()

    # ------------------------------------------------------------------------------------------- commands
    def _queue(self, fn: Callable[[], None]) -> None:
        with self._lock:
            self._commands.append(fn)

    def _on_twist(self, msg: Twist) -> None:
        vx, vy, wz = float(msg.linear.x), float(msg.linear.y), float(msg.angular.z)
        self._queue(lambda: self._guard("base", lambda: self.sim.robot.base.set_velocity(vx, vy, wz)))

    def _on_arm(self, msg: JointTrajectoryMsg) -> None:
        if not msg.points:
            self._queue(self.sim.robot.arm.stop)
            return
        try:
            traj = trajectory_from_msg(msg, self.sim.joint_names)
        except ValueError as exc:
            self._reject("arm", str(exc))
            return
        self._queue(lambda: self._guard("arm", lambda: self._start_arm(traj)))

    def _start_arm(self, traj: JointTrajectory) -> None:
        q = self.sim.arm_state().positions
        gap = np.abs(traj.positions[0] - q)
        tolerance = self.sim.cfg.trajectory_start_tol_rad
        if traj.times[0] == 0 and tolerance < float(np.max(gap)) <= LENIENT_START_RAD:
            # The arm moved on while the message travelled: as a joint trajectory controller, reach the first
            # point from the current state first (within the velocity limits), then follow the trajectory.
            vlim = np.asarray(self.sim.model.velocity_limits, dtype=float)
            lead = float(np.max(gap / vlim)) * 1.5 + 0.05
            traj = JointTrajectory(traj.times + lead, traj.positions, traj.velocities)
        self.sim.robot.arm.execute(traj)

    def _on_gripper(self, msg: JointTrajectoryMsg) -> None:
        g = self.cfg.gripper
        if not msg.points:
            self._queue(self.sim.robot.gripper.stop)
            return
        if g.joint_name not in msg.joint_names:
            self._reject("gripper", f"trajectory without {g.joint_name}")
            return
        position = float(msg.points[-1].positions[list(msg.joint_names).index(g.joint_name)])
        lo, hi = self.sim.gripper_range
        width = min(hi, max(lo, joint_to_width(position, g.closed_position)))
        self._queue(lambda: self._guard("gripper", lambda: self.sim.robot.gripper.move_to(width)))

    def _guard(self, device: str, fn: Callable[[], None]) -> None:
        try:
            fn()
        except (DriverError, ValueError) as exc:
            self._reject(device, f"{type(exc).__name__}: {exc}")

    def _reject(self, device: str, why: str) -> None:
        self.rejected.append(f"{device}: {why}")
        self.node.node.get_logger().warning(f"{device} command refused: {why}")

    # ------------------------------------------------------------------------------------------ publishing
    def stamp(self, robot_time: float) -> float:
        """A message stamp for a robot time (the wall time the node started, plus robot time)."""
        return self.epoch + robot_time

    def _publish_labels(self) -> None:
        instances = {str(i): {"name": inst.name, "kind": inst.kind} for i, inst in self.sim.world.instances.items()}
        self._labels.publish(String(data=json.dumps({"scene": self.sim.scene.name, "instances": instances})))

    def publish_state(self) -> None:
        """The odometry, SLAM odometry, joint states and clock at the simulator's time now."""
        sim, f = self.sim, self.cfg.frames
        t = self.stamp(sim.time)
        odom = odometry_msg(sim.robot.base.odometry(), sim.robot.base.velocity(), t, f.odom, f.base)
        self._odom.publish(odom)
        self._slam_pose.publish(odom)
        state = sim.arm_state()
        msg = JointStateMsg(name=list(state.names), position=[float(v) for v in state.positions])
        msg.velocity = [float(v) for v in state.velocities]
        msg.header.stamp = sec_to_stamp(t)
        g = self.cfg.gripper
        drive = width_to_joint(sim.gripper_width(), g.closed_position)
        if self._gripper_joints is None:
            msg.name.append(g.joint_name)
            msg.position.append(drive)
            msg.velocity.append(0.0)
            self._joints.publish(msg)
        else:
            self._joints.publish(msg)
            gmsg = JointStateMsg(name=[g.joint_name], position=[drive], velocity=[0.0])
            gmsg.header.stamp = msg.header.stamp
            self._gripper_joints.publish(gmsg)
        self._clock.publish(ClockMsg(clock=sec_to_stamp(t)))

    def publish_frame(self) -> bool:
        """The newest camera frame, if it is a new SLAM frame: colour, depth, camera info and its instance ids."""
        sim = self.sim
        fid = sim.latest_frame_id()
        if fid is None or fid == self._last_frame or fid % sim.cfg.slam_every_n_frames:
            return False
        frame = sim.robot.camera.latest_frame()
        self._last_frame = frame.frame_id
        t, optical = self.stamp(frame.stamp), self.cfg.frames.camera
        self._info.publish(intrinsics_to_camera_info(frame.intrinsics, t, optical))
        instance = np.asarray(sim.ground_truth.instance_ids(frame.frame_id))
        ids = Image(height=instance.shape[0], width=instance.shape[1], encoding="mono16", step=instance.shape[1] * 2)
        ids.header.stamp, ids.header.frame_id = sec_to_stamp(t), optical
        ids.data = np.ascontiguousarray(instance.astype("<u2")).tobytes()
        self._instances.publish(ids)  # before the colour, so that the executive has it when the frame is made
        self._depth.publish(depth_to_image(frame.depth, t, optical, "16UC1"))
        self._color.publish(rgb_to_image(frame.color, t, optical))
        self.published_frames += 1
        return True

    def publish_graph(self, force: bool = False) -> bool:
        """The SLAM graph path, when a keyframe was added or the graph moved since the last one."""
        slam = self.sim.slam
        moved = bool(slam.drain_updates())
        for kf in slam.keyframes[self._keyframes :]:
            estimate = slam.frames.get(kf.frame_id)
            self._stamps[kf.frame_id] = estimate.stamp if estimate is not None else self.sim.time
        added = len(slam.keyframes) > self._keyframes
        self._keyframes = len(slam.keyframes)
        if not (added or moved or force) or not slam.keyframes:
            return False
        msg = PathMsg()
        msg.header.stamp, msg.header.frame_id = sec_to_stamp(self.stamp(self.sim.time)), self.cfg.frames.map
        for kf in slam.keyframes:
            T_map_base = kf.estimate() @ np.linalg.inv(kf.T_base_camera)
            ps = PoseStamped()
            ps.header.stamp = sec_to_stamp(self.stamp(self._stamps[kf.frame_id]))
            ps.header.frame_id = msg.header.frame_id
            ps.pose = matrix_to_pose(T_map_base)
            msg.poses.append(ps)
        self._path.publish(msg)
        return True

    def moved_objects(self) -> list[str]:
        """Where the objects that changed support since the start rest now, in words (the simulator's truth, for
        scoring a run: "orange: counter_1 -> green bowl"); the executive never sees it."""
        gt = self.sim.ground_truth
        now = {name: gt.object_support(name) for name in gt.object_names()}
        return [f"{n}: {self._supports.get(n, '?')} -> {s}" for n, s in now.items() if s != self._supports.get(n)]

    # ------------------------------------------------------------------------------------------------ loop
    def request_stop(self) -> None:
        """End :meth:`run` (from a signal handler or another thread)."""
        self._stop.set()

    def run(self, duration_s: float | None = None) -> None:
        """Step and publish until :meth:`request_stop` (or `duration_s` wall seconds)."""
        dt = 1.0 / self.sim.cfg.control_hz
        started = time.monotonic()
        robot_start = self.sim.time
        self.publish_state()
        last_path = started
        while not self._stop.is_set():
            now = time.monotonic()
            if duration_s is not None and now - started >= duration_s:
                break
            with self._lock:
                commands, self._commands = self._commands, []
            for command in commands:
                command()
            target = robot_start + (now - started) * self.rate
            stepped = False
            while self.sim.time + dt <= target + 1e-9:
                self.sim.step(dt)
                stepped = True
            if stepped:
                self.publish_state()
                self.publish_frame()
                if self.publish_graph(force=now - last_path > 1.0):
                    last_path = now
            wake = started + (self.sim.time + dt - robot_start) / self.rate
            self._stop.wait(max(0.0, min(0.05, wake - time.monotonic())))


# --------------------------------------------------------------------------------------------------------------
# The command
# --------------------------------------------------------------------------------------------------------------


def add_sim_node_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``dream-bt sim-node``."""
    p.add_argument("--scene", default="S1", help="the scene: S1..S4 or a scene file (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="the simulator's seed")
    p.add_argument("--topics", type=Path, metavar="FILE", help="the ROS 2 topics file (default: the shipped one)")
    p.add_argument("--rate", type=float, default=1.0, help="robot seconds per wall second (default: 1.0)")
    p.add_argument("--camera", default="320x240", metavar="WxH", help="the wrist camera's resolution (320x240)")
    p.add_argument(
        "--relocate", metavar="OBJECT", help="the object the simulated human moves after the robot first saw it"
    )
    p.add_argument("--relocations", type=int, default=0, metavar="N", help="how often it moves it (default: 0)")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S wall seconds (default: until Ctrl-C)")


def run_sim_node(args: argparse.Namespace) -> int:
    """``dream-bt sim-node``: publish the simulator until Ctrl-C or SIGTERM (exit 0), or bad input (exit 2)."""
    from dream_bt.userfile import UserFileError
    from drivers.sim.human import relocating
    from drivers.sim.scene import load_scene
    from drivers.sim.simulator import make_sim

    try:
        cfg = load_ros2_config(args.topics)
        width, height = (int(v) for v in str(args.camera).lower().split("x"))
        scene = load_scene(args.scene)
        human, note = relocating(scene, args.relocate or "", args.relocations if args.relocate else 0)
        if note:
            print(f"warning: {note}", file=sys.stderr)
        sim = make_sim(scene, seed=args.seed, width=width, height=height, human=human)
        if args.rate <= 0:
            raise ValueError(f"--rate must be positive, not {args.rate}")
    except UserFileError as exc:
        print(exc, file=sys.stderr)
        return 2
    except ValueError as exc:
        print(f"dream-bt sim-node: {exc}", file=sys.stderr)
        return 2
    node = RosNode.start("dream_bt_sim")
    sim_node = SimNode(sim, node, cfg, args.rate)
    handler: Any = lambda *_: sim_node.request_stop()  # noqa: E731 - a signal handler
    signal.signal(signal.SIGTERM, handler)
    print(
        f"dream-bt sim-node: {scene.name} (seed {args.seed}) on {cfg.base.odom.name}, {cfg.camera.color.name}, ... "
        f"at {args.rate:g}x real time; Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    try:
        sim_node.run(args.duration)
    except KeyboardInterrupt:
        pass
    finally:
        node.close()
    moved = "; ".join(sim_node.moved_objects()) or "nothing"
    happened = sim.ground_truth.events()
    collisions = sum(e.kind.endswith("collision") for e in happened)
    events = "; ".join(f"{e.time:.1f} s {e.kind}: {e.detail}" for e in happened if not e.kind.endswith("collision"))
    events = f"{events or 'none'}; {collisions} collision(s)"
    print(
        f"dream-bt sim-node: stopped at robot time {sim.time:.1f} s after {sim_node.published_frames} frames; "
        f"moved (the simulator's truth, for scoring): {moved}; events: {events}",
        file=sys.stderr,
    )
    return 0
