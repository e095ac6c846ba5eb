"""Revisit: when no frontier is left, drive to where the memory is oldest and look around again (our addition).

.. code-block:: xml

    <Fallback>
      <Explore query="{object}"/>
      <Revisit query="{object}" error_code="{why}"/>
    </Fallback>

The paper's exploration (Explore) heads only for frontier cells (and ours, for a target known to have moved, also
for the places unseen since it went), so once the reachable world is mapped it has nowhere to go, while a human
may have put the target on a table the robot mapped before (the memory saw that table empty, and its features say
nothing of the target), or the robot looked there and missed it. Revisit looks again where the memory is oldest: the
goal is a reachable free cell with the largest share of its surroundings, within `VIEW_RADIUS`, unseen for long,
by the staleness map (how long since *anything* in a cell was seen, `memory.maps2d.Maps2D.recency` with
``newest``), mixed with the semantic map V_S of the query as in the exploration score, and ranked as frontier goals are
(at least d_e from the base, less `distance_weight` per metre of path: `skills.navigation.frontier.revisit_goals`).
It drives there in a receding horizon and looks around, which makes that place fresh, so the next run goes
elsewhere: a patrol of the stalest places, nearest first, that the semantic map bends towards the query.

SUCCESS after the look around. FAILURE reasons: ``nothing_stale`` (no place in reach has `MIN_STALE` of its
surroundings unseen for half a minute or more: looking again would show little), ``blocked``, ``unreachable``, as
Explore's.
"""

from __future__ import annotations

import numpy as np

from dream_bt.nodes.base import Status
from skills.leaves.explore import Explore
from skills.navigation.astar import SearchTree
from skills.navigation.costmap import Costmap
from skills.navigation.frontier import MIN_STALE, VIEW_RADIUS, FrontierGoal, revisit_goals
from skills.sweep import SweepPhase, look_around_phases, table_top_look


class Revisit(Explore):
    """Look again where the memory is oldest, once no frontier is left."""

    GOAL = "stale place"
    HEADING = "revisiting stale place"
    VERB = "revisit"
    NONE_LEFT = "nothing_stale"

    def _look_first(self) -> bool:
        return False  # the place around the base is the freshest there is

    def _looked_at(self, goals: list[FrontierGoal]) -> np.ndarray:
        return np.zeros(len(goals), bool)  # a stale place is worth a look again wherever the base looked before

    def _approach_goal(self, costmap: Costmap, search: SearchTree) -> FrontierGoal | None:
        return None  # nothing unreached to head for: the stale places are all known cells

    def _look_phases(self) -> list[SweepPhase]:
        return look_around_phases(table_top_look(self.nav))  # a stale place is stale all round

    def _lost_place(self) -> bool:
        # Explore already looks at the places unseen since a moved target went; Revisit, once those are used up
        # too, goes by how long ago each place was seen.
        return False

    def _goals(self, costmap: Costmap, search: SearchTree) -> list[FrontierGoal]:
        # Known places: Explore's `_goal_still_open` keeps one the goal until the base is there (`revisit`).
        pose = self.motion.pose()
        staleness, semantic = self._value_maps(costmap, newest=True)
        return revisit_goals(
            costmap, (pose.x, pose.y), staleness, semantic, self.nav, VIEW_RADIUS, MIN_STALE, search=search
        )

    def _finish(self) -> Status:
        self.feedback(f"looked around again at stale place {self.goals_this_run} (score {self.goal.score:.2f})")
        return Status.SUCCESS


__all__ = ["Revisit"]
