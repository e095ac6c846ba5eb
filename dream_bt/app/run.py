"""``dream-bt run``: instruction -> task -> tree -> ticks, in the simulator by default.

Each step is its own function: read the task and the settings, load and build the tree, prepare the run
folder, start the backend's session, run, and keep what the session leaves. The runner owns the one stop
path (``dream_bt.runner``); when a leaf's ``setup`` raises before the first tick, this module stops the
session and writes ``result.json`` itself (cause "setup").
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dream_bt.app.bag import attach_bag, start_bag
from dream_bt.app.common import CommandError, load_tree, registry_for
from dream_bt.app.config import DreamConfig, load_config
from dream_bt.app.groot import btlog_writer, close_groot, start_groot
from dream_bt.app.instruction import InstructionError, Task, parse_instruction
from dream_bt.app.paths import trees_dir
from dream_bt.app.ros2_monitor import ros2_monitor
from dream_bt.app.summary import RunSummary, print_summary, summarize
from dream_bt.app.viz import attach_session, close_live_page, start_live_page
from dream_bt.blackboard import ScopeEnvironment
from dream_bt.builder import BuiltTree, build_tree
from dream_bt.errors import MissingImplementationError
from dream_bt.eventlog import EventLog
from dream_bt.exit_status import ExitStatus
from dream_bt.liveview import CompactLiveView, LiveView
from dream_bt.mocking import apply_mock_rules, load_mock_rules
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import NodeRegistry
from dream_bt.result import RunResult, write_result
from dream_bt.runner import Runner, default_clock, print_result
from dream_bt.treemodel import TreeLibrary
from dream_bt.views import ViewGroup

if TYPE_CHECKING:  # the seam's module loads the memory (torch): only a run with a robot imports it
    from skills.backend import Session


@dataclass(frozen=True)
class RunSettings:
    """What the command line and the configuration decide together."""

    task: Task
    config: DreamConfig
    rate_hz: float
    max_time_s: float


def cmd_run(args: argparse.Namespace) -> int:
    """The main job: run a task's tree on the chosen backend; the exit status is the result's."""
    settings = read_settings(args)
    library, registry = load_task_tree(args)
    tree = build_task_tree(args, library, registry)
    run_dir = prepare_run_folder(args, settings.task, library, registry)
    groot = start_groot(args, tree)  # --groot: bound before the session starts, so a busy port is said first
    page = start_live_page(args, run_dir, tree)  # --viz: serves, and says where, before the session starts
    bag = start_bag(args)  # --bag: its folder checked before the session starts
    environment = ScopeEnvironment(tree.scope)
    for key, value in settings.task.blackboard().items():
        environment.set(key, value)
    session = start_session(args, settings.task, settings.config, tree, run_dir)
    if isinstance(session, RunResult):  # a leaf's setup failed: the robot is stopped and result.json says why
        close_groot(groot)
        close_live_page(page)
        print_result(session)
        return session.exit_code
    attach_session(page, session, settings.task.pick)
    attach_bag(bag, session)
    runner = Runner(
        tree,
        rate_hz=settings.rate_hz,
        max_time_s=settings.max_time_s,
        event_log=EventLog(run_dir / "events.jsonl"),
        live=ViewGroup(
            [
                None if args.quiet else (LiveView(registry) if args.view == "tree" else CompactLiveView()),
                page,
                btlog_writer(run_dir),  # every run can be replayed in Groot2
                bag,  # --bag: the run as a rosbag2 folder
                groot,
                ros2_monitor(args, session),  # --backend ros2: the state, map and plan on topics
                _EndTick(session) if session is not None else None,  # last: the views above may read the memory
            ]
        ),
        realtime=args.realtime,
        step=session.step if session is not None else None,
        on_stop=session.stop if session is not None else None,
        result_dir=run_dir,
        extras={"simulator": session.summary} if session is not None else None,
    )
    task = settings.task
    print(f"dream-bt: {task.describe()}; tree {tree.tree_id} from {args.tree}; logs in {run_dir}", file=sys.stderr)
    try:
        result = runner.run()
    finally:
        close_groot(groot)  # the runner closes its views, but not one that raised: the ports are released here
        close_live_page(page)
        if session is not None:
            _close(session)
    summary = _summarize(tree, run_dir, session)
    if session is not None:
        _save_map(session, run_dir, tree, task, summary)
    print_result(result)
    if summary is not None:
        _report(args, result, run_dir, summary)
    tree.dispose()
    return result.exit_code


class _EndTick:
    """A run view that tells the session each tick is over (a ROS 2 session's perception takes the memory then)."""

    def __init__(self, session: Session) -> None:
        self.session = session

    def start(self, tree: BuiltTree) -> None:
        """Nothing to do before the first tick."""

    def on_status(self, node: Any, old: Any, new: Any) -> None:
        """Status changes are not the session's."""

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """The tick is over."""
        self.session.end_tick()

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """The run is over: the memory is perception's until the session closes."""
        self.session.end_tick()


def _summarize(tree: BuiltTree, run_dir: Path, session: Session | None) -> RunSummary | None:
    """The run's summary from its event log, the leaves' counters and what the tree holds; None without a log."""
    relocations = session.relocations() if session is not None else []
    stats: dict[str, dict[str, int]] = {}
    for node in tree.nodes:  # the leaves' counters (Navigate's replans), by node path
        counters = getattr(node, "stats", None)
        if isinstance(counters, dict):
            stats[node.bt.path] = counters
    try:
        return summarize(run_dir, relocations, stats, {key: str(t) for key, t in _targets(tree).items()})
    except (OSError, ValueError) as exc:  # no event log: the result says what happened
        print(f"warning: no summary: {type(exc).__name__}: {exc}", file=sys.stderr)
        return None


def _targets(tree: BuiltTree) -> dict[str, Any]:
    """The targets the tree's blackboard holds at the end, by key."""
    return {key: value for key, value in tree.blackboard().items() if hasattr(value, "query")}


def _report(args: argparse.Namespace, result: RunResult, run_dir: Path, summary: RunSummary) -> None:
    """The stage summary: printed, kept as ``summary.json`` in the run folder, and written to ``--json``."""
    if not args.quiet or args.json is None:
        print_summary(summary, sys.stderr)
    record = {"result": result.to_dict(), **summary.to_dict()}
    text = json.dumps(record, indent=2, default=str) + "\n"
    (run_dir / "summary.json").write_text(text, encoding="utf-8")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text, encoding="utf-8")


