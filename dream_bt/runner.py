"""The runner: tick a built tree at a set rate of robot time until it completes, and stop safely otherwise.

* The clock is simulated (the simulator, tests: robot time advances one period per tick, as fast as the
  machine goes) or the wall clock (a real robot: the runner sleeps to keep the rate).
* Ctrl-C or SIGTERM halts the tree: every running leaf's ``terminate(INVALID)`` runs (a leaf that moves
  hardware stops it there), then the ``on_stop`` callback stops the robot, the event log is flushed and
  the result says ``INTERRUPTED`` (exit status 130).
* A fault inside a node (a script error, a driver exception) is handled the same way, with ``ERROR``.
* Every status change goes to the event log; ``result.json`` says how the run ended and which node failed.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any, TextIO

from dream_bt.builder import BuiltTree
from dream_bt.clock import SimulatedClock, WallClock
from dream_bt.errors import TreeRuntimeError
from dream_bt.eventlog import EventLog
from dream_bt.liveview import LiveView
from dream_bt.nodes.base import SKIPPED, Status, status_name

#: Exit statuses of ``dream-bt run`` / ``dream-bt tick``.
EXIT_SUCCESS, EXIT_FAILURE, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


@dataclass
class RunResult:
    """How a run ended.

    ``status`` is SUCCESS, FAILURE, INTERRUPTED, ERROR or TIMEOUT; ``failed_node`` / ``reason`` say which
    node failed and why (its feedback message or the error).
    """

    status: str
    reason: str = ""
    failed_node: str | None = None
    ticks: int = 0
    robot_time_s: float = 0.0
    wall_time_s: float = 0.0
    tree: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def exit_code(self) -> int:
        """The process exit status for this result."""
        if self.status == "SUCCESS":
            return EXIT_SUCCESS
        if self.status == "INTERRUPTED":
            return EXIT_INTERRUPTED
        return EXIT_FAILURE

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-able dict."""
        return asdict(self)


