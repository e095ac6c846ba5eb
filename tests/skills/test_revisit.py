"""Revisit on the simulator: once no frontier is left, looking again where the memory is oldest finds an object a
human put on a table the robot had mapped empty.

The paper's exploration heads only for frontiers (`search_tops` off); a target moved onto furniture seen before
lies on none, and the memory's features at that table are of the empty table. Revisit (our addition,
docs/skills.md) drives to the stalest place in reach and looks around. The scene is test_explore's two rooms,
with its small camera and fast look-around; ground truth is read only to move the mug (the human) and to check
what happened.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TypeVar

import pytest

from dream_bt.testing.leaf import LeafRun, tick_leaf
from dream_bt.testing.sim import true_position
from drivers.sim.geometry import pose_xyz_yaw
from skills.bench.nav_trial import target_in_view
from skills.leaves.revisit import Revisit
from skills.target import Target
from tests.skills.test_explore import TWO_ROOMS, _session

pytestmark = pytest.mark.slow

T = TypeVar("T")

EXPLORE_ALL = (
    # explore again after any failure but the last one: nothing left to explore
    '<KeepRunningUntilFailure><Fallback><Explore query="blue mug" error_code="{why}"/>'
    "<AlwaysSuccess _skipIf=\"why == 'no_frontier'\"/></Fallback></KeepRunningUntilFailure>"
)
FIND_AGAIN = (
    '<RetryUntilSuccessful num_attempts="6"><Sequence>'
    '<Fallback><Explore query="{q}"/><Revisit query="{q}" error_code="{why}"/></Fallback>'
    '<Localize query="{q}" target="{t}"/>'
    "</Sequence></RetryUntilSuccessful>"
)


def test_a_mug_moved_onto_a_table_mapped_before_is_found_by_looking_again_where_the_memory_is_oldest(
    tmp_path: Path,
) -> None:
    # Given both rooms explored by the paper's frontier score until no frontier is left (`search_tops` off: the
    # search's own table-top goals would look at the lower room's table last)
    session = _session(tmp_path, "two_rooms", TWO_ROOMS, search_tops=False)
    explored = tick_leaf(EXPLORE_ALL, session, budget_s=300)
    assert explored.outputs["why"] == "no_frontier", explored.message
    # and the human moving the blue mug from its table in the upper room to the lower room's, out of view
    old = true_position(session, "blue mug")
    session.sim.world.move_object("blue mug", pose_xyz_yaw(2.95, 0.45, 0.75 + 0.0475, 0.0), "table_2")
    assert target_in_view(session, "blue mug")[1] == 0
    # (the tree's Navigate would have found it gone from where it was: that place is rejected)
    gone = Target("blue mug", old).rejecting((old[0], old[1]))
    # When the robot looks for it again
    run = tick_leaf(FIND_AGAIN, session, inputs={"q": "blue mug", "t": gone}, budget_s=240)
    # Then Explore has nothing left, Revisit looked again elsewhere, and the mug is found where it now stands
    assert run.status == "SUCCESS", run.message
    found = run.outputs["t"]
    assert math.dist(found.position, true_position(session, "blue mug")) < 0.3, f"found {found}"
    revisit = _node_of(run, Revisit)
    assert revisit.stats["goals"] >= 1


def _node_of(run: LeafRun, kind: type[T]) -> T:
    """The one node of type `kind` in the tree that `run` ticked."""
    root = run.leaf
    while root is not None and root.parent is not None:
        root = root.parent
    assert root is not None
    (node,) = [node for node in root.iterate() if type(node) is kind]
    return node


def test_with_everything_just_seen_revisit_fails_nothing_stale(tmp_path: Path) -> None:
    # Given a robot that has just looked around where it stands (every known place seen seconds ago)
    session = _session(tmp_path, "two_rooms", TWO_ROOMS)
    tree = '<Sequence><LookAround query="{q}"/><Revisit query="{q}" error_code="{why}"/></Sequence>'
    # When it asks Revisit where to look again
    run = tick_leaf(tree, session, inputs={"q": "pineapple"}, budget_s=60)
    # Then Revisit fails with its reason from the vocabulary, which the tree can branch on
    assert run.status == "FAILURE" and run.outputs["why"] == "nothing_stale", run.message
