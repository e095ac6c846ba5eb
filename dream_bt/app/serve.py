"""``dream-bt serve --backend ros2``: the executive as a ROS 2 node that runs task after task.

One process, one node (the ROS 2 session's): the session starts once (its topics waited for), then the node
takes instructions on ``monitor.instruction`` (``std_msgs/String``, an instruction as ``dream-bt run`` takes it)
and cancel requests on ``monitor.cancel`` (``std_msgs/Empty``). Each instruction runs as ``dream-bt run`` runs
it (`dream_bt.app.run`'s steps: the same parse, tree, runner, log folder and summary), one at a time on the main
thread; an instruction that arrives while a task runs is **queued** (first come, first served), and the state
topic says so. A cancel asks the runner to stop (``Runner.request_stop``): the tree halts and the robot stops by
the one stop path, and the task's result is INTERRUPTED ("interrupted by cancel"). Each task's result goes out as
JSON on ``monitor.result``; an instruction that cannot be run (no task in its words, a bad tree) gets a result
with status ERROR, cause "instruction" and the reason, and the node goes on. The memory is the session's and is
kept from task to task. Ctrl-C stops the running task (the robot stops), closes the session and exits 130.
"""

from __future__ import annotations

import argparse
import json
import queue
import sys
import threading
import time
from pathlib import Path
from typing import Any

from dream_bt.app.common import CommandError
from dream_bt.app.config import load_config
from dream_bt.app.groot import btlog_writer
from dream_bt.app.run import (
    _EndTick,
    _report,
    _save_map,
    _slug,
    _summarize,
    build_task_tree,
    load_task_tree,
    prepare_run_folder,
    read_settings,
)
from dream_bt.blackboard import ScopeEnvironment
from dream_bt.errors import UserFileError
from dream_bt.eventlog import EventLog
from dream_bt.exit_status import ExitStatus
from dream_bt.result import RunResult, print_result, write_result
from dream_bt.runner import Runner
from dream_bt.views import ViewGroup

CANCEL_REASON = "cancel"