class Runner:
    """Tick a tree until it completes, is interrupted, faults or runs out of time.

    Args:
        tree: the built tree (its context's clock decides simulated or wall-clock time).
        rate_hz: ticks per second of robot time (the paper's control loop runs at 10 Hz here).
        max_time_s: robot-time limit; the run ends as TIMEOUT after it.
        event_log: where status changes go.
        step: called before each tick with the robot time passed since the previous call (0 before the first
            tick), to bring a simulator to the tick's time and integrate perception.
        on_stop: called once when the run ends for any reason but success, after the tree is halted:
            stop the base and the arm here.
        live: a live terminal view, or ``None``.
        realtime: with a simulated clock, still pace the ticks to the wall clock (to watch a simulated run).
    """

    def __init__(
        self,
        tree: BuiltTree,
        *,
        rate_hz: float = 10.0,
        max_time_s: float = 600.0,
        event_log: EventLog | None = None,
        step: Callable[[float], None] | None = None,
        on_stop: Callable[[str], None] | None = None,
        live: LiveView | None = None,
        realtime: bool = False,
    ) -> None:
        if rate_hz <= 0:
            raise ValueError(f"the tick rate must be positive, not {rate_hz} Hz")
        self.tree = tree
        self.period = 1.0 / rate_hz
        self.max_time_s = max_time_s
        self.event_log = event_log or EventLog()
        self.step = step
        self.on_stop = on_stop
        self.live = live
        self.realtime = realtime
        self._stop_signal: str | None = None
        self.event_log.attach(tree)
        if live is not None:
            live.start(tree)

    def request_stop(self, reason: str = "stop requested") -> None:
        """Ask the loop to halt the tree before its next tick (what the signal handlers do)."""
        self._stop_signal = reason

    def _handle_signal(self, signum: int, frame: FrameType | None) -> None:
        self.request_stop(signal.Signals(signum).name)

    def run(self) -> RunResult:
        """Tick until the root completes; always leaves the tree halted and the log flushed."""
        clock = self.tree.context.clock
        simulated = isinstance(clock, SimulatedClock)
        previous = {}
        for signum in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(ValueError):  # not the main thread: signals stay with the caller
                previous[signum] = signal.signal(signum, self._handle_signal)
        wall_start = time.monotonic()
        stepped_to = clock.now()
        ticks = 0
        result: RunResult | None = None
        try:
            while result is None:
                if self._stop_signal is not None:
                    result = self._stop("INTERRUPTED", f"interrupted by {self._stop_signal}")
                    break
                if clock.now() >= self.max_time_s:
                    result = self._stop("TIMEOUT", f"no result after {self.max_time_s:g} s of robot time")
                    break
                ticks += 1
                self.event_log.begin_tick(ticks, clock.now())
                tick_started = time.monotonic()
                try:
                    if self.step is not None:
                        now = clock.now()
                        self.step(now - stepped_to)
                        stepped_to = now
                    status = self.tree.tick()
                except KeyboardInterrupt:
                    result = self._stop("INTERRUPTED", "interrupted by SIGINT")
                    break
                except Exception as exc:  # a fault mid-task: stop safely and say why
                    node = exc.node_path if isinstance(exc, TreeRuntimeError) else None
                    self.event_log.note("fault", error=str(exc), traceback=traceback.format_exc())
                    result = self._stop("ERROR", str(exc), failed_node=node)
                    break
                root = "SKIPPED" if status == SKIPPED else status_name(status)
                self.event_log.end_tick(root)
                if self.live is not None:
                    self.live.update(self.tree, clock.now(), ticks)
                if status in (Status.SUCCESS, Status.FAILURE) or status == SKIPPED:
                    result = self._finish(root)
                    break
                if simulated:
                    assert isinstance(clock, SimulatedClock)
                    clock.advance(self.period)
                if not simulated or self.realtime:
                    time.sleep(max(0.0, self.period - (time.monotonic() - tick_started)))
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        result.ticks = ticks
        result.robot_time_s = round(clock.now(), 6)
        result.wall_time_s = round(time.monotonic() - wall_start, 6)
        result.tree = self.tree.tree_id
        self.event_log.write({"event": "result", **result.to_dict()})
        self.event_log.close()
        if self.live is not None:
            self.live.close(self.tree, result)
        return result

    def _finish(self, root: str) -> RunResult:
        if root == "SUCCESS":
            return RunResult("SUCCESS", "the tree succeeded")
        failure = self.event_log.last_failure()
        self._halt_robot(f"the tree ended with {root}")
        if failure is None:
            return RunResult("FAILURE", f"the tree ended with {root}")
        reason = failure.get("feedback") or f"{failure['id']} failed"
        return RunResult("FAILURE", reason, failure["node"])

    def _stop(self, status: str, reason: str, failed_node: str | None = None) -> RunResult:
        self.event_log.note(reason)
        try:
            self.tree.halt()
        except Exception as exc:  # halting must reach the robot even if a leaf's terminate fails
            self.event_log.note("halt failed", error=str(exc))
        self._halt_robot(reason)
        self.event_log.flush()
        return RunResult(status, reason, failed_node)

    def _halt_robot(self, reason: str) -> None:
        if self.on_stop is not None:
            try:
                self.on_stop(reason)
            except Exception as exc:
                self.event_log.note("stopping the robot failed", error=str(exc))


def write_result(result: RunResult, run_dir: Path) -> Path:
    """Write ``result.json`` atomically into the run folder."""
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / "result.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result.to_dict(), indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, path)
    return path


def default_clock(simulated: bool) -> SimulatedClock | WallClock:
    """A simulated clock for the simulator, the wall clock for a real robot."""
    return SimulatedClock() if simulated else WallClock()


def print_result(result: RunResult, stream: TextIO = sys.stderr) -> None:
    """One paragraph: how the run ended and, if it did not succeed, which node failed and why."""
    line = f"dream-bt: {result.status} after {result.ticks} ticks ({result.robot_time_s:.1f} s robot time)"
    if result.status != "SUCCESS":
        line += f": {result.reason}"
        if result.failed_node:
            line += f" (node {result.failed_node})"
    print(line, file=stream)
