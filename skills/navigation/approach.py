"""The last metres of an approach (DREAM Sec. III-B): where the wrist camera looks, and when the base has arrived.

Within the focus radius of a cached target the camera is tilted to look at it, so that the frames SLAM takes
on the way verify it (focused verification); at the docking pose the paper's success criterion is checked: the
base has stopped within 1 m of the target and the target is fully visible in the wrist camera. These are the
pure parts of the Navigate leaf (`skills.leaves.navigate`), kept apart so that they can be tested without a robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivers.interfaces import Twist2D
from skills.navigation.astar import UNREACHED, PlannedPath, UnreachableError, search_from
from skills.navigation.costmap import Costmap
from skills.navigation.planner import CAMERA_AHEAD_M
from skills.target import Target

CAMERA_HEIGHT_M = 0.9
"""Height of the wrist camera above the floor in the viewing poses (0.85 to 0.99 m in the robot model)."""

PITCH_RANGE_DEG = (-20.0, 60.0)
"""The camera pitches the focused look uses (degrees below the horizon), inside the wrist's reach."""

STOPPED_SPEED = 0.02
"""Below this measured speed (m/s, and rad/s for the turn) the base counts as stopped."""


def pitch_towards(base_xy: tuple[float, float], target: Target) -> float:
    """Degrees below the horizon at which the wrist camera, on a base at `base_xy` facing the target, looks at it.

    Args:
        base_xy: the base's position (map frame).
        target: the target (its z is its height above the floor).
    """
    ahead = max(target.distance_xy(base_xy) - CAMERA_AHEAD_M, 0.05)
    pitch = math.degrees(math.atan2(CAMERA_HEIGHT_M - target.position[2], ahead))
    return float(min(max(pitch, PITCH_RANGE_DEG[0]), PITCH_RANGE_DEG[1]))


def approach_path(
    costmap: Costmap, base_xy: tuple[float, float], target_xy: tuple[float, float], min_progress: float = 0.3
) -> PlannedPath:
    """A path towards a target that has no docking point on the map yet: to the reachable cell nearest to it.

    Far from the target the floor around it is often unseen (unknown cells are not navigable), so no docking
    cell exists yet; the receding horizon drives towards the target, re-senses, and plans the docking point
    once the floor there is mapped.

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y).
        target_xy: the target's (x, y).
        min_progress: the nearest reachable cell must be this much (m) nearer to the target than the base.

    Raises:
        UnreachableError: no reachable cell brings the base nearer ("no_path"), or the base's own reasons (see
            `search_from`).
    """
    tree = search_from(costmap, base_xy)
    cells = np.argwhere(tree.distance < UNREACHED)
    if not len(cells):
        raise UnreachableError("no_path", "no free cell is reachable from the base")
    gap = np.linalg.norm(costmap.world_of(cells) - np.asarray(target_xy), axis=1)
    best = int(np.argmin(gap))
    if math.dist(base_xy, target_xy) - float(gap[best]) < min_progress:
        raise UnreachableError(
            "no_path", f"no reachable cell is nearer to the target at {target_xy} than the base at {base_xy}"
        )
    return tree.path_to((int(cells[best][0]), int(cells[best][1])))


def base_stopped(velocity: Twist2D) -> bool:
    """Whether the measured base velocity is about zero."""
    return math.hypot(velocity.vx, velocity.vy) < STOPPED_SPEED and abs(velocity.wz) < STOPPED_SPEED


@dataclass(frozen=True)
class Adjustment:
    """One way to bring a target fully into view at the docking pose: a pitch change and a turn.

    Attributes:
        pitch_offset: degrees added to the pitch towards the target (positive: look lower).
        yaw_offset: radians added to the heading that faces the target.
    """

    pitch_offset: float
    yaw_offset: float


ADJUSTMENTS: tuple[Adjustment, ...] = (
    Adjustment(0.0, 0.0),
    Adjustment(8.0, 0.0),
    Adjustment(-8.0, 0.0),
    Adjustment(0.0, math.radians(12.0)),
    Adjustment(0.0, math.radians(-12.0)),
)
"""The looks tried at the docking pose, in order: straight at the target, then a little lower, higher, and to
either side (the target's cached centre may be off by a few centimetres, and a box cut by the image's border is
not fully visible)."""


__all__ = [
    "ADJUSTMENTS",
    "CAMERA_HEIGHT_M",
    "PITCH_RANGE_DEG",
    "STOPPED_SPEED",
    "Adjustment",
    "approach_path",
    "base_stopped",
    "pitch_towards",
]
