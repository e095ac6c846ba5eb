"""The runner: tick a built tree at a set rate of robot time until it completes, and stop safely otherwise.

* The clock is simulated (the simulator, tests: robot time advances one period per tick, as fast as the
  machine goes) or the wall clock (a real robot: the runner sleeps to keep the rate).
* One tick cycle is: read the clock, step the backend (``step``), tick the tree, write the event log, redraw
  the live view. The whole cycle is one guarded unit: whichever part raises (a leaf, a postcondition script,
  the clock, the step hook, the event log, the live view), the run ends as ``ERROR`` naming that part, and
  the one stop path runs.
* The stop path, for every ending but success (Ctrl-C or SIGTERM, a fault, a failed tree, a timeout): every
  running leaf's ``terminate(INVALID)`` runs (a leaf that moves hardware stops it there; a leaf whose
  ``terminate`` raises does not keep the others from theirs), then ``on_stop`` stops the robot. A failure on
  that path is itself recorded and ends the run as ``ERROR``.
* Every status change goes to the event log; ``result.json`` says how the run ended, which part or node
  failed and why, and is written even when the event log, the live view or ``on_stop`` failed.
"""

from __future__ import annotations

import contextlib
import signal
import time
import traceback
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any, Protocol

from dream_bt.builder import BuiltTree
from dream_bt.clock import SimulatedClock, WallClock
from dream_bt.errors import TreeRuntimeError
from dream_bt.eventlog import EventLog
from dream_bt.nodes.base import SKIPPED, BTNode, Status, status_name
from dream_bt.result import RunResult, print_result, write_result

# RunResult and its writers live in dream_bt.result; they are named here too, where a runner's user looks.
__all__ = ["RunResult", "RunView", "Runner", "default_clock", "print_result", "write_result"]


class RunView(Protocol):
    """What the runner needs of a view of the running tree (the terminal's live view is one)."""

    def start(self, tree: BuiltTree) -> None:
        """Called once before the first tick."""

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Called on every status change, as it happens."""

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """Called after every tick."""

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Called once with the final result."""


class _CycleError(Exception):
    """A fault in one part of the tick cycle: which part (:data:`dream_bt.result.CAUSES`), the error, the node."""

    def __init__(self, cause: str, error: BaseException, node: str | None = None) -> None:
        super().__init__(str(error))
        self.cause = cause
        self.error = error
        self.node = node

    @property
    def reason(self) -> str:
        """One sentence for the result: a tree error as written, any other fault with the part to blame."""
        if isinstance(self.error, TreeRuntimeError):
            return str(self.error)
        part = {
            "leaf": f"node {self.node}" if self.node else "a node",
            "step": "the step hook (the backend)",
            "runner": "the runner",
        }.get(self.cause, f"the {self.cause}")
        return f"{part} raised {type(self.error).__name__}: {self.error}"


@contextlib.contextmanager
def _blame(cause: str) -> Iterator[None]:
    """Turn any exception from the block into a :class:`_CycleError` of ``cause`` (KeyboardInterrupt passes)."""
    try:
        yield
    except _CycleError:
        raise
    except Exception as exc:
        raise _CycleError(cause, exc) from exc


