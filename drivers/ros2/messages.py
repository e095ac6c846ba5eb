# ruff: noqa: N803, N806 - math names (T_a_b, K) follow the robotics convention
"""Conversions between standard ROS 2 messages and numpy arrays or the ``drivers.interfaces`` data classes.

Pure functions, no node: the drivers call them in their callbacks and the tests call them directly. Image
payloads are written with ``ndarray.tobytes()`` (a few milliseconds for 640x480) and read with
``np.frombuffer`` over the message's bytes, honouring ``step`` (row padding) and ``is_bigendian``.

Depth follows the interfaces' depth policy: float32 metres, 0.0 where there is no valid return, never NaN or inf.
``16UC1`` (and ``mono16``) is millimetres with 0 for no return (realsense2_camera); ``32FC1`` is metres with NaN,
inf or a non-positive value for no return.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Pose, Twist
from nav_msgs.msg import Odometry, Path
from numpy.typing import NDArray
from sensor_msgs.msg import CameraInfo, Image
from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from drivers.interfaces import CameraIntrinsics, JointState, JointTrajectory, Pose2D, Twist2D

FloatArray = NDArray[np.float64]

COLOR_ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True)}
"""Colour encodings read: channels, and whether the channel order is BGR."""

DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")


# --------------------------------------------------------------------------------------------------------------
# Time
# --------------------------------------------------------------------------------------------------------------


def stamp_to_sec(stamp: Time) -> float:
    """A message stamp in seconds."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def sec_to_stamp(t: float) -> Time:
    """Seconds as a message stamp (rounded to the nanosecond)."""
    ns = round(t * 1e9)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def sec_to_duration(t: float) -> Duration:
    """Seconds as a ``builtin_interfaces/Duration`` (a trajectory point's ``time_from_start``)."""
    ns = round(t * 1e9)
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def duration_to_sec(d: Duration) -> float:
    """A ``builtin_interfaces/Duration`` in seconds."""
    return float(d.sec) + float(d.nanosec) * 1e-9


# --------------------------------------------------------------------------------------------------------------
# Poses
# --------------------------------------------------------------------------------------------------------------


def quaternion_to_matrix(x: float, y: float, z: float, w: float) -> FloatArray:
    """The 3x3 rotation of a quaternion (normalised first; the identity for a zero quaternion)."""
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n < 1e-12:
        return np.eye(3)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quaternion(R: FloatArray) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a 3x3 rotation, with w >= 0 (Shepperd's method)."""
    m = np.asarray(R, dtype=float)
    tr = float(np.trace(m))
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s)
    sign = -1.0 if q[3] < 0 else 1.0
    return (sign * float(q[0]), sign * float(q[1]), sign * float(q[2]), sign * float(q[3]))


def pose_to_matrix(pose: Pose) -> FloatArray:
    """A ``geometry_msgs/Pose`` as a 4x4 transform."""
    T = np.eye(4)
    o = pose.orientation
    T[:3, :3] = quaternion_to_matrix(o.x, o.y, o.z, o.w)
    T[:3, 3] = (pose.position.x, pose.position.y, pose.position.z)
    return T


def matrix_to_pose(T: FloatArray) -> Pose:
    """A 4x4 transform as a ``geometry_msgs/Pose``."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in T[:3, 3])
    o = pose.orientation
    o.x, o.y, o.z, o.w = matrix_to_quaternion(T[:3, :3])
    return pose


def interpolate_pose(T0: FloatArray, T1: FloatArray, s: float) -> FloatArray:
    """The pose a fraction `s` of the way from `T0` to `T1` (linear in translation, slerp in rotation)."""
    q0 = np.array(matrix_to_quaternion(T0[:3, :3]))
    q1 = np.array(matrix_to_quaternion(T1[:3, :3]))
    dot = float(np.dot(q0, q1))
    if dot < 0:  # the shorter way round
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
    else:
        theta = math.acos(min(1.0, dot))
        q = (math.sin((1 - s) * theta) * q0 + math.sin(s * theta) * q1) / math.sin(theta)
    T = np.eye(4)
    T[:3, :3] = quaternion_to_matrix(*(float(v) for v in q))
    T[:3, 3] = (1 - s) * T0[:3, 3] + s * T1[:3, 3]
    return T


def rotation_angle(R: FloatArray) -> float:
    """The angle of a 3x3 rotation, in radians."""
    return math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0)))


def odometry_to_pose2d(msg: Odometry) -> Pose2D:
    """The planar part of an odometry message's pose."""
    return Pose2D.from_matrix(pose_to_matrix(msg.pose.pose))