def add_serve_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``dream-bt serve``."""
    p.add_argument("--backend", choices=("ros2",), default="ros2", help="the robot's backend (only ros2)")
    p.add_argument("--topics", type=Path, metavar="FILE", help="the topics file (default: drivers/ros2/topics.yaml)")
    p.add_argument("--models", choices=("sim", "real"), default="sim", help="the perception models (as dream-bt run's)")
    p.add_argument("--config", type=Path, metavar="FILE", help="a configuration file (see dream-bt config)")
    p.add_argument("--max-time", type=float, help="robot seconds before a task gives up (default: the configuration's)")
    p.add_argument(
        "--log-dir", type=Path, default=Path("runs"), help="each task's log folder goes under it (default: runs/)"
    )
    p.add_argument("--tasks", type=int, default=0, metavar="N", help="exit after N tasks (default 0: never)")


class Server:
    """The serve loop over one ROS 2 session (see the module's docstring)."""

    def __init__(self, args: argparse.Namespace, session: Any, cfg: Any) -> None:
        from std_msgs.msg import Empty, String

        from dream_bt.app.ros2_monitor import Ros2Monitor
        from drivers.ros2.node import qos_profile

        self.args = args
        self.session = session
        self.monitor = Ros2Monitor(session, cfg)
        self.queue: queue.Queue[str] = queue.Queue()
        self._lock = threading.Lock()
        self._runner: Runner | None = None
        self._cancelled = False
        self.done = 0
        monitor = cfg.monitor
        self._result = session.node.publisher(monitor.result, String)
        node = session.node.node
        node.create_subscription(
            String, monitor.instruction.name, self._on_instruction, qos_profile(monitor.instruction.qos)
        )
        node.create_subscription(Empty, monitor.cancel.name, self._on_cancel, qos_profile(monitor.cancel.qos))

    # -------------------------------------------------------------------------------- executor thread
    def _on_instruction(self, msg: Any) -> None:
        text = str(msg.data).strip()
        with self._lock:
            busy = self._runner is not None
            self.queue.put(text)
            waiting = self.queue.qsize()
        self.monitor.publish_state({"event": "queued" if busy else "received", "instruction": text, "waiting": waiting})

    def _on_cancel(self, msg: Any) -> None:
        with self._lock:
            runner = self._runner
            if runner is not None:
                self._cancelled = True
                runner.request_stop(CANCEL_REASON)
        self.monitor.publish_state({"event": "cancel", "running": runner is not None})

    # -------------------------------------------------------------------------------- main thread
    def serve(self) -> int:
        """Run instructions until Ctrl-C (or ``--tasks N``); the exit status."""
        print("dream-bt serve: ready for instructions", file=sys.stderr, flush=True)
        self.monitor.publish_state({"event": "ready"})
        while self.args.tasks <= 0 or self.done < self.args.tasks:
            try:
                instruction = self.queue.get(timeout=0.2)
            except queue.Empty:
                continue
            record = self.run_task(instruction)
            self.done += 1
            self._result.publish(_string(json.dumps(record, default=str)))
            if record.get("status") == "INTERRUPTED" and not record.get("cancelled"):
                return ExitStatus.INTERRUPTED  # Ctrl-C during a task: it stopped the robot
        return ExitStatus.SUCCESS

    def run_task(self, instruction: str) -> dict[str, Any]:
        """One instruction as ``dream-bt run`` runs it; the result record for the result topic."""
        try:
            args = _task_args(self.args, instruction)
            settings = read_settings(args)
            library, registry = load_task_tree(args)
            tree = build_task_tree(args, library, registry)
            run_dir = prepare_run_folder(args, settings.task, library, registry)
        except (CommandError, UserFileError, ValueError) as exc:
            print(f"dream-bt serve: {instruction!r}: {exc}", file=sys.stderr)
            return {"instruction": instruction, "status": "ERROR", "cause": "instruction", "reason": str(exc)}
        environment = ScopeEnvironment(tree.scope)
        for key, value in settings.task.blackboard().items():
            environment.set(key, value)
        print(f"dream-bt serve: {settings.task.describe()}; logs in {run_dir}", file=sys.stderr, flush=True)
        result = self._set_up(tree, run_dir)
        if result is None:
            runner = Runner(
                tree,
                rate_hz=settings.rate_hz,
                max_time_s=settings.max_time_s,
                event_log=EventLog(run_dir / "events.jsonl"),
                live=ViewGroup([self.monitor, btlog_writer(run_dir), _EndTick(self.session)]),
                step=self.session.step,
                on_stop=self.session.stop,
                result_dir=run_dir,
                extras={"simulator": self.session.summary},
            )
            with self._lock:
                self._runner, self._cancelled = runner, False
            try:
                result = runner.run()
            finally:
                with self._lock:
                    self._runner = None
            summary = _summarize(tree, run_dir, self.session)
            _save_map(self.session, run_dir, tree, settings.task, summary)
            print_result(result)
            if summary is not None:
                _report(args, result, run_dir, summary)
        tree.dispose()
        return {"instruction": instruction, "run_dir": str(run_dir), "cancelled": self._cancelled, **result.to_dict()}

    def _set_up(self, tree: Any, run_dir: Path) -> RunResult | None:
        """The session's resources to the leaves; a setup that raised is the task's result (the robot stopped)."""
        started = time.monotonic()
        try:
            tree.setup(**self.session.resources())
        except Exception as exc:
            reason = f"a leaf's setup failed: {type(exc).__name__}: {exc}"
            result = RunResult(
                "ERROR", reason, tree=tree.tree_id, wall_time_s=time.monotonic() - started, cause="setup"
            )
            try:
                self.session.stop(reason)
            except Exception as stop_exc:
                result.errors.append(f"the robot's stop failed: {type(stop_exc).__name__}: {stop_exc}")
            write_result(result, run_dir)
            return result
        return None


def _string(text: str) -> Any:
    from std_msgs.msg import String

    return String(data=text)


def _task_args(serve_args: argparse.Namespace, instruction: str) -> argparse.Namespace:
    """``dream-bt run``'s options for one instruction, with serve's topics, models, configuration and log folder."""
    from dream_bt.app.cli import build_parser

    if not instruction:
        raise CommandError("dream-bt serve: an empty instruction")
    folder = serve_args.log_dir / f"{time.strftime('%Y%m%d-%H%M%S')}-{_slug(instruction)}"
    suffix = 1
    while folder.exists():
        suffix += 1
        folder = folder.with_name(f"{folder.name.rsplit('~', 1)[0]}~{suffix}")
    argv = ["run", "--backend", "ros2", "--models", serve_args.models, "--quiet", "--log-dir", str(folder)]
    for option, value in (("--topics", serve_args.topics), ("--config", serve_args.config)):
        if value is not None:
            argv += [option, str(value)]
    if serve_args.max_time is not None:
        argv += ["--max-time", str(serve_args.max_time)]
    argv += ["--", instruction]
    return build_parser(argv).parse_args(argv)


def cmd_serve(args: argparse.Namespace) -> int:
    """``dream-bt serve``: start the ROS 2 session once and run the instructions it receives."""
    from drivers.ros2.config import load_ros2_config
    from drivers.ros2.node import SilentTopics
    from skills.ros2_session import Ros2Session

    config = load_config(args.config)
    cfg = load_ros2_config(args.topics)
    try:
        session = Ros2Session.start(
            cfg, config.memory.with_preset("dream"), config.localizer, config, models=args.models
        )
    except SilentTopics as exc:
        raise CommandError(f"dream-bt serve: the robot is not there: {exc}", ExitStatus.FAILURE) from None
    except ValueError as exc:
        raise CommandError(f"dream-bt serve: {exc}") from None
    try:
        server = Server(args, session, cfg)
        return server.serve()
    except KeyboardInterrupt:  # between tasks: the robot is stopped all the same
        print("dream-bt serve: interrupted", file=sys.stderr)
        session.stop("interrupted")
        return ExitStatus.INTERRUPTED
    finally:
        session.close()
