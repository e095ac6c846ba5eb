"""Substitution rules on the pick-and-place tree: every fallback path is taken, tick by tick."""

from __future__ import annotations

from pathlib import Path

import pytest

from dream_bt.errors import TreeFileError
from dream_bt.mocking import load_mock_rules, parse_mock_rules
from dream_bt.testing import TickRecord, tick_trace


def run(repo_root: Path, rules: list[dict[str, str]], ticks: int = 60) -> list[TickRecord]:
    return tick_trace(repo_root / "trees/pick_and_place.xml", ticks=ticks, mock=rules)


def everything_succeeds(**overrides: str) -> list[dict[str, str]]:
    """Rules: each skill leaf succeeds at once unless an override gives it a pattern (by node name).

    A named leaf of a subtree exists once per call of that subtree: ``navigate`` is in both the object's and
    the container's approach, and each instance plays its own copy of the pattern.
    """
    rules = [{"name": name, "with": "ScriptedStatus", "pattern": pattern} for name, pattern in overrides.items()]
    for skill in ("Localize", "LookAround", "Explore", "Navigate", "Reacquire", "Pickup", "Place"):
        rules.append({"type": skill, "with": "ScriptedStatus", "pattern": "S"})
    return rules


def test_the_happy_path_is_navigate_pickup_navigate_place(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds())
    final = records[-1]
    assert final.root == "SUCCESS"
    assert final.blackboard["ticks_localize"] == 2  # the object, then the container
    assert final.blackboard["ticks_navigate"] == 2
    assert final.blackboard["ticks_pickup"] == 1
    assert final.blackboard["ticks_place"] == 1
    for unused in ("ticks_look_around", "ticks_explore", "ticks_reacquire", "ticks_reacquire_object"):
        assert unused not in final.blackboard


def test_not_in_memory_explores_until_found(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(localize="FS", localize_after_look="F", localize_after_explore="FFS"))
    final = records[-1]
    assert final.root == "SUCCESS"
    # Neither the object nor the container is in memory, nor in view where the robot stands: each is found after
    # a look around and three explore steps.
    assert final.blackboard["ticks_localize"] == 2
    assert final.blackboard["ticks_look_around"] == 2
    assert final.blackboard["ticks_explore"] == 6
    assert final.blackboard["ticks_localize_after_explore"] == 6


def test_exploring_in_vain_fails_the_task(repo_root: Path) -> None:
    records = run(
        repo_root, everything_succeeds(localize="F", localize_after_look="F", localize_after_explore="F"), ticks=40
    )
    assert records[-1].root == "FAILURE"
    assert records[-1].blackboard["ticks_explore"] == 30  # num_attempts of explore_until_found
    assert "ticks_navigate" not in records[-1].blackboard


def test_a_moved_target_is_reacquired_then_approached_again(repo_root: Path) -> None:
    # Each approach finds its target gone (a human moved it); Reacquire finds it nearby, the next try works.
    records = run(repo_root, everything_succeeds(navigate="RFS"))
    final = records[-1]
    assert final.root == "SUCCESS"
    assert final.blackboard["ticks_reacquire"] == 2
    assert final.blackboard["ticks_navigate"] == 6
    assert "ticks_explore" not in final.blackboard


def test_when_reacquire_fails_the_robot_explores_again(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(navigate="FS", reacquire="F"))
    final = records[-1]
    assert final.root == "SUCCESS"
    assert final.blackboard["ticks_reacquire"] == 2
    # explore_again: a second AcquireTarget per approach, whose Localize succeeds at once.
    assert final.blackboard["ticks_localize"] == 4
    assert final.blackboard["ticks_navigate"] == 4


def test_a_failed_pickup_is_retried_after_reacquiring(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(pickup="FFS"))
    final = records[-1]
    assert final.root == "SUCCESS"
    assert final.blackboard["ticks_pickup"] == 3
    assert final.blackboard["ticks_reacquire_object"] == 2


def test_a_pickup_that_keeps_failing_fails_the_task_before_place(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(pickup="F"))
    final = records[-1]
    assert final.root == "FAILURE"
    assert final.blackboard["ticks_pickup"] == 3  # number_of_retries 2: three attempts
    assert "ticks_place" not in final.blackboard


def test_a_failed_place_is_retried_after_reacquiring_the_container(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(place="FS"))
    assert records[-1].root == "SUCCESS"
    assert records[-1].blackboard["ticks_reacquire_container"] == 1
    assert records[-1].blackboard["ticks_place"] == 2


def test_running_leaves_take_ticks_and_keep_the_tree_running(repo_root: Path) -> None:
    records = run(repo_root, everything_succeeds(navigate="RRRS"))
    assert [r.root for r in records[:3]] == ["RUNNING", "RUNNING", "RUNNING"]
    navigating = [name for name, status in records[0].statuses.items() if status == "RUNNING"]
    # "navigate" names a node in two subtree instances, so the trace reports each by its path.
    assert (
        navigating[-1] == "PickAndPlace/pick_and_place/fetch/fetch_sequence/pickup_with_recovery/"
        "approach_and_pick/navigate_to_object/approach/navigate"
    )
    assert len(records) == 7


def test_always_success_and_failure_replacements(repo_root: Path) -> None:
    rules = [{"type": "Pickup", "with": "AlwaysFailure"}]
    rules += [{"type": t, "with": "AlwaysSuccess"} for t in ("Localize", "Explore", "Navigate", "Reacquire", "Place")]
    rules += [{"type": "LookAround", "with": "AlwaysSuccess"}]
    records = tick_trace(repo_root / "trees/pick_and_place.xml", ticks=40, mock=rules)
    assert records[-1].root == "FAILURE"
    assert records[-1].statuses["pickup"] == "IDLE"


def test_the_first_matching_rule_wins_from_the_root_down(repo_root: Path) -> None:
    rules = [{"type": "*", "with": "AlwaysFailure"}]  # matches the root itself
    records = tick_trace(repo_root / "trees/pick_and_place.xml", mock=rules)
    assert [r.root for r in records] == ["FAILURE"]
    assert list(records[0].statuses) == ["pick_and_place"]


def test_rule_files_are_checked(tmp_path: Path) -> None:
    good = tmp_path / "rules.yaml"
    good.write_text("- {name: pickup, with: ScriptedStatus, pattern: ffs}\n- {type: 'Nav*', with: AlwaysSuccess}\n")
    rules = load_mock_rules(good)
    assert rules[0].pattern == "FFS" and rules[1].type == "Nav*"
    for text, words in (
        ("- {name: x, with: Sleep}\n", "'with' must be one of"),
        ("- {name: x, with: ScriptedStatus}\n", "needs a pattern"),
        ("- {name: x, with: ScriptedStatus, pattern: SQ}\n", "letters S, F and R"),
        ("- {with: AlwaysSuccess}\n", "needs a name or a type"),
        ("[unclosed\n", "malformed YAML"),
    ):
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(TreeFileError, match=words):
            load_mock_rules(bad)


def test_rules_keep_name_and_preconditions() -> None:
    xml = '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence name="s">'
    xml += '<Script code="go := false"/><Pickup name="p" query="x" target="{t}" _skipIf="!go"/>'
    xml += "</Sequence></BehaviorTree></root>"
    rules = parse_mock_rules([{"type": "Pickup", "with": "ScriptedStatus", "pattern": "F"}])
    records = tick_trace(xml, mock=rules)
    assert records[-1].root == "SUCCESS"
    assert "ticks_p" not in records[-1].blackboard
