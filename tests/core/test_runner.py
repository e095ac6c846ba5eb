"""The runner: rate, result, event log, and the halt path (a leaf that moves hardware is stopped)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

from cli_helpers import cli_env, write_skill_rules  # type: ignore[import-not-found]
from py_trees.common import Status

from dream_bt.builder import build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.eventlog import EventLog
from dream_bt.nodes.base import BTAction, TreeContext
from dream_bt.registry import default_registry
from dream_bt.runner import Runner, write_result
from dream_bt.testing import library_from_source


class FakeDrive(BTAction):
    """A leaf that 'moves hardware' until halted, recording what happened to it."""

    BT_ID = "FakeDrive"
    log: list[str] = []

    def initialise(self) -> None:
        FakeDrive.log.append("start")

    def update(self) -> Status:
        self.feedback_message = "driving"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            FakeDrive.log.append("motors stopped")


def tree_with(body: str, clock: SimulatedClock | None = None):  # type: ignore[no-untyped-def]
    registry = default_registry()
    registry.register(FakeDrive, origin="test")
    library = library_from_source(f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>')
    return build_tree(library, registry, context=TreeContext(clock=clock or SimulatedClock()))


def test_a_succeeding_tree_ends_with_success_and_a_complete_log(tmp_path: Path) -> None:
    tree = tree_with('<Sequence name="s"><Sleep name="wait" msec="300"/><AlwaysSuccess name="done"/></Sequence>')
    log = EventLog(tmp_path / "events.jsonl")
    result = Runner(tree, rate_hz=10, event_log=log).run()
    assert result.status == "SUCCESS" and result.exit_code == 0
    assert result.ticks == 4  # t = 0, 0.1, 0.2, 0.3 s
    assert result.robot_time_s == 0.3
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert events[0]["event"] == "tree"
    assert [n["path"] for n in events[0]["nodes"]] == ["T/s", "T/s/wait", "T/s/done"]
    changes = [(e["node"], e["from"], e["to"]) for e in events if e["event"] == "status"]
    assert ("T/s/wait", "IDLE", "RUNNING") in changes
    assert ("T/s/done", "IDLE", "SUCCESS") in changes
    assert ("T/s/done", "SUCCESS", "IDLE") in changes  # the reset is on record too
    assert events[-1]["event"] == "result" and events[-1]["status"] == "SUCCESS"


def test_a_failure_names_the_leaf_that_failed_and_why(tmp_path: Path) -> None:
    tree = tree_with(
        '<Fallback name="f"><ScriptedStatus name="first" pattern="F"/>'
        '<Sequence name="s"><ScriptedStatus name="grasp" pattern="F"/></Sequence></Fallback>'
    )
    result = Runner(tree, event_log=EventLog(tmp_path / "e.jsonl")).run()
    assert result.status == "FAILURE" and result.exit_code == 1
    assert result.failed_node == "T/f/s/grasp"
    assert "pattern F" in result.reason
    write_result(result, tmp_path)
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["failed_node"] == "T/f/s/grasp"


def test_stopping_halts_running_leaves_and_stops_the_robot() -> None:
    FakeDrive.log = []
    tree = tree_with('<Sequence name="s"><FakeDrive name="drive"/></Sequence>')
    stops: list[str] = []
    runner = Runner(tree, on_stop=stops.append)
    ticks = 0

    def step(dt: float) -> None:
        nonlocal ticks
        ticks += 1
        if ticks == 3:
            runner.request_stop("SIGINT")

    runner.step = step
    result = runner.run()
    assert result.status == "INTERRUPTED" and result.exit_code == 130
    assert FakeDrive.log == ["start", "motors stopped"]
    assert stops == ["interrupted by SIGINT"]
    assert tree.node_statuses() == {"T/s": "IDLE", "T/s/drive": "IDLE"}


def test_a_fault_mid_task_stops_safely_and_reports_it() -> None:
    FakeDrive.log = []
    tree = tree_with(
        '<ReactiveSequence name="r"><Script name="check" code="x + 1"/><FakeDrive name="d"/></ReactiveSequence>'
    )
    stops: list[str] = []
    result = Runner(tree, on_stop=stops.append).run()
    assert result.status == "ERROR"
    assert "x" in result.reason and result.failed_node == "T/r/check"
    assert stops  # the robot was told to stop


def test_running_out_of_time_is_a_timeout() -> None:
    FakeDrive.log = []
    tree = tree_with('<FakeDrive name="d"/>')
    result = Runner(tree, max_time_s=1.0).run()
    assert result.status == "TIMEOUT"
    assert FakeDrive.log == ["start", "motors stopped"]


def test_signals_from_another_thread_are_not_needed_for_the_runner_in_a_thread() -> None:
    # Outside the main thread the runner cannot install signal handlers; it still runs and can be stopped.
    FakeDrive.log = []
    tree = tree_with('<FakeDrive name="d"/>')
    runner = Runner(tree, max_time_s=100.0)
    results = []
    thread = threading.Thread(target=lambda: results.append(runner.run()))
    runner.request_stop("test")
    thread.start()
    thread.join(10)
    assert results[0].status == "INTERRUPTED"


def test_ctrl_c_on_the_cli_exits_130_with_the_log_flushed(tmp_path: Path, repo_root: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml", Localize="R")
    run_dir = tmp_path / "run"
    env = {**cli_env(), "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dream_bt.app",
            "run",
            "put the orange into the green bowl",
            "--mock",
            str(rules),
            "--run-dir",
            str(run_dir),
            "--backend",
            "none",
            "--rate",
            "10",
            "--realtime",
        ],
        cwd=repo_root,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    events = run_dir / "events.jsonl"
    deadline = 30.0
    import time

    start = time.monotonic()
    while time.monotonic() - start < deadline:
        if events.exists() and '"event": "tick"' in events.read_text():
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _out, err = process.communicate(timeout=30)
    assert process.returncode == 130, err
    lines = [json.loads(line) for line in events.read_text().splitlines()]
    assert lines[-1]["event"] == "result" and lines[-1]["status"] == "INTERRUPTED"
    assert any(e["event"] == "status" and e["to"] == "IDLE" and e["from"] == "RUNNING" for e in lines)
    assert json.loads((run_dir / "result.json").read_text())["status"] == "INTERRUPTED"
    assert "INTERRUPTED" in err


def test_sigterm_halts_the_tree_like_ctrl_c() -> None:
    FakeDrive.log = []
    tree = tree_with('<FakeDrive name="d"/>')
    runner = Runner(tree, max_time_s=100.0)
    ticks = 0

    def step(dt: float) -> None:
        nonlocal ticks
        ticks += 1
        if ticks == 2:
            os.kill(os.getpid(), signal.SIGTERM)

    runner.step = step
    before = signal.getsignal(signal.SIGTERM)
    result = runner.run()
    assert result.status == "INTERRUPTED" and result.reason == "interrupted by SIGTERM"
    assert FakeDrive.log == ["start", "motors stopped"]
    assert signal.getsignal(signal.SIGTERM) == before  # the handler is given back


def test_the_live_view_redraws_the_tree_with_statuses_on_a_terminal() -> None:
    import io

    from dream_bt.liveview import LiveView

    FakeDrive.log = []
    tree = tree_with('<Sequence name="s"><AlwaysSuccess name="a"/><FakeDrive name="drive"/></Sequence>')
    screen = io.StringIO()
    live = LiveView(default_registry(), stream=screen, interactive=True)
    Runner(tree, max_time_s=0.3, live=live).run()
    frames = screen.getvalue().split("\x1b[H\x1b[2J")
    assert len(frames) >= 3
    assert '[*] FakeDrive "drive"  -- driving' in frames[1]
    assert '[*] Sequence "s"' in frames[1]


def test_without_a_terminal_the_live_view_prints_one_line_per_change() -> None:
    import io

    from dream_bt.liveview import LiveView

    tree = tree_with('<Sequence name="s"><Sleep name="nap" msec="100"/></Sequence>')
    out = io.StringIO()
    Runner(tree, live=LiveView(default_registry(), stream=out, interactive=False)).run()
    lines = out.getvalue().splitlines()
    assert lines[0] == "t=    0.00s  T/s: IDLE -> RUNNING"
    assert "t=    0.10s  T/s/nap: RUNNING -> SUCCESS" in lines


def test_the_compact_view_shows_the_running_branch_and_the_leaves_that_ended() -> None:
    import io

    from dream_bt.liveview import CompactLiveView

    FakeDrive.log = []
    tree = tree_with('<Sequence name="s"><AlwaysSuccess name="a"/><FakeDrive name="drive"/></Sequence>')
    screen = io.StringIO()
    Runner(tree, max_time_s=0.3, live=CompactLiveView(stream=screen, interactive=True)).run()
    frame = screen.getvalue().split("\x1b[H\x1b[2J")[2]
    assert frame.splitlines()[1:3] == ["s > drive", "    driving"]  # the branch, then the leaf's feedback
    assert "  t=    0.0s  a SUCCESS" in frame  # what ended, not every transition of the Sequence
    assert "Sequence" not in frame and "IDLE" not in frame


def test_without_a_terminal_the_compact_view_says_when_leaves_start_and_end_and_what_they_say() -> None:
    import io

    from dream_bt.liveview import CompactLiveView

    FakeDrive.log = []
    tree = tree_with('<Sequence name="s"><FakeDrive name="drive"/></Sequence>')
    out = io.StringIO()
    Runner(tree, max_time_s=12.0, live=CompactLiveView(stream=out, interactive=False, feedback_every_s=5.0)).run()
    lines = out.getvalue().splitlines()
    # the same feedback is said once, not at every tick; a leaf halted at the time limit ends without a line
    assert lines == ["t=    0.0s  drive started (T/s/drive) -- driving"]


def test_leaves_receive_their_resources_at_setup() -> None:
    seen: dict[str, object] = {}

    class NeedsRobot(BTAction):
        BT_ID = "NeedsRobot"

        def setup(self, **kwargs: object) -> None:
            seen.update(kwargs)

        def update(self) -> Status:
            return Status.SUCCESS

    registry = default_registry()
    registry.register(NeedsRobot, origin="test")
    library = library_from_source(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><NeedsRobot/></Sequence></BehaviorTree></root>'
    )
    tree = build_tree(library, registry)
    robot, memory = object(), object()
    tree.setup(robot=robot, memory=memory)
    assert seen["robot"] is robot and seen["memory"] is memory
    assert tree.tick() == Status.SUCCESS