def _raising_node(tb: TracebackType | None) -> str | None:
    """The deepest tree node among the frames of a traceback: the node whose code raised."""
    path = None
    while tb is not None:
        candidate = tb.tb_frame.f_locals.get("self")
        if isinstance(candidate, BTNode) and "bt" in candidate.__dict__:
            path = candidate.bt.path
        tb = tb.tb_next
    return path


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
        live: a view of the running tree (the terminal's :class:`~dream_bt.liveview.LiveView`), or ``None``.
        realtime: with a simulated clock, still pace the ticks to the wall clock (to watch a simulated run).
        result_dir: where ``result.json`` is written at the end, whatever happened; ``None`` writes none.
        extras: more for the result, each called once at the end (``{"simulator": session.summary}``); one
            that raises is recorded in ``errors``.

    Raises:
        ValueError: a tick rate that is not positive.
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
        live: RunView | None = None,
        realtime: bool = False,
        result_dir: Path | None = None,
        extras: Mapping[str, Callable[[], Any]] | None = None,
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
        self.result_dir = result_dir
        self.extras = dict(extras or {})
        self._stop_signal: str | None = None
        self._ticks = 0
        self._robot_time = 0.0
        # Parts that raised: nothing more is sent to them (a broken event log must not break the halt).
        self._broken: set[str] = set()
        self._observer_fault: _CycleError | None = None
        self._aborted: BaseException | None = None  # a SystemExit met mid-run, raised again once all is written

    def request_stop(self, reason: str = "stop requested") -> None:
        """Ask the loop to halt the tree before its next tick (what the signal handlers do)."""
        self._stop_signal = reason

    def _handle_signal(self, signum: int, frame: FrameType | None) -> None:
        self.request_stop(signal.Signals(signum).name)

    # ------------------------------------------------------------------------------------------ the run
    def run(self) -> RunResult:
        """Tick until the root completes; always leaves the tree halted, the robot stopped, the result written."""
        previous = {}
        for signum in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(ValueError):  # not the main thread: signals stay with the caller
                previous[signum] = signal.signal(signum, self._handle_signal)
        wall_start = time.monotonic()
        try:
            # The handlers stay until the result is written: a second Ctrl-C must not cut the stop path short.
            result = self._run_guarded()
            self._finalise(result, wall_start)
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        if self._aborted is not None:
            raise self._aborted
        return result

    def _run_guarded(self) -> RunResult:
        """The tick cycles as one unit with one stop path."""
        try:
            self._attach()
            result = self._tick_until_done()
        except KeyboardInterrupt:  # outside the main thread, or before the handlers were installed
            result = RunResult("INTERRUPTED", "interrupted by SIGINT")
        except _CycleError as fault:
            result = self._fault_result(fault)
        except Exception as exc:  # a bug in the runner itself: still stop the robot
            result = self._fault_result(_CycleError("runner", exc))
        except BaseException as exc:  # SystemExit and the like: stop and record, then run() lets it go on
            self._aborted = exc
            result = RunResult("ERROR", f"the run was aborted ({type(exc).__name__}: {exc})", cause="runner")
        if result.status != "SUCCESS":
            self._stop(result)
        return result

    def _attach(self) -> None:
        with _blame("event log"):
            self.event_log.record_tree(self.tree)
        self.tree.context.observers.append(self._observe)
        if self.live is not None:
            with _blame("live view"):
                self.live.start(self.tree)

    def _tick_until_done(self) -> RunResult:
        clock = self.tree.context.clock
        simulated = isinstance(clock, SimulatedClock)
        stepped_to = self._read_clock()
        while True:
            if self._stop_signal is not None:
                return RunResult("INTERRUPTED", f"interrupted by {self._stop_signal}")
            now = self._read_clock()
            if now >= self.max_time_s:
                return RunResult("TIMEOUT", f"no result after {self.max_time_s:g} s of robot time")
            self._ticks += 1
            tick_started = time.monotonic()
            with _blame("event log"):
                self.event_log.begin_tick(self._ticks, now)
            if self.step is not None:
                with _blame("step"):
                    self.step(now - stepped_to)
                stepped_to = now
            status = self._tick_tree()
            root = "SKIPPED" if status == SKIPPED else status_name(status)
            with _blame("event log"):
                self.event_log.end_tick(root)
            if self.live is not None:
                with _blame("live view"):
                    self.live.update(self.tree, now, self._ticks)
            if status in (Status.SUCCESS, Status.FAILURE):
                return self._completed(root)
            # RUNNING, or SKIPPED (every child skipped): the root has not completed, so it is ticked again (the
            # project's rule; BehaviorTree.CPP's tickWhileRunning returns SKIPPED instead: docs/architecture.md).
            if simulated:
                assert isinstance(clock, SimulatedClock)
                with _blame("clock"):
                    clock.advance(self.period)
            if not simulated or self.realtime:
                time.sleep(max(0.0, self.period - (time.monotonic() - tick_started)))

    def _read_clock(self) -> float:
        with _blame("clock"):
            self._robot_time = float(self.tree.context.clock.now())
        return self._robot_time

    def _tick_tree(self) -> Status:
        try:
            status = self.tree.tick()
        except TreeRuntimeError as exc:
            raise _CycleError("tree", exc, exc.node_path or None) from exc
        except Exception as exc:
            raise _CycleError("leaf", exc, _raising_node(exc.__traceback__)) from exc
        if self._observer_fault is not None:  # the event log or the live view raised during the tick
            raise self._observer_fault
        return status

    def _observe(self, node: BTNode, old: Status, new: Status) -> None:
        """The one status observer: hands each change to the log and the view, and catches what they raise.

        A status change happens inside a node; an exception here would leave the tree half-updated, so the
        fault is kept and raised after the tick.
        """
        sinks: list[tuple[str, Callable[[BTNode, Status, Status], None]]] = [("event log", self.event_log.on_status)]
        if self.live is not None:
            sinks.append(("live view", self.live.on_status))
        for cause, sink in sinks:
            if cause in self._broken:
                continue
            try:
                sink(node, old, new)
            except Exception as exc:
                self._broken.add(cause)
                if self._observer_fault is None:
                    self._observer_fault = _CycleError(cause, exc)

    def _completed(self, root: str) -> RunResult:
        if root == "SUCCESS":
            return RunResult("SUCCESS", "the tree succeeded")
        with _blame("event log"):
            failure = self.event_log.last_failure()
        if failure is None:
            return RunResult("FAILURE", f"the tree ended with {root}")
        reason = failure.get("feedback") or f"{failure['id']} failed"
        return RunResult("FAILURE", reason, failure["node"])

    def _fault_result(self, fault: _CycleError) -> RunResult:
        if fault.cause in ("event log", "live view"):
            self._broken.add(fault.cause)
        error = fault.error
        trace = "".join(traceback.format_exception(type(error), error, error.__traceback__))
        self._note("fault", cause=fault.cause, error=str(error), traceback=trace)
        return RunResult("ERROR", fault.reason, failed_node=fault.node, cause=fault.cause)

    # ------------------------------------------------------------------------------------------ stopping
    def _stop(self, result: RunResult) -> None:
        """Halt every running node, then stop the robot; each step runs even if the one before failed."""
        self._note(result.reason)
        try:
            self.tree.halt()
        except Exception as exc:
            self._escalate(result, "halt", f"halting the tree failed ({type(exc).__name__}: {exc})")
            self._halt_each(result)
        if self.on_stop is not None:
            try:
                self.on_stop(result.reason)
            except Exception as exc:
                self._escalate(result, "on_stop", f"stopping the robot failed ({type(exc).__name__}: {exc})")
        self._guarded(result, "event log", self.event_log.flush)

    def _halt_each(self, result: RunResult) -> None:
        """After a failed halt, halt every node still running, deepest first, each on its own."""
        for node in reversed(self.tree.nodes):
            if node.status != Status.RUNNING:
                continue
            try:
                node.halt_node()
            except Exception as exc:
                result.errors.append(f"halting {node.bt.path} failed ({type(exc).__name__}: {exc})")

    def _escalate(self, result: RunResult, cause: str, message: str) -> None:
        """A failure on the stop path: the robot may still move, so the run is an ERROR of that cause."""
        self._note(message)
        result.errors.append(message)
        result.reason = f"{result.reason}; then {message}" if result.reason else message
        result.status = "ERROR"
        result.cause = cause

    def _note(self, message: str, **fields: Any) -> None:
        if "event log" not in self._broken:
            try:
                self.event_log.note(message, **fields)
            except Exception:
                self._broken.add("event log")  # nothing more goes to it; the result still says what happened

    def _guarded(self, result: RunResult, cause: str, action: Callable[[], Any]) -> None:
        """Run a closing step; a failure goes into the result's errors, never out of the runner."""
        if cause in self._broken:
            return
        try:
            action()
        except Exception as exc:
            self._broken.add(cause)
            result.errors.append(f"the {cause} failed while closing ({type(exc).__name__}: {exc})")

    def _finalise(self, result: RunResult, wall_start: float) -> None:
        result.ticks = self._ticks
        with contextlib.suppress(Exception):  # a broken clock: the last time it gave
            self._robot_time = float(self.tree.context.clock.now())
        result.robot_time_s = round(self._robot_time, 6)
        result.wall_time_s = round(time.monotonic() - wall_start, 6)
        result.tree = self.tree.tree_id
        with contextlib.suppress(ValueError):
            self.tree.context.observers.remove(self._observe)
        for name, extra in self.extras.items():
            try:
                result.extra[name] = extra()
            except Exception as exc:
                result.errors.append(f"the result's {name} failed ({type(exc).__name__}: {exc})")
        self._guarded(result, "event log", lambda: self.event_log.write({"event": "result", **result.to_dict()}))
        self._guarded(result, "event log", self.event_log.close)
        live = self.live
        if live is not None:
            self._guarded(result, "live view", lambda: live.close(self.tree, result))
        if self.result_dir is not None:
            write_result(result, self.result_dir)


def default_clock(simulated: bool) -> SimulatedClock | WallClock:
    """A simulated clock for the simulator, the wall clock for a real robot."""
    return SimulatedClock() if simulated else WallClock()
