# ruff: noqa: N806 - math names (T_base_camera, R) follow the robotics convention
"""The heuristic grasp of DREAM Sec. III-C, Eq. (10)-(11): close along the shorter axis of the object's footprint.

The segmented points are projected onto the floor plan and centred on their median; the covariance's two
eigenvectors e1, e2 are the footprint's axes, and the extent along each is ``max(p . e) - min(p . e)`` (Eq. 10).
The gripper closes along the shorter one, ``c``, with yaw ``atan2(c_y, c_x)`` wrapped to (-pi, pi] (Eq. 11).

The paper's grasp is top-down. Our robot's arm stands 0.30 m above the floor, so a top-down grasp reaches a 0.75 m
table top only within about 0.6 m of the base's centre and nothing on a 0.9 m counter (measured with the robot
model's IK). :func:`heuristic_grasps` therefore also offers the same grasp with the approach tilted about the
closing axis, away from the robot, down to 0 deg (a side grasp), in the order a caller should try them (our
addition). For a footprint with two nearly equal axes (a sphere, a mug) either axis may close (the paper: "either
axis is acceptable"); we take the one across the line of sight, so that the hidden back of the object, which the
camera cannot see and which biases the centre towards the camera, lies along the pads, where the fingers are wide.

A grasp is a TCP pose in the robot base frame with the robot model's convention: z the approach, y the closing
direction, x along the pads.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

PALM_DEPTH_M = 0.067
"""How far the gripper body's face lies behind the TCP along the approach (the robot description: the body box
ends 0.067 m short of the TCP): deeper into an object than this, the palm touches it."""

PALM_HALF_SIZE_M = (0.038, 0.052)
"""The palm's half extents across the approach (the body box's 0.076 m along the pads, TCP x, and 0.104 m along the
closing direction, TCP y): only the part of an object in front of this face can touch it."""


@dataclass(frozen=True)
class FootprintAxes:
    """The footprint of an object's points on the floor plan (Eq. 10).

    Attributes:
        centre: the median (x, y).
        short_axis, long_axis: unit eigenvectors of the covariance, the shorter extent first.
        short_extent, long_extent: ``max(p . e) - min(p . e)`` along each (m).
        middle: the middle of the extents along both axes (x, y): the footprint's centre.
    """

    centre: FloatArray
    short_axis: FloatArray
    long_axis: FloatArray
    short_extent: float
    long_extent: float
    middle: FloatArray


@dataclass(frozen=True)
class Grasp:
    """A grasp in the robot base frame.

    Attributes:
        position: where the TCP goes (m).
        approach: unit approach direction a (the TCP's z axis).
        closing: unit closing direction c (the TCP's y axis), perpendicular to the approach.
        width: the object's width along the closing direction (m).
        score: higher is better (a proposal's confidence; the heuristic's order).
        source: "heuristic" or "proposal".
    """

    position: FloatArray
    approach: FloatArray
    closing: FloatArray
    width: float
    score: float = 1.0
    source: str = "heuristic"

    @property
    def yaw(self) -> float:
        """The closing direction's heading on the floor plan, in (-pi, pi] (Eq. 11)."""
        return wrap_angle(math.atan2(float(self.closing[1]), float(self.closing[0])))

    @property
    def pitch_deg(self) -> float:
        """The approach's angle below the horizon (90: top-down)."""
        return math.degrees(math.asin(float(np.clip(-self.approach[2], -1.0, 1.0))))

    def tcp_pose(self, offset: float = 0.0) -> FloatArray:
        """The 4x4 TCP pose ``offset`` metres back along the approach (the pre-grasp at p - offset a)."""
        z = self.approach / np.linalg.norm(self.approach)
        y = self.closing - np.dot(self.closing, z) * z
        y /= np.linalg.norm(y)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
        T[:3, 3] = self.position - offset * z
        return T


def wrap_angle(angle: float) -> float:
    """An angle in (-pi, pi]."""
    a = math.remainder(angle, 2 * math.pi)
    return math.pi if a <= -math.pi else a


def footprint_axes(points: FloatArray) -> FootprintAxes:
    """The footprint's axes and extents (Eq. 10).

    Args:
        points: (N, 3) or (N, 2), N >= 3, in the robot base frame.

    Raises:
        ValueError: fewer than three points.
    """
    xy = np.asarray(points, np.float64)[:, :2]
    if len(xy) < 3:
        raise ValueError(f"the footprint needs at least 3 points, got {len(xy)}")
    centre = np.median(xy, axis=0)
    p = xy - centre
    _, vectors = np.linalg.eigh(np.cov(p.T))
    extents = []
    for k in range(2):
        proj = p @ vectors[:, k]
        extents.append((float(proj.max() - proj.min()), float(proj.max() + proj.min()) / 2))
    e1, e2 = vectors[:, 0], vectors[:, 1]
    (l1, m1), (l2, m2) = extents
    middle = centre + m1 * e1 + m2 * e2
    if l1 <= l2:
        return FootprintAxes(centre, e1, e2, l1, l2, middle)
    return FootprintAxes(centre, e2, e1, l2, l1, middle)


ROUND_YAW_TURNS_DEG = (90.0, 45.0, -45.0)
"""The top-down grasp of a round footprint is also offered turned by these angles about the vertical."""


def heuristic_grasps(
    points: FloatArray,
    origin_xy: Sequence[float] | FloatArray = (0.0, 0.0),
    pitches_deg: Sequence[float] = (90.0, 60.0, 45.0, 30.0, 15.0, 0.0),
    isotropy: float = 0.8,
    palm_clearance: float = 0.015,
    support_band: float = 0.01,
    support_z: float | None = None,
) -> list[Grasp]:
    """The heuristic grasp of the segmented points, top-down first, then tilted away from the robot.

    The TCP goes to the middle of the footprint, at the object's mid-height, and no deeper into the object along
    the approach than where the palm would touch it (`PALM_DEPTH_M` less `palm_clearance`, counting the points
    in front of the palm's face, `PALM_HALF_SIZE_M`).

    Args:
        points: (N, 3) object points in the robot base frame (m), N >= 3.
        origin_xy: where the arm stands on the floor plan (the approach tilts away from it).
        pitches_deg: the approach angles below the horizon to offer, in order.
        isotropy: a footprint whose short extent is at least this fraction of the long one has no preferred axis:
            the closing direction is then the one across the line of sight from `origin_xy`.
        palm_clearance: the palm stays this far from the object's near surface (m).
        support_band: points this close above the lowest ones are the support the mask bled onto, left out of
            the footprint (m).
        support_z: the height of the surface the object stands on, when known (`ObjectCloud.support_z`): its
            bottom, which a camera looking down does not see.

    Raises:
        ValueError: fewer than three points.
    """
    pts = np.asarray(points, np.float64)
    z_top, z_bottom = float(np.percentile(pts[:, 2], 98)), float(np.percentile(pts[:, 2], 2))
    if support_z is not None and support_z < z_bottom:
        z_bottom = support_z
    # A mask that bleeds onto the support adds a ring of points at the support's height around the object, which
    # would widen its footprint: the footprint is taken from the points above that.
    above = pts[pts[:, 2] > z_bottom + support_band]
    body = above if len(above) >= max(3, len(pts) // 4) else pts
    axes = footprint_axes(body)
    sight = axes.middle - np.asarray(origin_xy, np.float64)[:2]
    sight /= max(float(np.linalg.norm(sight)), 1e-9)
    middle = axes.middle
    across_sight = np.array([-sight[1], sight[0]])
    round_footprint = axes.short_extent >= isotropy * axes.long_extent
    # Eq. (11)'s closing axis, and the tilt about it; a round footprint closes across the line of sight.
    closing = across_sight if round_footprint else axes.short_axis
    if round_footprint:
        # The camera does not see the far side of a round object, so the middle of what it sees lies nearer the
        # robot than the object's centre (about 9 mm for a 75 mm orange seen from 55 deg): for a round footprint,
        # the centre lies half the object's size behind its near side.
        ahead = body[:, :2] @ sight
        near, far = float(np.percentile(ahead, 1)), float(np.percentile(ahead, 99))
        size = max(_width(body, closing), far - near)
        middle = middle + (near + size / 2 - float(np.dot(middle, sight))) * sight
    centre = np.array([middle[0], middle[1], (z_top + z_bottom) / 2])
    # A tilted approach leans along the footprint's other axis, away from the robot; where that axis lies across
    # the line of sight, the arm would have to reach round the object's side, which it cannot near the edge of
    # its workspace (a pepper deep on a counter): the tilted grasps are also offered leaning along the line of
    # sight, closing across it, after the first (our addition).
    closings = [closing]
    if abs(float(np.dot(closing, sight))) > math.sin(math.radians(20.0)):
        closings.append(across_sight)
    widths = [_width(body, c) for c in closings]
    grasps = []
    for rank, pitch in enumerate(pitches_deg):
        for k, c in enumerate(closings if pitch < 90.0 - 1e-6 else closings[:1]):
            along = np.array([c[1], -c[0]])
            if float(np.dot(along, sight)) < 0:
                along = -along  # tilt away from the robot, never towards it
            score = 1.0 - 0.01 * (2 * rank + k)
            grasps.append(_grasp_at(body, centre, c, widths[k], along, pitch, score, palm_clearance))
    if round_footprint and any(p >= 90.0 - 1e-6 for p in pitches_deg):
        # A round object has no closing axis of its own: where the first yaw puts a finger into a wall (an orange
        # against the basket's side), a turned one may not. Offered last, so they change nothing where the
        # others can be executed (our addition).
        for j, turn in enumerate(ROUND_YAW_TURNS_DEG):
            t = math.radians(turn)
            c = np.array([math.cos(t) * closing[0] - math.sin(t) * closing[1],
                          math.sin(t) * closing[0] + math.cos(t) * closing[1]])  # fmt: skip
            score = 1.0 - 0.01 * (2 * len(pitches_deg) + j)
            grasps.append(_grasp_at(body, centre, c, _width(body, c), sight, 90.0, score, palm_clearance))
    return grasps


def _width(body: FloatArray, closing: FloatArray) -> float:
    """The footprint's width along a closing direction (1st to 99th percentile, m)."""
    across = body[:, :2] @ closing
    return float(np.percentile(across, 99) - np.percentile(across, 1))


def _grasp_at(
    body: FloatArray,
    centre: FloatArray,
    closing: FloatArray,
    width: float,
    along: FloatArray,
    pitch_deg: float,
    score: float,
    palm_clearance: float,
) -> Grasp:
    """The grasp at `centre` closing along `closing` (floor plan) on `width`, its approach `pitch_deg` below the
    horizon leaning along `along`, the TCP no deeper into the object than where the palm would touch it."""
    p = math.radians(pitch_deg)
    approach = np.array([math.cos(p) * along[0], math.cos(p) * along[1], -math.sin(p)])
    depth = PALM_DEPTH_M - palm_clearance
    closing3 = np.array([closing[0], closing[1], 0.0])
    rel = body - centre
    # Only the points in front of the palm's face can meet it: a long object approached along its length, tilted,
    # passes beside the palm at its ends, and the TCP may go to its centre.
    pads = np.cross(closing3, approach)
    in_front = (np.abs(rel @ pads) <= PALM_HALF_SIZE_M[0]) & (np.abs(rel @ closing3) <= PALM_HALF_SIZE_M[1])
    facing = rel[in_front] if np.count_nonzero(in_front) >= 3 else rel
    near = float(np.percentile(facing @ approach, 1))
    advance = max(0.0, -near - depth)  # stop short of the centre when the centre lies deeper than the palm
    return Grasp(centre - advance * approach, approach, closing3, width, score=score, source="heuristic")


__all__ = [
    "PALM_DEPTH_M",
    "PALM_HALF_SIZE_M",
    "FootprintAxes",
    "Grasp",
    "footprint_axes",
    "heuristic_grasps",
    "wrap_angle",
]
