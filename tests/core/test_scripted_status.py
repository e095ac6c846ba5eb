"""ScriptedStatus: the pattern, the counters, the cursor, halting."""

from __future__ import annotations

from dream_bt.testing import tick_trace


def tree(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>'


def test_pattern_statuses_in_turn_and_the_tick_counter() -> None:
    records = tick_trace(tree('<ScriptedStatus name="A" pattern="RRS"/>'))
    assert [r.root for r in records] == ["RUNNING", "RUNNING", "SUCCESS"]
    assert [r.blackboard["ticks_A"] for r in records] == [1, 2, 3]


def test_the_cursor_survives_completion() -> None:
    # Repeat ticks the leaf again after each success: S, then F ends it.
    records = tick_trace(tree('<Repeat name="rep" num_cycles="5"><ScriptedStatus name="A" pattern="SF"/></Repeat>'))
    assert [r.root for r in records] == ["RUNNING", "FAILURE"]
    assert records[-1].blackboard["ticks_A"] == 2


def test_a_halt_while_running_is_counted_and_rewinds_the_cursor() -> None:
    body = (
        '<ReactiveSequence name="rs"><ScriptedStatus name="gate" pattern="SF"/>'
        '<ScriptedStatus name="A" pattern="RS"/></ReactiveSequence>'
    )
    records = tick_trace(tree(body))
    assert records[0].statuses["A"] == "RUNNING"
    assert records[1].root == "FAILURE"
    assert records[1].blackboard["halted_A"] == 1
    assert records[1].statuses["A"] == "IDLE"


def test_a_precondition_decides_without_counting() -> None:
    records = tick_trace(tree('<ScriptedStatus name="A" pattern="F" _successIf="true"/>'))
    assert records[-1].root == "SUCCESS"
    assert "ticks_A" not in records[-1].blackboard


def test_names_inside_subtrees_count_in_the_root_blackboard() -> None:
    body = '<SubTree ID="Sub"/></BehaviorTree><BehaviorTree ID="Sub"><ScriptedStatus name="inner" pattern="S"/>'
    xml = f'<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">{body}</BehaviorTree></root>'
    assert tick_trace(xml)[-1].blackboard == {"ticks_inner": 1}
