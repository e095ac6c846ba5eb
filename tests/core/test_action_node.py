"""The skill leaf base: a leaf starts its work in its first tick, polls it, and always stops it.

`ActionNode` is dream-bt's `BtActionNode`: a leaf fills in hooks (start, poll, success, failure, stop, halt) and
the base runs the life cycle, turns a raised `LeafFailure` into FAILURE with a reason the tree can read from the
`error_code` port, and calls `stop_motion()` whichever way the leaf ends.
"""

from __future__ import annotations

from typing import Any

import pytest
from py_trees.common import Status
from py_trees.ports import PortInformation

from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.errors import TreeRuntimeError
from dream_bt.nodes.action_node import ERROR_CODE_PORT, ActionNode, LeafFailure, error_code_port
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import default_registry
from dream_bt.testing.leaf import leaf_library


class Motor:
    """A fake device that records what the leaf asked of it."""

    def __init__(self) -> None:
        self.calls: list[str] = []


class Drive(ActionNode):
    """Drive for `ticks` ticks; `fail_at` makes a tick fail with a reason."""

    INPUT_PORTS = {
        "ticks": PortInformation(data_type=int, default_value=3, description="ticks to drive"),
        "fail_at": PortInformation(data_type=int, default_value=-1, description="the tick that fails"),
    }
    OUTPUT_PORTS = {ERROR_CODE_PORT: error_code_port()}
    RESOURCES = ("motor",)

    def on_start(self) -> Status:
        self.motor: Motor = self.resource("motor")
        self.motor.calls.append("start")
        self.left = int(self.read("ticks"))
        self.tick_no = 0
        return Status.RUNNING

    def on_poll(self) -> Status:
        self.tick_no += 1
        if self.tick_no == self.read("fail_at"):
            self.fail("blocked", "something is in the way")
        if self.tick_no == 99:
            raise KeyError("a bug")
        self.left -= 1
        self.feedback(f"{self.left} ticks to go")
        return Status.SUCCESS if self.left <= 0 else Status.RUNNING

    def on_success(self) -> None:
        self.motor.calls.append("success")

    def on_failure(self, failure: LeafFailure) -> None:
        self.motor.calls.append(f"failure:{failure.reason}")

    def stop_motion(self) -> None:
        self.motor.calls.append("stop")

    def on_halt(self) -> None:
        self.motor.calls.append("halt")

    def failure_from(self, error: Exception) -> LeafFailure | None:
        if isinstance(error, ConnectionError):
            return LeafFailure("device", f"the motor is gone: {error}")
        return None


def build(xml: str, **resources: Any) -> BuiltTree:
    registry = default_registry()
    registry.register(Drive, origin="test")
    tree = build_tree(leaf_library(xml), registry, context=TreeContext(clock=SimulatedClock()))
    tree.setup(**resources)
    return tree


def run(tree: BuiltTree, ticks: int = 10) -> list[Status]:
    results = []
    for _ in range(ticks):
        results.append(tree.tick())
        if results[-1] in (Status.SUCCESS, Status.FAILURE):
            break
    return results


def test_the_leaf_starts_in_its_first_tick_polls_after_and_stops_when_it_succeeds() -> None:
    motor = Motor()
    tree = build('<Drive ticks="2" error_code="{why}"/>', motor=motor)
    assert run(tree) == [Status.RUNNING, Status.RUNNING, Status.SUCCESS]
    assert motor.calls == ["start", "success", "stop"]
    assert tree.blackboard()["why"] == ""  # success clears the reason
    assert tree.nodes[0].feedback_message == "0 ticks to go"
    tree.dispose()


def test_a_failure_carries_its_reason_to_the_error_code_port_and_the_feedback() -> None:
    motor = Motor()
    tree = build('<Drive ticks="5" fail_at="2" error_code="{why}"/>', motor=motor)
    assert run(tree)[-1] == Status.FAILURE
    leaf = tree.nodes[0]
    assert tree.blackboard()["why"] == "blocked"
    assert isinstance(leaf, Drive) and leaf.failure is not None and leaf.failure.reason == "blocked"
    assert leaf.feedback_message == "something is in the way"
    assert motor.calls == ["start", "failure:blocked", "stop"]
    tree.dispose()


def test_halting_a_running_leaf_stops_its_motion_and_runs_on_halt() -> None:
    motor = Motor()
    tree = build('<Drive ticks="5"/>', motor=motor)
    assert run(tree, ticks=2) == [Status.RUNNING, Status.RUNNING]
    tree.halt()
    assert motor.calls == ["start", "stop", "halt"]
    tree.halt()  # halting an idle leaf does nothing more
    assert motor.calls == ["start", "stop", "halt"]
    tree.dispose()


def test_a_restarted_leaf_starts_afresh() -> None:
    motor = Motor()
    tree = build('<Drive ticks="1" fail_at="1"/>', motor=motor)
    assert run(tree)[-1] == Status.FAILURE
    assert run(tree)[-1] == Status.FAILURE  # the tree reset it: on_start runs again, the old failure is gone
    assert motor.calls == ["start", "failure:blocked", "stop"] * 2
    tree.dispose()


def test_an_exception_the_leaf_knows_is_a_failure_and_a_bug_propagates() -> None:
    class Flaky(Drive):
        def on_poll(self) -> Status:
            raise ConnectionError("no reply")

    registry = default_registry()
    registry.register(Flaky, origin="test")
    tree = build_tree(leaf_library('<Flaky error_code="{why}"/>'), registry)
    tree.setup(motor=Motor())
    assert run(tree)[-1] == Status.FAILURE
    assert tree.blackboard()["why"] == "device"
    tree.dispose()

    buggy = build('<Drive ticks="200"/>', motor=Motor())
    buggy.tick()
    for _ in range(98):
        buggy.tick()
    with pytest.raises(KeyError, match="a bug"):
        buggy.tick()
    buggy.dispose()


def test_setup_without_a_resource_the_leaf_needs_names_the_leaf_and_the_resource() -> None:
    with pytest.raises(TreeRuntimeError, match=r"Drive needs the resources motor at setup \(given: none\)"):
        build("<Drive/>")


def test_reasons_come_from_one_vocabulary() -> None:
    with pytest.raises(ValueError, match="unknown failure reason 'oops'"):
        LeafFailure("oops", "no such reason")
