"""Explore on the simulator: exploration finds an object that was never in view (and stops as soon as a frame shows
it), and ends with no_frontier once a closed room is all seen.

Narrative tests in the py_trees style on small scenes written to tmp_path (format: docs/simulator.md), with a
160 x 120 camera and a look-around turn of 1 rad/s (`look_speed`) to keep them short. Ground truth is read only to
check what happened.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import cast

import numpy as np
import pytest

from dream_bt.app.config import DreamConfig
from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import in_slam_frame, sim_session, true_base_pose, true_position
from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.leaves.explore import Explore
from skills.navigation.costmap import Costmap
from skills.navigation.planner import on_grid
from skills.session import SimSession

pytestmark = pytest.mark.slow

TWO_ROOMS = """\
name: two_rooms
description: "two 4 x 3.2 m rooms joined by a 1.2 m door"
size: [4, 6.5]
start: [1.2, 1.2, 90]
walls:
  - {from: [0, 3.2], to: [2.75, 3.2]}
furniture:
  - {name: table_1, type: table, size: [0.8, 0.6, 0.75], pose: [1.0, 5.6, 0]}
  - {name: table_2, type: table, size: [0.8, 0.6, 0.75], pose: [3.2, 0.5, 0]}
containers: []
objects:
  - {name: blue mug, shape: cylinder, size: [0.08, 0.095], colour: blue, on: table_1, at: [1.0, 5.6]}
  - {name: apple, shape: sphere, size: [0.075], colour: [170, 25, 35], on: table_2, at: [3.2, 0.5]}
human: {target: blue mug, mode: never}
"""

CLOSET = """\
name: closet
description: "a closed 3 x 3 m room with one table"
size: [3, 3]
start: [1.5, 1.2, 90]
walls: []
furniture:
  - {name: table_1, type: table, size: [0.8, 0.6, 0.75], pose: [2.4, 2.5, 0]}
containers: []
objects:
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: white, on: table_1, at: [2.4, 2.5]}
human: {target: cup, mode: never}
"""

AGAINST_THE_WALL = """\
name: against_the_wall
description: "a 4 x 4 m room; the base starts 0.15 m from the west wall, too near to turn in place"
size: [4, 4]
start: [0.40, 2.0, 90]
walls: []
furniture:
  - {name: table_1, type: table, size: [0.8, 0.6, 0.75], pose: [3.2, 3.4, 0]}
