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
        distance_weight: frontier goals are ranked by score less this per metre of path to them
            (`skills.navigation.frontier`; not in the paper).
        footprint_padding: the base's 0.74 x 0.50 m rectangle grown by this on every side (m) where headings are
            checked against the map (`skills.navigation.footprint`), for the pose estimate's and the map's error.
        local_window: near the base, the frames of the last this many seconds (within 2 m of the camera) replace
            the memory's obstacle evidence (`skills.navigation.local_layer`, Nav2's local costmap); 0: off.
        footprint_margin: beyond the base's half width (0.25 m, lethal), the margin paths keep where they can (m):
            0.2 puts its edge at the 0.74 x 0.50 m footprint's circumscribed radius, where the base can turn.
        clearance_weight: extra A* cost of a free cell at the inflation's edge (`skills.navigation.costmap`).
        clearance_decay: metres over which that extra cost falls by a factor e.
        object_radius: obstacle cells this close to a target are the target and its support (docking corridor).
        score_radius: a frontier cell takes the best exploration score within this distance (m).
        cruise_speed: base speed on open floor (m/s); it slows near obstacles and at the goal.
        look_pitch: the wrist camera's pitch below the horizon while looking around (deg): table tops and beyond.
        look_speed: turn rate of that sweep (rad/s): at SLAM's 5 Hz, frames 6° apart.
        floor_pitch: the camera's pitch for the quick first sweep that sees the floor around the base (deg).
        floor_speed: turn rate of the floor sweep (rad/s).
        drive_pitch: the camera's pitch while driving (deg): the floor ahead and the table tops.
        blind_radius: the wrist camera does not see the floor this close to the base (m): no frontier there, and
            a plan may cross those unknown cells to leave the base's position.
        arrival_distance: Navigate succeeds within this distance of the target (m, the paper's 1 m).
        explore_goals: frontier goals one Explore run heads for (a goal seen on the way is replaced by the next
            best) before it drives to the last one and looks around there.
        focus_sweep: the width of Reacquire's focused sweep around the cached target (deg).
        search_tops: Explore searches for a target never seen as for a moved one (our addition,
            `skills.navigation.search`): frontiers and the table tops not yet looked at from within 2 m, ranked by
            what a look shows per second; False (the default): the paper's frontier score until the target goes.
            Off because it measured worse: 6/17 against 8/17 on the navigation benchmark's first 17 trials
            (S2 1/5 against 3/5, S3 1/5 against 2/5; S1 4/5 against 3/5); again on its 20 trials, with a look
            that weighted the tops not yet searched (not kept): 13/20 against 15/20 (S2 4/5 both, S3 3/5 against
            4/5, S4 1/5 against 2/5).
        frontier_gain: rank frontier goals by their score times the unknown floor a look from there would see per
            second of getting there and looking (our addition, `skills.navigation.gain`); False (the default): by
            score less `distance_weight` per metre of path. Off because it measured worse: 7/20 against 8/20 on
            the navigation benchmark (S3 0/5 against 2/5, S4 1/5 against 0/5, S1 and S2 3/5 both); with the
            cut-short look fixed too, S1 4/5, S2 1/5, S3 0/4 on a run stopped after 14 trials.
    """

    min_goal_distance: float = 0.85
    docking_distance: float = 0.85
    horizon_waypoints: int = 16
    focus_radius: float = 2.0
    stale_distance: float = 0.5
    recency_weight: float = 0.5
    distance_weight: float = 0.03
    footprint_margin: float = 0.2
    footprint_padding: float = 0.03
    local_window: float = 8.0
    clearance_weight: int = 40
    clearance_decay: float = 0.3
    object_radius: float = 0.15
    score_radius: float = 0.3
    cruise_speed: float = 0.5
    look_pitch: float = 15.0
    look_speed: float = 0.5
    floor_pitch: float = 40.0
    floor_speed: float = 1.0
    drive_pitch: float = 30.0
    blind_radius: float = 1.0
    arrival_distance: float = 1.0
    explore_goals: int = 3
    focus_sweep: float = 120.0
    search_tops: bool = False
    frontier_gain: bool = False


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
        velocity_scale: arm joint velocity limits as a fraction of the robot model's (2.14 rad/s, UFACTORY's
            MoveIt value) (`skills.manipulation.timing`).
        acceleration_scale: arm joint acceleration limits as a fraction of the robot model's (4 rad/s²).
        jerk_scale: arm joint jerk limits as a fraction of the robot model's (40 rad/s³).
        planning_timeout: the time OMPL's RRTConnect may search for a joint path (s).
        joint_resolution: joint paths are checked for collisions at this step (rad, Euclidean over the joints).
        line_step: the Cartesian approach and descent solve IK every this many metres of TCP travel (m).
        line_deviation: the TCP may leave the straight line by this much between those points (m).
        trajectory_dt: arm trajectories are sampled at this period (s).
        scene_cell: the cell size of the obstacle boxes built from the memory's points (m).
        scene_radius: the memory's points within this distance of the arm base are the scene the arm avoids (m).
        scene_padding: for the motions away from the object (to the basket, tucking, stowing, to the pre-place),
            the scene's boxes are this much wider on every side (m): the memory's map and SLAM's pose are a few
            centimetres off, and a table edge beside the robot is where a swinging arm meets it.
        two_stage: approach a grasp through the pre-grasp and a straight line (the paper's); False: straight to the
            grasp configuration in joint space (the ablation's single stage).
        reach_distance: Pickup and Place first drive the base straight at the object until it is this far from the
            base's centre, where the furniture lets it (m; our addition: the arm reaches a 0.75 m table top
            top-down only within about 0.6 m, and Navigate docks within 0.85 m).
        view_distance: the wrist camera looks at the object from this far (m).
        view_elevation: and from this angle above the horizontal (deg).
        lift_height: after closing, lift the object straight up by this (m).
        grasp_server: the URL of a grasp-proposal server (AnyGrasp, `skills.manipulation.grasp_proposals`);
            empty (the default): the heuristic grasp alone.
        grasp_timeout: the grasp server's request timeout (s).
        heuristic_grasp: offer the heuristic grasp of Eq. (10)-(11) (after a server's proposals, when there is a
            server); False: the proposals alone (the ablation's "AnyGrasp only").
    """

    pregrasp_offset: float = 0.25
    gripper_step: float = 0.005
    gripper_stall: float = 0.001
    place_margin: float = 0.1
    place_window: float = 0.1
    segment_threshold: float = 0.05
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    jerk_scale: float = 1.0
    planning_timeout: float = 1.0
    joint_resolution: float = 0.02
    line_step: float = 0.01
    line_deviation: float = 0.005
    trajectory_dt: float = 0.01
    scene_cell: float = 0.05
    scene_radius: float = 1.2
    scene_padding: float = 0.04
    two_stage: bool = True
    reach_distance: float = 0.55
    view_distance: float = 0.45
    view_elevation: float = 55.0
    lift_height: float = 0.12
    grasp_server: str = ""
    grasp_timeout: float = 10.0
    heuristic_grasp: bool = True
