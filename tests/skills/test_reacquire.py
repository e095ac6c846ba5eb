"""Reacquire on the simulator: the human moves the orange while the robot looks away; the leaf finds it again
when it was put down nearby, and fails with not_found when it went far.

The scene is S1 with the robot starting 1.4 m in front of table_1, where the orange lies (a scene file in
tmp_path). The robot first sees the orange (a short raised sweep gives the cached target), turns away, and the
human (mode at_times, limited to chosen surfaces) moves it out of view. Ground truth is read only to check.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from dream_bt.testing.leaf import tick_leaf
from dream_bt.testing.sim import sim_session, true_position
from drivers.sim.scene import HumanSpec
from skills.leaves.reacquire import Reacquire
from skills.session import SimSession
from skills.target import Target

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]


def _scene_near_table(tmp_path: Path) -> Path:
    # A text edit: a YAML round trip would turn the scene's `on:` keys into booleans.
    text = (REPO / "drivers/sim/scenes/S1.yaml").read_text()
    assert "start: [4, 3.5, 90]" in text
    path = tmp_path / "s1_near_table.yaml"
    path.write_text(
        text.replace("name: S1", "name: S1_near_table").replace("start: [4, 3.5, 90]", "start: [2, 4.7, 90]")
    )
    return path


def _cache_then_look_away(tmp_path: Path, surfaces: tuple[str, ...]) -> tuple[SimSession, Target, tuple]:
    """The robot caches the orange, then turns away while the human moves it onto one of `surfaces`."""
    human = HumanSpec(target="orange", mode="at_times", times=(3.0,), surfaces=surfaces)
    session = sim_session(str(_scene_near_table(tmp_path)), seed=0, human=human, width=320, height=240)
    before = true_position(session, "orange")
    seen = tick_leaf('<LookAround sweep="30" floor_speed="0" query="orange" target="{t}"/>', session, budget_s=10)
    assert seen.status == "SUCCESS", seen.message
    cached = seen.outputs["t"]
    assert math.dist(cached.position, before) < 0.3, f"cached {cached} but the orange is at {before}"
    away = tick_leaf('<LookAround sweep="160" floor_speed="0" look_speed="1.0"/>', session, budget_s=10)
    assert away.status == "SUCCESS", away.message
    relocations = session.sim.ground_truth.relocations()
    assert len(relocations) == 1, "the human should have moved the orange while the robot looked away"
    return session, cached, before


def test_reacquire_finds_the_orange_moved_along_its_table(tmp_path: Path) -> None:
    # Given a cached orange that the human moved to another place on the same table while the robot looked away
    session, cached, before = _cache_then_look_away(tmp_path, ("table_1",))
    after = true_position(session, "orange")
    assert math.dist(before, after) > 0.1
    # When the robot reacquires it
    run = tick_leaf('<Reacquire query="orange" target="{t}"/>', session, inputs={"t": cached}, budget_s=20)
    # Then it found the orange where it is now and replaced the cached target
    assert run.status == "SUCCESS", run.message
    found = run.outputs["t"]
    assert math.dist(found.position, after) < 0.3, f"found {found}, the orange is at {after}"
    assert isinstance(run.leaf, Reacquire) and run.leaf.stats["found"] == 1


def test_reacquire_fails_not_found_when_the_orange_went_far(tmp_path: Path) -> None:
    # Given a cached orange that the human carried to the counter across the room
    session, cached, before = _cache_then_look_away(tmp_path, ("counter_1",))
    assert math.dist(before, true_position(session, "orange")) > 3.0
    # When the robot tries to reacquire it near the cache
    run = tick_leaf(
        '<Reacquire query="orange" target="{t}" error_code="{why}"/>', session, inputs={"t": cached}, budget_s=20
    )
    # Then it fails with not_found (the tree explores next), and the cached target is left as it was
    assert run.status == "FAILURE"
    assert run.error_code == "not_found" and run.outputs["why"] == "not_found"
    assert run.outputs["t"] == cached


def test_a_sweep_that_meets_furniture_ends_the_sweep_not_the_search(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Given the orange cached, and a base docked so close to the furniture that its sweep touches it
    from drivers.interfaces import CollisionStop
    from skills.sweep import Sweep

    session = sim_session(str(_scene_near_table(tmp_path)), seed=0, human="never", width=320, height=240)
    seen = tick_leaf('<LookAround sweep="30" floor_speed="0" query="orange" target="{t}"/>', session, budget_s=10)
    assert seen.status == "SUCCESS", seen.message
    real_step = Sweep.step
    calls = {"n": 0}

    def step_until_contact(self: Sweep) -> bool:
        # The base meets the table a second into the sweep itself (after facing the cache and tilting the camera).
        calls["n"] += self.index >= 1
        if calls["n"] == 10:
            self.robot.base.stop()
            raise CollisionStop("base", "the base touched table_1 and stopped")
        return real_step(self)

    monkeypatch.setattr(Sweep, "step", step_until_contact)
    # When Reacquire looks for it, then the contact ends the sweep and the leaf answers from what it saw and from
    # the memory (found, or not found), instead of failing as blocked and ending the tree's recovery
    run = tick_leaf('<Reacquire query="orange" target="{t}"/>', session, inputs={"t": seen.outputs["t"]}, budget_s=30)
    assert calls["n"] >= 10
    assert run.status in ("SUCCESS", "FAILURE") and run.error_code in ("", "not_found"), run.message
    assert isinstance(run.leaf, Reacquire) and run.leaf.stats["sweep_blocked"] == 1