containers: []
objects:
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: white, on: table_1, at: [3.2, 3.4]}
human: {target: cup, mode: never}
"""

FIND = (
    '<RetryUntilSuccessful num_attempts="8"><Sequence><Explore query="{q}" target="{t}"/>'
    '<Localize query="{q}" target="{t}"/></Sequence></RetryUntilSuccessful>'
)


def _session(tmp_path: Path, name: str, text: str, search_tops: bool = False) -> SimSession:
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    config = DreamConfig(navigation=NavigationConfig(look_speed=1.0, search_tops=search_tops))
    return sim_session(str(path), seed=0, human="never", width=160, height=120, config=config)


def _crosses_wall(a: tuple[float, float], b: tuple[float, float], wall_y: float, wall_x1: float) -> bool:
    """Whether the segment a-b crosses the wall from (0, wall_y) to (wall_x1, wall_y)."""
    if (a[1] - wall_y) * (b[1] - wall_y) >= 0:
        return False
    x = a[0] + (wall_y - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
    return 0.0 <= x <= wall_x1


@pytest.mark.parametrize("search_tops", [False, True], ids=["frontier_score", "search_tops"])
def test_exploration_finds_a_mug_in_the_room_behind_the_wall(tmp_path: Path, search_tops: bool) -> None:
    # Given the robot in the lower room, the blue mug on a table in the upper one, behind the wall (explored by
    # the paper's frontier score, or searched like a moved target: frontiers and table tops not seen from close)
    session = _session(tmp_path, "two_rooms", TWO_ROOMS, search_tops=search_tops)
    start = true_base_pose(session)
    mug = true_position(session, "blue mug")
    assert _crosses_wall((start.x, start.y), mug[:2], 3.2, 2.75), "the mug must be hidden from the start"
    # When it has looked around where it stands, it still cannot localize the mug
    first = tick_leaf('<Explore query="blue mug"/>', session, budget_s=40)
    assert first.status == "SUCCESS", first.message
    missing = tick_leaf('<Localize query="blue mug" target="{t}"/>', session)
    assert missing.status == "FAILURE" and missing.error_code == "not_found"
    # When it explores until it localizes the mug
    run = tick_leaf(FIND, session, inputs={"q": "blue mug"}, budget_s=150)
    # Then it found the mug, within 0.3 m of where SLAM's map has it (the base drifts as it drives), from the
    # upper room
    assert run.status == "SUCCESS", run.message
    found = run.outputs["t"]
    mapped = in_slam_frame(session, mug)
    assert math.dist(found.position, mapped) < 0.3, f"found {found}, the mug is at {mug}, on SLAM's map {mapped}"
    assert true_base_pose(session).y > 2.5, "the base should have gone through the door"


def test_exploration_that_sees_the_mug_on_the_way_stops_there(tmp_path: Path) -> None:
    # Given the robot in the lower room, the blue mug behind the wall in the upper one
    session = _session(tmp_path, "two_rooms", TWO_ROOMS)
    mug = true_position(session, "blue mug")
    # When it explores, run after run, with a target port to write what a frame shows
    tree = (
        '<RetryUntilSuccessful num_attempts="8"><Sequence><Explore query="blue mug" target="{t}"/>'
        '<Localize query="blue mug" target="{t}" recent_images="0"/></Sequence></RetryUntilSuccessful>'
    )
    run = tick_leaf(tree, session, budget_s=150)
    # Then an Explore run ended because a frame showed the mug, before its look around was over
    assert run.status == "SUCCESS", run.message
    explore = next(node for node in _tree_nodes(run.leaf) if isinstance(node, Explore))
    assert explore.stats["sightings"] == 1, explore.stats
    # And what it saw is the mug (seen from afar, so a few decimetres off; Navigate refines it on the way)
    assert explore.seen is not None
    assert math.dist(explore.seen.position, mug) < 0.5, f"saw {explore.seen}, the mug is at {mug}"


def _tree_nodes(any_node: object) -> list[object]:
    root = any_node
    while getattr(root, "parent", None) is not None:
        root = root.parent  # type: ignore[attr-defined]
    return list(root.iterate())  # type: ignore[attr-defined]


def test_exploration_ends_with_no_frontier_once_the_closed_room_is_seen(tmp_path: Path) -> None:
    # Given the robot in a closed 3 x 3 m room
    session = _session(tmp_path, "closet", CLOSET)
    # When it explores again and again until the leaf fails
    tree = '<KeepRunningUntilFailure><Explore query="teapot" error_code="{why}"/></KeepRunningUntilFailure>'
    run = tick_leaf(tree, session, budget_s=120)
    # Then it fails because nothing is left to explore (not for a contact, nor on the clock)
    assert run.status == "FAILURE", run.message
    assert run.outputs["why"] == "no_frontier", run.message
    explore = run.leaf
    assert isinstance(explore, Explore)
    assert explore.stats["no_frontier"] == 1
    assert explore.stats["blocked"] == 0


def test_a_look_that_meets_the_wall_where_the_base_stands_is_not_tried_there_again(tmp_path: Path) -> None:
    # Given the robot so near a wall that its first turn in place meets it
    session = _session(tmp_path, "against_the_wall", AGAINST_THE_WALL)
    tree = '<Repeat num_cycles="2"><Explore query="cup" error_code="{why}"/></Repeat>'
    # When it explores twice
    run = tick_leaf(tree, session, budget_s=90)
    # Then the look where it stands is cut short once, and the second run drives off to a frontier and looks there
    # (before, it looked where the base stood again, met the wall at once and failed with nothing new: on S2 a
    # retrying tree spent its 30 tries so in 5 s)
    assert run.status == "SUCCESS", run.message
    explore = run.leaf
    assert isinstance(explore, Explore)
    assert len(explore.record.cut_short) == 1, explore.record.cut_short
    assert explore.stats["goals"] >= 1, explore.stats
    assert run.robot_time_s > 5.0
    assert true_base_pose(session).x > 0.8, "the base should have left the wall"


def test_the_value_maps_are_placed_on_the_larger_planning_grid() -> None:
    # Given a planning grid grown two cells below and one cell left of the memory's grid
    costmap = cast(
        Costmap, SimpleNamespace(shape=(5, 6), grids=SimpleNamespace(cell_size=0.05, origin=np.array([-0.1, -0.05])))
    )
    values = np.arange(6.0).reshape(2, 3)
    # When the memory's map is put on it
    placed = on_grid(values, np.array([0.0, 0.0]), costmap)
    # Then each value lies at its cell's offset, and the cells the memory never had are unobserved
    assert placed.shape == (5, 6)
    assert np.array_equal(placed[2:4, 1:4], values)
    assert int(np.isnan(placed).sum()) == 30 - 6


def test_a_frontier_goal_stays_open_while_the_memory_has_not_seen_it_though_the_base_is_near() -> None:
    # Given a memory whose grid knows a strip of floor and nothing beyond it (a door's far side), and a planning
    # grid that, as the base comes within blind_radius, calls the unknown cells around the base free
    grids = GridMaps.from_obstacles(
        np.zeros((20, 20), bool), 0.05, unknown=np.arange(20)[None, :].repeat(20, axis=0) >= 10
    )
    leaf = Explore("explore")
    leaf.resources = {"memory": _GridMemory(grids)}
    # Then a goal the memory has not seen is still unknown (the run drives there and looks), one it saw is not,
    # and one beyond its grid is unknown too
    assert leaf._still_unknown((0.5, 0.8))
    assert not leaf._still_unknown((0.5, 0.2))
    assert leaf._still_unknown((0.5, 3.0))


class _GridMemory:
    """A stand-in memory with some observations and these 2D maps."""

    def __init__(self, grids: GridMaps) -> None:
        self.grids = grids

    def __len__(self) -> int:
        return 5

    def grid_maps(self, cell_size: float) -> GridMaps:
        return self.grids
