"""The runner always leaves the robot stopped: a fault injected at each point of the tick cycle.

Every injection point (the clock, the step hook, a leaf's update and terminate, a postcondition script, the
event log, the live view, and ``on_stop`` itself) must end the same way: the running leaf got
``terminate(INVALID)``, ``on_stop`` was called once, ``result.json`` names the cause, and the exit status is
the documented one (``dream_bt.exit_status.ExitStatus``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from py_trees.common import Status

from dream_bt.blackboard import ScopeEnvironment
from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.eventlog import EventLog
from dream_bt.exit_status import ExitStatus
from dream_bt.liveview import LiveView
from dream_bt.nodes.base import BTAction, BTNode, TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner
from dream_bt.testing import library_from_source

LOG: list[str] = []


class Drive(BTAction):
    """Moves 'hardware' until halted; records its stop."""

    BT_ID = "Drive"

    def update(self) -> Status:
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            LOG.append(f"{self.name} stopped")


class CrashingDrive(Drive):
    """Runs for two ticks, then its update raises (a driver exception)."""

    BT_ID = "CrashingDrive"

    def initialise(self) -> None:
        self.updates = 0

    def update(self) -> Status:
        self.updates += 1
        if self.updates == 3:
            raise RuntimeError("the base driver lost its connection")
        return Status.RUNNING


class BadBrakes(Drive):
    """Runs until halted, and then its terminate raises."""

    BT_ID = "BadBrakes"

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            LOG.append(f"{self.name} tried to stop")
            raise RuntimeError("the brake relay did not answer")


def build(body: str, clock: SimulatedClock | None = None) -> BuiltTree:
    registry = default_registry()
    for leaf in (Drive, CrashingDrive, BadBrakes):
        registry.register(leaf, origin="test")
    library = library_from_source(f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>')
    return build_tree(library, registry, context=TreeContext(clock=clock or SimulatedClock()))


DRIVING = '<Sequence name="s"><Drive name="drive"/></Sequence>'


def run(tree: BuiltTree, tmp_path: Path, **options: Any) -> tuple[Any, dict[str, Any], list[str]]:
    """Run with a recording on_stop; return the result, result.json and the stop calls."""
    LOG.clear()
    stops: list[str] = []
    options.setdefault("on_stop", stops.append)
    options.setdefault("max_time_s", 5.0)
    result = Runner(tree, result_dir=tmp_path, **options).run()
    saved = json.loads((tmp_path / "result.json").read_text())
    return result, saved, stops


def at_tick(n: int, action: Callable[[], None]) -> Callable[[float], None]:
    """A step hook that calls ``action`` before tick ``n``."""
    count = 0

    def step(dt: float) -> None:
        nonlocal count
        count += 1
        if count == n:
            action()

    return step


def assert_stopped_with(result: Any, saved: dict[str, Any], stops: list[str], cause: str, code: int) -> None:
    assert "drive stopped" in LOG  # the running leaf got terminate(INVALID)
    assert len(stops) == 1  # on_stop, once
    assert saved["status"] == result.status == "ERROR"
    assert saved["cause"] == cause and saved["reason"] == result.reason
    assert result.exit_code == code


class BrokenClock(SimulatedClock):
    def now(self) -> float:
        if super().now() >= 0.2:
            raise OSError("the clock source vanished")
        return super().now()


def test_a_clock_that_raises(tmp_path: Path) -> None:
    result, saved, stops = run(build(DRIVING, BrokenClock()), tmp_path)
    assert_stopped_with(result, saved, stops, "clock", ExitStatus.FAILURE)
    assert "the clock raised OSError: the clock source vanished" in saved["reason"]
    assert saved["robot_time_s"] == pytest.approx(0.1)  # the last time it gave


def test_a_step_hook_that_raises(tmp_path: Path) -> None:
    def fail() -> None:
        raise ValueError("the simulator diverged")

    result, saved, stops = run(build(DRIVING), tmp_path, step=at_tick(3, fail))
    assert_stopped_with(result, saved, stops, "step", ExitStatus.FAILURE)
    assert saved["ticks"] == 3 and "the simulator diverged" in saved["reason"]


def test_a_leaf_that_raises_in_update(tmp_path: Path) -> None:
    tree = build('<Parallel name="p" success_count="2"><Drive name="drive"/><CrashingDrive name="base"/></Parallel>')
    result, saved, stops = run(tree, tmp_path)
    assert_stopped_with(result, saved, stops, "leaf", ExitStatus.FAILURE)
    assert saved["failed_node"] == "T/p/base"  # found in the traceback
    assert "base stopped" in LOG  # the leaf that raised is halted too
    assert "RuntimeError: the base driver lost its connection" in saved["reason"]


def test_a_leaf_that_raises_in_terminate_does_not_keep_the_others_running(tmp_path: Path) -> None:
    tree = build('<Parallel name="p" success_count="2"><BadBrakes name="brakes"/><Drive name="drive"/></Parallel>')
    LOG.clear()
    stops: list[str] = []
    runner = Runner(tree, on_stop=stops.append, result_dir=tmp_path)
    runner.step = at_tick(3, lambda: runner.request_stop("SIGINT"))
    result = runner.run()
    saved = json.loads((tmp_path / "result.json").read_text())
    assert "brakes tried to stop" in LOG
    assert_stopped_with(result, saved, stops, "halt", ExitStatus.FAILURE)
    assert saved["reason"].startswith("interrupted by SIGINT; then halting the tree failed")
    assert any("brake relay" in e for e in saved["errors"])


def test_a_postcondition_script_error_is_bad_input_as_under_tick(tmp_path: Path) -> None:
    tree = build(
        '<Parallel name="p" success_count="2"><Drive name="drive"/>'
        '<ScriptedStatus name="check" pattern="RS" _onSuccess="y := missing + 1"/></Parallel>'
    )
    result, saved, stops = run(tree, tmp_path)
    assert_stopped_with(result, saved, stops, "tree", ExitStatus.BAD_INPUT)
    assert saved["failed_node"] == "T/p/check" and "_onSuccess script" in saved["reason"]


class BrokenLog(EventLog):
    """Every write from the second tick on raises (the disk is full)."""

    def write(self, event: dict[str, Any]) -> None:
        if self.tick >= 2:
            raise OSError(28, "No space left on device")
        super().write(event)


def test_an_event_log_that_raises_on_write(tmp_path: Path) -> None:
    result, saved, stops = run(build(DRIVING), tmp_path, event_log=BrokenLog(tmp_path / "events.jsonl"))
    assert_stopped_with(result, saved, stops, "event log", ExitStatus.FAILURE)
    assert "No space left on device" in saved["reason"]


class BrokenView(LiveView):
    def __init__(self, fail_in: str) -> None:
        super().__init__(default_registry(), interactive=False)
        self.fail_in = fail_in
        self.ticks = 0

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        if self.fail_in == "update" and tick == 2:
            raise UnicodeEncodeError("ascii", "→", 0, 1, "the terminal cannot show it")

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        if self.fail_in == "on_status":
            raise BrokenPipeError("the terminal went away")


@pytest.mark.parametrize("fail_in", ["update", "on_status"])
def test_a_live_view_that_raises(tmp_path: Path, fail_in: str) -> None:
    result, saved, stops = run(build(DRIVING), tmp_path, live=BrokenView(fail_in))
    assert_stopped_with(result, saved, stops, "live view", ExitStatus.FAILURE)


def test_an_on_stop_that_raises_still_writes_the_result(tmp_path: Path) -> None:
    def broken_stop(reason: str) -> None:
        LOG.append("on_stop")
        raise ConnectionError("the arm controller is unreachable")

    tree = build(DRIVING)
    result, saved, _ = run(tree, tmp_path, on_stop=broken_stop, step=at_tick(2, lambda: None), max_time_s=0.3)
    assert LOG == ["drive stopped", "on_stop"]
    assert saved["status"] == "ERROR" and saved["cause"] == "on_stop"
    assert saved["reason"].startswith("no result after 0.3 s of robot time; then stopping the robot failed")
    assert result.exit_code == ExitStatus.FAILURE


def test_a_run_whose_live_view_breaks_keeps_the_event_log_of_the_halt(tmp_path: Path) -> None:
    log = EventLog(tmp_path / "events.jsonl")
    run(build(DRIVING), tmp_path, live=BrokenView("update"), event_log=log)
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert ("T/s/drive", "RUNNING", "IDLE") in [(e["node"], e["from"], e["to"]) for e in events if "node" in e]
    fault = next(e for e in events if e.get("message") == "fault")
    assert fault["cause"] == "live view" and "Traceback" in fault["traceback"]
    assert events[-1]["event"] == "result" and events[-1]["cause"] == "live view"


def test_a_skipped_root_has_not_completed_and_is_ticked_again(tmp_path: Path) -> None:
    tree = build('<Sequence name="s" _skipIf="!ready"><AlwaysSuccess name="go"/></Sequence>')
    env = ScopeEnvironment(tree.scope)
    env.set("ready", False)
    _, saved, stops = run(tree, tmp_path, step=at_tick(3, lambda: env.set("ready", True)))
    assert (saved["status"], saved["ticks"]) == ("SUCCESS", 3)
    assert stops == []


def test_a_system_exit_mid_run_still_stops_and_writes_the_result_then_goes_on(tmp_path: Path) -> None:
    def leave() -> None:
        raise SystemExit(3)

    LOG.clear()
    stops: list[str] = []
    runner = Runner(build(DRIVING), on_stop=stops.append, result_dir=tmp_path, step=at_tick(2, leave))
    with pytest.raises(SystemExit):
        runner.run()
    saved = json.loads((tmp_path / "result.json").read_text())
    assert "drive stopped" in LOG and len(stops) == 1
    assert (saved["status"], saved["cause"]) == ("ERROR", "runner") and "SystemExit" in saved["reason"]
