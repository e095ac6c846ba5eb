"""Grid planning for the navigation skills (DREAM Sec. III-B): costmap, A*, docking, frontiers, receding horizon.

Pure algorithms on a `memory.maps2d.GridMaps`; the behaviour-tree leaves (Navigate, Explore) call them.
"""

from skills.navigation.astar import UnreachableError, plan_path
from skills.navigation.costmap import Costmap, build_costmap
from skills.navigation.docking import DockingPlan, plan_docking
from skills.navigation.frontier import FrontierGoal, explore_goals, revisit_goals
from skills.navigation.horizon import path_length, truncate_path

__all__ = [
    "Costmap",
    "DockingPlan",
    "FrontierGoal",
    "UnreachableError",
    "build_costmap",
    "explore_goals",
    "path_length",
    "plan_docking",
    "plan_path",
    "revisit_goals",
    "truncate_path",
]