def read_settings(args: argparse.Namespace) -> RunSettings:
    """The task from the instruction, and the rate and time limit from the options over the configuration.

    Raises:
        CommandError: an instruction that is not a pick-and-place one, a rate that is not positive.
        ConfigError: a configuration file that cannot be used.
    """
    config = load_config(args.config)
    task = _parse(args, config)
    if args.tree is None:  # the task's own tree; --tree runs any other with the same blackboard entries
        args.tree = trees_dir() / task.form.tree_file
    if args.relocations < 0:
        raise CommandError(f"dream-bt run: --relocations must be 0 or more, not {args.relocations}")
    rate = args.rate if args.rate is not None else config.runner.rate_hz
    max_time = args.max_time if args.max_time is not None else config.runner.max_time_s
    if rate <= 0:
        raise CommandError(f"dream-bt run: the tick rate must be positive, not {rate} Hz")
    return RunSettings(task, config, rate, max_time)


def _parse(args: argparse.Namespace, config: DreamConfig) -> Task:
    """The instruction's task: by the rules, or (``--parser llm``) by the rules and else the language model.

    Raises:
        CommandError: words that are no task (exit 2), or an endpoint that cannot be used (exit 1).
    """
    try:
        if getattr(args, "parser", "rules") == "llm":
            from dream_bt.app.llm_instruction import parse_with_llm
            from memory.localizer.verifier_client import VerifierConfigError, VerifierError

            try:
                return parse_with_llm(args.instruction, config.localizer)
            except (VerifierError, VerifierConfigError) as exc:
                raise CommandError(f"dream-bt run --parser llm: {exc}", ExitStatus.FAILURE) from None
        return parse_instruction(args.instruction)
    except InstructionError as exc:
        raise CommandError(f"dream-bt run: {exc}") from None


