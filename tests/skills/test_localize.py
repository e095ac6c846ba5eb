"""Localize: the hybrid localizer on the memory, as a leaf that writes a typed Target or fails "not_found".

The robot looks around once in S1 (the memory sees the side table with the mugs), then Localize is asked for
what it saw, for what is not in the room, and on an empty memory. Ground truth only scores the answer.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest

from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import sim_session, true_position
from memory.localizer.pipeline import HybridLocalizer, LocalizationTrace, NotFound
from skills.session import SimSession
from skills.target import Target


@pytest.fixture(scope="module")
def looked_around() -> SimSession:
    session = sim_session("S1", seed=0, human="never")
    run = tick_leaf("<LookAround/>", session, budget_s=60)
    assert run.status == "SUCCESS", run.message
    return session


def test_an_empty_memory_knows_nothing() -> None:
    session = sim_session("S1", seed=0, human="never")
    run = tick_leaf('<Localize query="blue mug" target="{t}" error_code="{why}"/>', session)
    assert run.status == "FAILURE" and run.error_code == "not_found"
    assert run.outputs["why"] == "not_found" and "t" not in run.outputs
    assert "'blue mug' not found" in run.message


def test_what_the_robot_saw_is_localized_as_a_typed_target(looked_around: SimSession) -> None:
    run = tick_leaf('<Localize query="blue mug" target="{t}"/>', looked_around)
    assert run.status == "SUCCESS", run.message
    target = run.outputs["t"]
    assert isinstance(target, Target) and target.query == "blue mug"
    assert math.dist(target.position, true_position(looked_around, "blue mug")) < 0.25
    assert target.image_id >= 0 and target.detector_score > 0 and target.caption
    assert 0.0 < target.seen_at <= looked_around.sim.time
    assert run.ticks == 1  # retrieval, detection and verification take one tick
    assert run.message.startswith("found blue mug at")


def test_what_is_not_in_the_room_is_not_found_with_the_stage_that_gave_up(looked_around: SimSession) -> None:
    run = tick_leaf('<Localize query="purple elephant" target="{t}"/>', looked_around)
    assert run.status == "FAILURE" and run.error_code == "not_found"
    assert "'purple elephant' not found:" in run.message


def test_a_target_can_be_written_as_a_literal() -> None:
    target = Target.from_bt_string("2.1; 6.0;0.8")
    assert target.position == (2.1, 6.0, 0.8) and target.xy == (2.1, 6.0) and target.image_id == -1
    with pytest.raises(ValueError, match="expected 'x;y;z' in metres"):
        Target.from_bt_string("2.1;6.0")
    with pytest.raises(ValueError, match="three finite numbers"):
        Target("x", (1.0, math.nan, 0.0))
    moved = target.moved_to((3.0, 4.0, 0.8), seen_at=5.0)
    assert moved.distance_xy(target.xy) == pytest.approx(math.hypot(0.9, 2.0)) and moved.seen_at == 5.0


def test_places_where_the_target_was_judged_gone_are_passed_over(looked_around: SimSession) -> None:
    first = tick_leaf('<Localize query="blue mug" target="{t}"/>', looked_around).outputs["t"]
    # Navigate found the mug gone from there (a stale cache): the same query must not land there again, even on a
    # look-alike standing next to it.
    stale = first.rejecting(first.xy)
    run = tick_leaf('<Localize query="blue mug" target="{t}"/>', looked_around, inputs={"t": stale})
    if run.status == "SUCCESS":
        assert run.outputs["t"].distance_xy(first.xy) > 0.5
        assert run.outputs["t"].rejected == (first.xy,)  # the rejected places travel with the target
    else:
        assert run.error_code == "not_found"


class _RetrievalMisses:
    """The session's localizer, except that retrieval never finds anything (as for an object too small to give any
    voxel its feature): only the detector on the stored frames can find it."""

    def __init__(self, localizer: HybridLocalizer) -> None:
        self._localizer = localizer

    def localize(self, query: str, **_: Any) -> NotFound:
        return NotFound(query, "no voxel matches", [], LocalizationTrace(query))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._localizer, name)


def test_what_retrieval_misses_is_found_in_the_newest_frames(looked_around: SimSession) -> None:
    session = dataclasses.replace(looked_around, localizer=_RetrievalMisses(looked_around.localizer))  # type: ignore[arg-type]
    run = tick_leaf('<Localize query="blue mug" target="{t}"/>', session)
    assert run.status == "SUCCESS", run.message
    assert math.dist(run.outputs["t"].position, true_position(session, "blue mug")) < 0.25

    run = tick_leaf('<Localize query="blue mug" target="{t}" recent_images="0"/>', session)
    assert run.status == "FAILURE" and run.error_code == "not_found"
    assert "no voxel matches" in run.message  # retrieval's reason, and no second search
