"""The run's summary is read back from its event log: stages, their attempts and times, and the relocations."""

from __future__ import annotations

import json
from pathlib import Path

from dream_bt.app.summary import read_stages, summarize

NAV = "T/fetch/approach_and_pick/navigate_to_object/approach/navigate"
PICK = "T/fetch/approach_and_pick/pickup"
FIND = "T/fetch/find_again/reacquire"


def status(t: float, node: str, leaf: str, before: str, after: str, feedback: str = "") -> dict[str, object]:
    return {"event": "status", "t": t, "node": node, "id": leaf, "from": before, "to": after, "feedback": feedback}


EVENTS = [
    status(1.0, NAV, "Navigate", "IDLE", "RUNNING"),
    status(20.0, NAV, "Navigate", "RUNNING", "FAILURE", "orange is no longer there"),
    status(20.0, NAV, "Navigate", "FAILURE", "IDLE"),
    status(20.0, FIND, "Reacquire", "IDLE", "RUNNING"),
    status(30.0, FIND, "Reacquire", "RUNNING", "SUCCESS", "found orange 1.3 m from the cache"),
    status(30.0, NAV, "Navigate", "IDLE", "RUNNING"),
    status(45.0, NAV, "Navigate", "RUNNING", "SUCCESS", "docked"),
    status(45.0, PICK, "Pickup", "IDLE", "RUNNING"),
    status(70.0, PICK, "Pickup", "RUNNING", "SUCCESS", "orange in the basket"),
]


def test_a_stage_counts_its_attempts_and_the_robot_time_of_all_of_them() -> None:
    nav, pick = read_stages(EVENTS)
    assert (nav.label, nav.attempts, nav.successes, nav.time_s, nav.last) == (
        "Navigate (navigate_to_object)",
        2,
        1,
        34.0,
        "docked",
    )
    assert (pick.label, pick.attempts, pick.succeeded, pick.time_s) == ("Pickup (approach_and_pick)", 1, True, 25.0)


def test_a_relocation_is_matched_to_the_stage_that_noticed_it_and_the_search_that_found_it(tmp_path: Path) -> None:
    (tmp_path / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in EVENTS))
    moved = [{"time_s": 12.0, "description": "orange from table_1 to counter_1"}]
    summary = summarize(tmp_path, moved, {NAV: {"replans": 3, "plans": 4}})
    (note,) = summary.relocations
    assert note.noticed == "t=20.0 s navigate: orange is no longer there"
    assert note.found_again == "t=30.0 s reacquire: found orange 1.3 m from the cache"
    assert summary.replans == 3
    # A relocation after everything the log holds was neither noticed nor handled: the summary says so.
    late = summarize(tmp_path, [{"time_s": 80.0, "description": "orange again"}]).relocations[0]
    assert (late.noticed, late.found_again) == ("", "")


def test_the_printed_summary_ends_with_what_the_tree_holds_and_where_the_logs_are(tmp_path: Path) -> None:
    import io

    from dream_bt.app.summary import print_summary

    (tmp_path / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in EVENTS))
    summary = summarize(tmp_path, targets={"object_target": "tennis ball at (1.00, 2.00, 0.40)"})
    out = io.StringIO()
    print_summary(summary, out)
    lines = out.getvalue().splitlines()
    assert lines[0].split() == ["stage", "result", "attempts", "time"]
    assert lines[1].split() == ["Navigate", "(navigate_to_object)", "success", "2", "34.0", "s"]
    assert lines[-2:] == ["object_target: tennis ball at (1.00, 2.00, 0.40)", f"replans: 0; logs in {tmp_path}"]
    assert summary.to_dict()["targets"] == {"object_target": "tennis ball at (1.00, 2.00, 0.40)"}