def load_task_tree(args: argparse.Namespace) -> tuple[TreeLibrary, NodeRegistry]:
    """The tree file with its palettes, and the mock rules applied (``--mock``)."""
    library = load_tree(args.tree, args.nodes)
    registry = registry_for(library)
    if args.mock:
        library = apply_mock_rules(library, load_mock_rules(args.mock))
    return library, registry


def build_task_tree(args: argparse.Namespace, library: TreeLibrary, registry: NodeRegistry) -> BuiltTree:
    """Build the tree on the backend's clock.

    Raises:
        CommandError: the tree uses leaves that have no behaviour in this installation (exit status 1, as
            under ``dream-bt tick``).
    """
    context = TreeContext(clock=default_clock(args.backend in ("sim", "none")))
    try:
        return build_tree(library, registry, args.tree_id, context=context)
    except MissingImplementationError as exc:
        ids = ", ".join(exc.node_ids)
        raise CommandError(
            f"dream-bt run: the tree {args.tree} validates, but its skill leaves ({ids}) have no behaviour in "
            "this version: they come with the manipulation skills (README: Status). Until then, exercise the "
            "tree's logic with scripted leaves: "
            f'dream-bt tick {args.tree} --mock RULES, or dream-bt run "..." --mock RULES '
            "(README: Testing trees without a robot).",
            ExitStatus.FAILURE,
        ) from None


def prepare_run_folder(args: argparse.Namespace, task: Task, library: TreeLibrary, registry: NodeRegistry) -> Path:
    """Make the run folder with ``task.json`` and ``tree.svg``."""
    run_dir: Path = args.run_dir or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{_slug(task.pick)}"
    run_dir.mkdir(parents=True, exist_ok=True)
    record = {
        "instruction": task.instruction,
        "pick": task.pick,
        "place": task.place,
        "relation": task.relation,
        "kind": task.kind,
        "tree": str(args.tree),
        "backend": args.backend,
    }
    (run_dir / "task.json").write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    _draw_quietly(library, registry, run_dir / "tree.svg")
    return run_dir


def start_session(
    args: argparse.Namespace, task: Task, config: DreamConfig, tree: BuiltTree, run_dir: Path
) -> Session | RunResult | None:
    """The backend's session (the simulator for ``--backend sim``, the ROS 2 drivers for ``--backend ros2``), its
    resources handed to the leaves.

    Returns:
        The session, or ``None`` without a robot (``--backend none``), or, when a leaf's ``setup`` raised, the
        run's result (ERROR, cause "setup"; INTERRUPTED on Ctrl-C), already written to ``result.json`` in
        ``run_dir`` after the session's devices were stopped.

    Raises:
        CommandError: a scene file that cannot be used (bad input); ROS 2 topics that stayed silent, named
            (a backend fault, exit status 1).
    """
    if args.backend == "ros2":
        session: Session = _start_ros2(args, config, tree)
        return _set_up(session, tree, run_dir)
    if args.backend != "sim":
        return None
    # The simulator and the models load only when a run needs them.
    from drivers.sim.human import relocating
    from drivers.sim.scene import load_scene
    from skills.session import SimSession

    try:
        scene = load_scene(args.scene)
        human, note = relocating(scene, task.pick, args.relocations)
        if note:
            print(f"warning: {note}", file=sys.stderr)
        memory = config.memory.with_preset(args.preset)
        record = None if args.no_rgbd else run_dir / "rgbd"
        width, height = _camera_size(getattr(args, "camera", "320x240"))
        session = SimSession.start(
            scene, args.seed, memory, config.localizer, config, width, height, human=human, record_dir=record
        )
    except ValueError as exc:  # a malformed scene file (path:line: ...), a start pose in furniture
        tree.dispose()
        raise CommandError(str(exc)) from None
    return _set_up(session, tree, run_dir)


