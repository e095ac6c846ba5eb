"""BehaviorTree.CPP 4.10 conformance that a tick-by-tick trace cannot express: errors, and typed values.

The traces in ``tests/core/traces`` give the status of every node after every tick; these tests cover what
stops a tree instead (BT.CPP throws; dream-bt raises an error that names the node, the file and the line)
and how a literal SubTree port is typed when nodes of the subtree read it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dream_bt.errors import TreeRuntimeError
from dream_bt.testing import tick_trace

SKIPPED_CONDITION = """<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence name="S">
      <{node} name="Choose">
        <ScriptedStatus name="C" pattern="S" _skipIf="true"/>
        <ScriptedStatus name="T" pattern="S"/>
        <ScriptedStatus name="E" pattern="S"/>
      </{node}>
    </Sequence>
  </BehaviorTree>
</root>
"""


@pytest.mark.parametrize("node", ["IfThenElse", "WhileDoElse"])
def test_a_skipped_condition_stops_the_tree_with_an_error_naming_the_node(node: str, tmp_path: Path) -> None:
    # BT.CPP: IfThenElseNode throws "Something unexpected happened"; WhileDoElseNode returns IDLE, which the
    # parent Sequence rejects ("A children should not return IDLE"). Either way the tree does not go on.
    tree_file = tmp_path / "choose.xml"
    tree_file.write_text(SKIPPED_CONDITION.format(node=node))
    with pytest.raises(TreeRuntimeError) as raised:
        tick_trace(tree_file, ticks=3)
    error = raised.value
    assert error.node_path == "Main/S/Choose"
    assert str(error).startswith(f"{tree_file}:4: node Main/S/Choose: ")
    assert f"{node}'s condition 'C'" in str(error) and "skipped" in str(error)
    assert "\n" not in str(error)


@pytest.mark.parametrize("node", ["IfThenElse", "WhileDoElse"])
def test_a_condition_that_is_not_skipped_still_chooses_a_branch(node: str) -> None:
    records = tick_trace(SKIPPED_CONDITION.format(node=node).replace(' _skipIf="true"', ""), ticks=3)
    assert [r.root for r in records] == ["SUCCESS"]
    assert records[0].blackboard == {"ticks_C": 1, "ticks_T": 1}


def test_a_typed_port_inside_a_subtree_reads_a_literal_by_its_type() -> None:
    # n="3" is an int in the subtree: an int port reads it as it is, a string port (code) gets its text "1".
    records = tick_trace(
        """<root BTCPP_format="4" main_tree_to_execute="Main">
          <BehaviorTree ID="Main"><SubTree name="ST" ID="Sub" n="3" label="2.5" c="1" r="{out}"/></BehaviorTree>
          <BehaviorTree ID="Sub">
            <Sequence name="Q">
              <Repeat name="Rp" num_cycles="{n}"><ScriptedStatus name="A" pattern="S"/></Repeat>
              <SetBlackboard name="Copy" output_key="r" value="{label}"/>
              <ScriptCondition name="Check" code="r == 2.5"/>
              <ScriptCondition name="Text" code="{c}"/>
            </Sequence>
          </BehaviorTree>
        </root>""",
        ticks=6,
    )
    # One cycle per tick (BT.CPP's wake-up return), three cycles, then the copy and the check.
    assert [r.root for r in records] == ["RUNNING", "RUNNING", "SUCCESS"]
    assert records[-1].blackboard == {"out": 2.5, "ticks_A": 3}