def odometry_to_twist2d(msg: Odometry) -> Twist2D:
    """An odometry message's velocity (in its child frame, the base)."""
    t = msg.twist.twist
    return Twist2D(float(t.linear.x), float(t.linear.y), float(t.angular.z))


def twist_msg(vx: float, vy: float, wz: float) -> Twist:
    """A ``geometry_msgs/Twist`` for a planar base velocity."""
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(wz)
    return msg


def path_poses(msg: Path) -> list[tuple[float, FloatArray]]:
    """The (stamp, 4x4 pose) of every pose of a ``nav_msgs/Path``, in its order."""
    return [(stamp_to_sec(p.header.stamp), pose_to_matrix(p.pose)) for p in msg.poses]


# --------------------------------------------------------------------------------------------------------------
# Images
# --------------------------------------------------------------------------------------------------------------


def _rows(msg: Image, dtype: np.dtype, channels: int) -> NDArray:
    """The image's pixels as (height, width[, channels]), dropping row padding and fixing the byte order."""
    itemsize = dtype.itemsize * channels
    if msg.step < msg.width * itemsize:
        raise ValueError(f"{msg.encoding} image: step {msg.step} is shorter than a row ({msg.width * itemsize} B)")
    buf = np.frombuffer(msg.data, np.uint8)  # array.array or bytes: both expose the buffer, no copy
    if buf.size < msg.step * msg.height:
        raise ValueError(f"{msg.encoding} image: {buf.size} bytes of data for {msg.height} rows of {msg.step} B")
    rows = buf[: msg.step * msg.height].reshape(msg.height, msg.step)[:, : msg.width * itemsize]
    wire = dtype.newbyteorder(">" if msg.is_bigendian else "<") if dtype.itemsize > 1 else dtype
    arr = np.ascontiguousarray(rows).view(wire)
    shape = (msg.height, msg.width, channels) if channels > 1 else (msg.height, msg.width)
    return arr.reshape(shape)


def image_to_rgb(msg: Image) -> NDArray[np.uint8]:
    """A colour image as uint8 (H, W, 3) RGB.

    Raises:
        ValueError: an encoding other than rgb8, bgr8, rgba8, bgra8, or a truncated image.
    """
    if msg.encoding not in COLOR_ENCODINGS:
        raise ValueError(f"colour image encoding {msg.encoding!r}; expected one of {', '.join(COLOR_ENCODINGS)}")
    channels, bgr = COLOR_ENCODINGS[msg.encoding]
    px = _rows(msg, np.dtype(np.uint8), channels)[:, :, :3]
    return np.ascontiguousarray(px[:, :, ::-1] if bgr else px)


def image_to_depth(msg: Image, max_depth_m: float = 0.0) -> NDArray[np.float32]:
    """A depth image as float32 metres, 0.0 where invalid (the interfaces' depth policy).

    Args:
        msg: a ``16UC1``/``mono16`` image in millimetres or a ``32FC1`` image in metres.
        max_depth_m: depth beyond this is invalid too (0 keeps every finite positive value).

    Raises:
        ValueError: another encoding, or a truncated image.
    """
    if msg.encoding in ("16UC1", "mono16"):
        depth = _rows(msg, np.dtype(np.uint16), 1).astype(np.float32) * np.float32(0.001)
    elif msg.encoding == "32FC1":
        depth = _rows(msg, np.dtype(np.float32), 1).astype(np.float32, copy=True)
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
    else:
        raise ValueError(f"depth image encoding {msg.encoding!r}; expected one of {', '.join(DEPTH_ENCODINGS)}")
    if max_depth_m > 0:
        depth[depth > max_depth_m] = 0.0
    return depth


def rgb_to_image(rgb: NDArray[np.uint8], stamp: float, frame_id: str) -> Image:
    """A uint8 (H, W, 3) RGB array as an ``rgb8`` image."""
    arr = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w = arr.shape[:2]
    msg = Image(height=h, width=w, encoding="rgb8", is_bigendian=0, step=w * 3)
    msg.header.stamp, msg.header.frame_id = sec_to_stamp(stamp), frame_id
    msg.data = arr.tobytes()
    return msg


