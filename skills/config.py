"""The skills' parameters, with the DREAM paper's values (Sec. III-B navigation, Sec. III-C manipulation).

They live here, in one place, so that the skills built on them (ROADMAP: navigation and manipulation skills)
read the same numbers the paper reports, and a user changes them in one configuration file.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NavigationConfig:
    """A*/frontier navigation, docking and the cached target.

    Attributes:
        min_goal_distance: frontier goals at least this far from the base (d_e, m).
        docking_distance: manipulation range of a docking point (d_m, m).
        horizon_waypoints: waypoints followed before re-sensing and replanning.
        focus_radius: within this distance of a cached target, verify it with a focused look (m).
        stale_distance: a new detection this far from the cached target replaces it (m).
        recency_weight: weight of the recency map V_T in the exploration score (V_S gets 1 - this).
        footprint_margin: obstacle inflation beyond the base's half width (m).
    """

    min_goal_distance: float = 0.85
    docking_distance: float = 0.85
    horizon_waypoints: int = 16
    focus_radius: float = 2.0
    stale_distance: float = 0.5
    recency_weight: float = 0.5
    footprint_margin: float = 0.05


@dataclass(frozen=True)
class ManipulationConfig:
    """Grasping and placement.

    Attributes:
        pregrasp_offset: the pre-grasp waypoint is p - offset * a along the approach a (m).
        gripper_step: the gripper closes in steps of this size while watching the width (m).
        gripper_stall: a step that moves the fingers less than this means contact (m).
        place_margin: placement height above the highest point near the container's centre (m).
        place_window: half size of the window around the container's median (x, y) (m).
        segment_threshold: feature-matching threshold of the object/grasp segmentation (0.05).
    """

    pregrasp_offset: float = 0.25
    gripper_step: float = 0.005
    gripper_stall: float = 0.001
    place_margin: float = 0.1
    place_window: float = 0.1
    segment_threshold: float = 0.05