def _start_ros2(args: argparse.Namespace, config: DreamConfig, tree: BuiltTree) -> Session:
    """The ROS 2 session (`skills.ros2_session`) on the topics file, its topics waited for.

    Raises:
        CommandError: topics that stayed silent, named (exit status 1); a topics file or a model folder that
            cannot be used (bad input).
    """
    from drivers.ros2.config import Ros2ConfigError
    from drivers.ros2.node import SilentTopics
    from skills.ros2_session import Ros2Session

    try:
        return Ros2Session.start(
            args.topics, config.memory.with_preset(args.preset), config.localizer, config, models=args.models
        )
    except SilentTopics as exc:
        tree.dispose()
        raise CommandError(f"dream-bt run --backend ros2: the robot is not there: {exc}", ExitStatus.FAILURE) from None
    except Ros2ConfigError:
        tree.dispose()
        raise
    except ValueError as exc:  # a real model's folder (ModelFolderError), a bad --models
        tree.dispose()
        raise CommandError(f"dream-bt run --backend ros2: {exc}") from None


def _set_up(session: Session, tree: BuiltTree, run_dir: Path) -> Session | RunResult:
    """Hand the session's resources to the leaves; a setup that raised stops the session (the run's result)."""
    started = time.monotonic()
    try:
        tree.setup(**session.resources())
    except (Exception, KeyboardInterrupt) as exc:
        return _setup_failed(session, tree, run_dir, exc, time.monotonic() - started)
    return session


def _close(session: Session) -> None:
    """Finish the session's RGB-D log; a log that could not be written is a warning (the run's result stands)."""
    try:
        session.close()
    except OSError as exc:
        print(f"warning: the RGB-D log is incomplete: {exc}", file=sys.stderr)


def _camera_size(text: str) -> tuple[int, int]:
    """``--camera WxH`` as (width, height).

    Raises:
        ValueError: not two positive integers joined by an x (reported as bad input).
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() and int(p) >= 16 for p in parts):
        raise ValueError(f"dream-bt run: --camera is {text!r}; expected WIDTHxHEIGHT in pixels, e.g. 640x480")
    return int(parts[0]), int(parts[1])


def _setup_failed(session: Session, tree: BuiltTree, run_dir: Path, exc: BaseException, seconds: float) -> RunResult:
    """Stop the session's devices after a leaf's ``setup`` raised, and keep the reason in ``result.json``."""
    interrupted = isinstance(exc, KeyboardInterrupt)
    reason = "interrupted during setup" if interrupted else f"a leaf's setup failed: {type(exc).__name__}: {exc}"
    result = RunResult(
        status="INTERRUPTED" if interrupted else "ERROR",
        reason=reason,
        tree=tree.tree_id,
        wall_time_s=seconds,
        cause="" if interrupted else "setup",
    )
    try:
        session.stop(reason)  # the session is up: leave its devices stopped
    except Exception as stop_exc:
        result.errors.append(f"the robot's stop failed: {type(stop_exc).__name__}: {stop_exc}")
    _close(session)
    tree.dispose()
    write_result(result, run_dir)
    return result


def _save_map(session: Session, run_dir: Path, tree: BuiltTree, task: Task, summary: RunSummary | None) -> None:
    """``maps.png``: the memory's maps with the path, the docking points (where a Navigate leaf arrived) and the
    targets the tree holds at the end."""
    try:
        targets = [(f"{key}: {t.query}", t.xy) for key, t in _targets(tree).items() if hasattr(t, "xy")]
        arrivals = summary.arrivals if summary is not None else []
        session.save_map(run_dir / "maps.png", arrivals, targets, task.pick)
    except Exception as exc:  # the result is already written; a missing picture is only a warning
        print(f"warning: no maps in the run folder: {type(exc).__name__}: {exc}", file=sys.stderr)


def _draw_quietly(library: TreeLibrary, registry: NodeRegistry, output: Path) -> None:
    from dream_bt.display import DisplayError, TreeView, render

    try:
        render(TreeView(library, registry).dot(), output, "svg")
    except DisplayError as exc:
        print(f"warning: no tree drawing in the run folder: {exc}", file=sys.stderr)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:40] or "task"