def depth_to_image(depth: NDArray[np.float32], stamp: float, frame_id: str, encoding: str = "16UC1") -> Image:
    """Float metres (0 where invalid) as a ``16UC1`` image in millimetres or a ``32FC1`` image in metres."""
    d = np.asarray(depth, dtype=np.float32)
    if encoding == "16UC1":
        arr: NDArray = np.clip(np.round(np.nan_to_num(d, nan=0.0, posinf=0.0) * 1000.0), 0, 65535).astype("<u2")
    elif encoding == "32FC1":
        arr = d.astype("<f4")
    else:
        raise ValueError(f"depth image encoding {encoding!r}; expected 16UC1 or 32FC1")
    h, w = arr.shape
    msg = Image(height=h, width=w, encoding=encoding, is_bigendian=0, step=w * arr.dtype.itemsize)
    msg.header.stamp, msg.header.frame_id = sec_to_stamp(stamp), frame_id
    msg.data = np.ascontiguousarray(arr).tobytes()
    return msg


def camera_info_to_intrinsics(msg: CameraInfo) -> CameraIntrinsics:
    """The pinhole part of a ``sensor_msgs/CameraInfo`` (its ``k`` matrix; distortion is not applied).

    Raises:
        ValueError: a zero size or focal length (an uncalibrated camera).
    """
    k = [float(v) for v in msg.k]
    if msg.width <= 0 or msg.height <= 0 or k[0] <= 0 or k[4] <= 0:
        raise ValueError(f"camera info of {msg.width}x{msg.height} with fx={k[0]}, fy={k[4]}: not calibrated")
    return CameraIntrinsics(int(msg.width), int(msg.height), k[0], k[4], k[2], k[5])


def intrinsics_to_camera_info(intr: CameraIntrinsics, stamp: float, frame_id: str) -> CameraInfo:
    """Intrinsics as a ``sensor_msgs/CameraInfo`` (plumb bob, no distortion)."""
    msg = CameraInfo(width=intr.width, height=intr.height, distortion_model="plumb_bob")
    msg.header.stamp, msg.header.frame_id = sec_to_stamp(stamp), frame_id
    msg.d = [0.0] * 5
    msg.k = [intr.fx, 0.0, intr.cx, 0.0, intr.fy, intr.cy, 0.0, 0.0, 1.0]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.p = [intr.fx, 0.0, intr.cx, 0.0, 0.0, intr.fy, intr.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


# --------------------------------------------------------------------------------------------------------------
# Joints
# --------------------------------------------------------------------------------------------------------------


def joint_state_from_msg(msg: JointStateMsg, names: Sequence[str]) -> JointState:
    """A joint state in the order of `names` (a message may list more joints, in any order).

    Raises:
        ValueError: a joint of `names` is missing from the message.
    """
    index = {n: i for i, n in enumerate(msg.name)}
    missing = [n for n in names if n not in index]
    if missing:
        raise ValueError(f"joint state without {', '.join(missing)} (it has {', '.join(msg.name) or 'no joints'})")
    idx = [index[n] for n in names]
    pos = np.array([msg.position[i] for i in idx], dtype=float)
    vel = np.array([msg.velocity[i] for i in idx], dtype=float) if len(msg.velocity) == len(msg.name) else None
    return JointState(
        tuple(names), pos, vel if vel is not None else np.zeros(len(names)), stamp_to_sec(msg.header.stamp)
    )


def trajectory_to_msg(traj: JointTrajectory, names: Sequence[str]) -> JointTrajectoryMsg:
    """A trajectory as a ``trajectory_msgs/JointTrajectory`` for a ros2_control joint trajectory controller.

    The header stamp is zero, which the controller reads as "start now"; each point's ``time_from_start`` is
    the trajectory's time, its velocities are given when the trajectory has them (the controller then
    interpolates with cubic splines, as `JointTrajectory.sample` does with Hermite segments).
    """
    msg = JointTrajectoryMsg(joint_names=list(names))
    for i, t in enumerate(traj.times):
        point = JointTrajectoryPoint(positions=[float(v) for v in traj.positions[i]])
        if traj.velocities is not None:
            point.velocities = [float(v) for v in traj.velocities[i]]
        point.time_from_start = sec_to_duration(float(t))
        msg.points.append(point)
    return msg
