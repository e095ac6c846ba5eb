"""``dream-bt``: the command line.

Commands: ``run`` (the main job, in :mod:`dream_bt.app.run`), ``view`` (a finished run in the browser),
``validate``, ``show``, ``convert``, ``nodes``,
``tick`` (test a tree without a robot), ``config``, and the commands the rooms provide: ``scene`` (the
simulator's scenes), ``replay`` (memory log-and-replay) and ``bench``. Each command imports what it needs
when it runs, so that ``dream-bt validate`` stays fast. The exit statuses are
:class:`dream_bt.exit_status.ExitStatus`, the same for every command: bad input prints
``path:line: message`` and exits 2, a task that fails or cannot run here exits 1, Ctrl-C exits 130.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from dream_bt import __version__
from dream_bt.app.common import CommandError, load_tree, registry_for
from dream_bt.app.viz import add_live_page_arguments, add_view_parser
from dream_bt.errors import MissingImplementationError, TreeFileError, TreeRuntimeError, TreeValidationError
from dream_bt.exit_status import ExitStatus
from dream_bt.userfile import UserFileError
from memory.config import PRESETS


# ----------------------------------------------------------------------------------------------- validate
def cmd_validate(args: argparse.Namespace) -> int:
    """Validate each tree file; print OK or every problem."""
    from dream_bt.validate import validate_library

    failed = False
    for path in args.trees:
        try:
            library = load_tree(path, args.nodes, args.with_trees)
            errors = validate_library(library, registry_for(library))
        except TreeFileError as exc:
            errors = [exc]
            library = None
        if errors:
            failed = True
            for error in errors:
                print(error, file=sys.stderr)
        elif library is not None:
            count = sum(len(t.root.walk()) for t in library.trees.values() if t.root is not None)
            print(f"{path}: OK ({len(library.trees)} trees, {count} nodes)")
    return ExitStatus.BAD_INPUT if failed else ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- show
def cmd_show(args: argparse.Namespace) -> int:
    """Print or draw a tree."""
    from dream_bt.display import DisplayError, TreeView, combined_dot, render, top_level_views
    from dream_bt.validate import validate_library

    library = load_tree(args.tree, args.nodes, args.with_trees)
    registry = registry_for(library)
    errors = validate_library(library, registry)
    if errors:
        raise TreeValidationError(errors)
    expand = not args.collapse_subtrees
    if args.tree_id is None and library.main_tree is None and len(library.trees) > 1:
        views = top_level_views(library, registry, expand)  # no main tree: show every top-level tree
    else:
        views = [TreeView(library, registry, args.tree_id, expand_subtrees=expand)]
    graph = views[0].dot() if len(views) == 1 else combined_dot(views)
    fmt = args.format
    if fmt == "text":
        text = "\n\n".join(view.text(show_ports=not args.no_ports) for view in views)
        if args.output:
            args.output.write_text(text + "\n", encoding="utf-8")
        else:
            print(text)
        return ExitStatus.SUCCESS
    if args.output is None:
        if fmt == "dot":
            print(graph.to_string())
            return ExitStatus.SUCCESS
        raise CommandError(f"dream-bt show: --format {fmt} writes a file; give it with -o FILE.{fmt}")
    try:
        render(graph, args.output, fmt)
    except DisplayError as exc:
        raise CommandError(f"dream-bt show: {exc}") from None
    print(f"wrote {args.output}")
    return ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- convert
def cmd_convert(args: argparse.Namespace) -> int:
    """Convert between XML and YAML."""
    from dream_bt.loader import XML_SUFFIXES, YAML_SUFFIXES, format_document, read_document

    suffix = args.output.suffix.lower()
    if suffix in XML_SUFFIXES:
        fmt = "xml"
    elif suffix in YAML_SUFFIXES:
        fmt = "yaml"
    else:
        raise CommandError(f"{args.output}: unknown output type '{suffix}'; expected .xml, .yaml or .yml")
    document = read_document(args.input)
    text = format_document(document, fmt)
    tmp = args.output.with_name(args.output.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(args.output)
    print(f"wrote {args.output}")
    return ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- nodes
def cmd_nodes(args: argparse.Namespace) -> int:
    """List the registered node types, or print them as a Groot2 palette."""
    from dream_bt.registry import default_registry

    registry = default_registry()
    if args.format == "xml":
        sys.stdout.write(registry.palette_xml(include_builtin=not args.no_builtin))
        return ExitStatus.SUCCESS
    for node_type in sorted(registry, key=lambda t: (t.category, t.id)):
        if args.no_builtin and node_type.origin == "builtin":
            continue
        ports = ", ".join(
            f"{p.name}:{p.type_name or '?'}{'' if p.direction == 'input' else ' (' + p.direction + ')'}"
            for p in node_type.model.ports.values()
        )
        state = "" if node_type.implemented else "  [declared: " + node_type.unavailable + "]"
        print(f"{node_type.category:<9} {node_type.id:<24} {ports}{state}")
    return ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- tick
def cmd_tick(args: argparse.Namespace) -> int:
    """Tick a tree with no robot and print the trace."""
    from dream_bt.mocking import load_mock_rules
    from dream_bt.testing import tick_trace

    if args.ticks < 1:
        raise CommandError(f"dream-bt tick: --ticks must be at least 1, not {args.ticks}")
    rules = load_mock_rules(args.mock) if args.mock else None
    try:
        records = tick_trace(
            args.tree,
            ticks=args.ticks,
            tree_id=args.tree_id,
            mock=rules,
            period_ms=args.period_ms,
            palettes=args.nodes,
        )
    except MissingImplementationError as exc:  # the same status as under `dream-bt run`
        ids = ", ".join(exc.node_ids)
        raise CommandError(
            f"dream-bt tick: {args.tree} uses nodes that have no behaviour here ({ids}); replace them with "
            "scripted leaves: --mock RULES (README: Testing trees without a robot)",
            ExitStatus.FAILURE,
        ) from None
    if args.json:
        for record in records:
            print(record.to_json())
        return ExitStatus.SUCCESS
    for record in records:
        print(f"tick {record.tick}: root {record.root}")
        active = {name: status for name, status in record.statuses.items() if status != "IDLE"}
        for name, status in active.items():
            print(f"    {status:<8} {name}")
        if record.blackboard:
            entries = ", ".join(f"{k}={json.dumps(v)}" for k, v in record.blackboard.items())
            print(f"    blackboard: {entries}")
    return ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- run
def cmd_run(args: argparse.Namespace) -> int:
    """The main job (:func:`dream_bt.app.run.cmd_run`), imported when it runs."""
    from dream_bt.app.run import cmd_run as run

    return run(args)


# ----------------------------------------------------------------------------------------------- view
def cmd_view(args: argparse.Namespace) -> int:
    """A finished run in the browser (:func:`dream_bt.app.viz.cmd_view`), imported when it runs."""
    from dream_bt.app.viz import cmd_view as view

    return view(args)


# ----------------------------------------------------------------------------------------------- config
def cmd_config(args: argparse.Namespace) -> int:
    """Print the configuration (the defaults, or a file's values over them)."""
    from dream_bt.app.config import dump_config, load_config

    config = load_config(args.check)
    if args.check is not None:
        print(f"{args.check}: OK", file=sys.stderr)
    sys.stdout.write(dump_config(config))
    return ExitStatus.SUCCESS


# ----------------------------------------------------------------------------------------------- rooms
def _delegate(module: str, adder: str, runner: str, what: str) -> tuple[Callable[..., Any], Callable[..., int]]:
    """Hook a command that another room provides, importing it only when used."""

    def add(parser: argparse.ArgumentParser) -> None:
        try:
            getattr(importlib.import_module(module), adder)(parser)
        except (ImportError, AttributeError):
            parser.set_defaults(_unavailable=f"{what} is not available in this installation ({module})")

    def run(args: argparse.Namespace) -> int:
        if getattr(args, "_unavailable", None):
            raise CommandError(f"dream-bt: {args._unavailable}", ExitStatus.FAILURE)
        return int(getattr(importlib.import_module(module), runner)(args))

    return add, run


_ROOM_COMMANDS = {
    "scene": (
        "drivers.sim.cli",
        "add_scene_arguments",
        "run_scene",
        "the simulator's scene tools",
        "List, draw and capture the simulator's scenes.",
    ),
    "sim-node": (
        "drivers.sim.ros2_node",
        "add_sim_node_arguments",
        "run_sim_node",
        "the simulator as a ROS 2 node",
        "Publish the simulator on the robot's ROS 2 topics and obey its commands (docs/ros2.md).",
    ),
    "serve": (
        "dream_bt.app.serve",
        "add_serve_arguments",
        "cmd_serve",
        "the executive as a ROS 2 node",
        "Run task after task from instructions on ROS 2 topics, publishing the state (docs/ros2.md).",
    ),
    "replay": (
        "memory.replay",
        "add_replay_arguments",
        "run_replay",
        "log-and-replay",
        "Replay an RGB-D log into an empty memory and measure it.",
    ),
}
_BENCH_COMMANDS = {
    "memory": (
        "skills.bench.memory",
        "add_bench_memory_arguments",
        "run_bench_memory",
        "the memory benchmark",
        "Both memory presets on one log (Table II).",
    ),
    "localizer": (
        "skills.bench.localizer",
        "add_bench_localizer_arguments",
        "run_bench_localizer",
        "the localizer ablation",
        "Retrieval alone, + detector, + verifier on scripted tours of S1-S4 (Table III).",
    ),
    "navigation": (
        "dream_bt.app.cli",
        "add_bench_navigation",
        "run_bench_navigation",
        "the navigation benchmark",
        "The go-to task on S1-S4 with a relocated target (navigation success), and the A* time.",
    ),
    "manipulation": (
        "dream_bt.app.cli",
        "add_bench_manipulation",
        "run_bench_manipulation",
        "the manipulation benchmark",
        "Pick and place on S1-S4, the grasping ablation at a table (Table III), and the arm's timings.",
    ),
    "tasks": (
        "dream_bt.app.cli",
        "add_bench_tasks",
        "run_bench_tasks",
        "the task benchmark",
        "The whole task on S1-S4 with a relocated object, both memory presets (Table I); locally or on Ray.",
    ),
}


def add_bench_tasks(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``dream-bt bench tasks`` (``skills.bench.tasks``)."""
    from skills.bench.tasks import add_bench_tasks_arguments

    add_bench_tasks_arguments(parser)


def run_bench_tasks(args: argparse.Namespace) -> int:
    """``dream-bt bench tasks``, handed the engine's tree runner: the skills room may not import it itself."""
    from dream_bt.testing.leaf import tick_leaf
    from skills.bench.tasks import run_bench_tasks as run

    return run(args, tick_leaf)


def add_bench_navigation(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``dream-bt bench navigation`` (``skills.bench.navigation``)."""
    from skills.bench.navigation import add_bench_navigation_arguments

    add_bench_navigation_arguments(parser)


def run_bench_navigation(args: argparse.Namespace) -> int:
    """``dream-bt bench navigation``, handed the engine's tree runner: the skills room may not import it itself."""
    from dream_bt.testing.leaf import tick_leaf
    from skills.bench.navigation import run_bench_navigation as run

    return run(args, tick_leaf)


def add_bench_manipulation(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``dream-bt bench manipulation`` (``skills.bench.manipulation``)."""
    from skills.bench.manipulation import add_bench_manipulation_arguments

    add_bench_manipulation_arguments(parser)


def run_bench_manipulation(args: argparse.Namespace) -> int:
    """``dream-bt bench manipulation``, handed the engine's tree runner: the skills room may not import it itself."""
    from dream_bt.testing.leaf import tick_leaf
    from skills.bench.manipulation import run_bench_manipulation as run

    return run(args, tick_leaf)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of every command.

    Args:
        argv: the arguments about to be parsed; the rooms' commands add their options only when named there,
            so that their modules are imported only for their own command.
    """
    parser = argparse.ArgumentParser(
        prog="dream-bt", description="A behavior-tree task executive for open-vocabulary mobile manipulation."
    )
    parser.add_argument("--version", action="version", version=f"dream-bt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add_run_parser(sub)
    _add_tree_parsers(sub)
    p = sub.add_parser("config", help="print the configuration with the paper's defaults, or check a file")
    p.add_argument("--check", type=Path, metavar="FILE", help="validate this file and print it over the defaults")
    p.set_defaults(func=cmd_config)
    _add_room_parsers(sub, next((a for a in (argv or []) if not a.startswith("-")), None))
    return parser


_Subparsers = Any  # argparse's _SubParsersAction, which it does not export


def _tree_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--nodes",
        action="append",
        type=Path,
        default=[],
        metavar="PALETTE",
        help="a palette (TreeNodesModel XML or nodes_model YAML) describing unregistered nodes",
    )
    p.add_argument(
        "--with",
        dest="with_trees",
        action="append",
        type=Path,
        default=[],
        metavar="FILE",
        help="another tree file whose trees this one calls (as if included)",
    )


def _add_run_parser(sub: _Subparsers) -> None:
    p = sub.add_parser("run", help="run a task from an instruction (the main job)")
    p.add_argument("instruction", help='what to do, e.g. "put the orange into the green bowl"')
    p.add_argument(
        "--tree", type=Path, help="the task tree (default: the task's own in trees/, e.g. pick_and_place.xml)"
    )
    p.add_argument("--tree-id", help="the tree to run (default: the file's main tree)")
    p.add_argument(
        "--backend",
        choices=("sim", "ros2", "none"),
        default="sim",
        help="the built-in simulator (default), a ROS 2 robot, or none (scripted leaves only)",
    )
    p.add_argument("--scene", default="S1", help="the simulator's scene (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="the simulator's seed")
    p.add_argument(
        "--topics",
        type=Path,
        metavar="FILE",
        help="--backend ros2: the topics file (default: drivers/ros2/topics.yaml)",
    )
    p.add_argument(
        "--models",
        choices=("sim", "real"),
        default="sim",
        help="--backend ros2: the perception models: the simulated ones, fed by dream-bt sim-node's perception "
        "sidecar (default), or the real ones from the configuration's model folders (docs/ros2.md)",
    )
    p.add_argument(
        "--relocations",
        type=int,
        default=1,
        metavar="N",
        help="times the simulated human moves the task's object after the robot first saw it (default: 1)",
    )
    p.add_argument(
        "--preset",
        choices=PRESETS,
        default="dream",
        help="the memory's policy: dream (RMP, bounded history) or dynamem (keeps everything) (default: dream)",
    )
    p.add_argument(
        "--parser",
        choices=("rules", "llm"),
        default="rules",
        help="how the instruction is read: the rules (default), or the rules and else a language model at the "
        "verifier's OpenAI-compatible endpoint (see dream-bt config)",
    )
    p.add_argument("--json", type=Path, metavar="OUT", help="also write the run's summary (JSON) here")
    p.add_argument(
        "--camera",
        default="320x240",
        metavar="WxH",
        help="the simulated wrist camera's resolution (default 320x240, the benchmarks'; the D435i gives 640x480)",
    )
    p.add_argument(
        "--no-rgbd", action="store_true", help="do not keep the run as an RGB-D log (rgbd/ in the log folder)"
    )
    p.add_argument("--rate", type=float, help="ticks per second of robot time (default: the configuration's, 10)")
    p.add_argument("--max-time", type=float, help="robot seconds before giving up (default: the configuration's)")
    p.add_argument("--config", type=Path, metavar="FILE", help="a configuration file (see dream-bt config)")
    p.add_argument(
        "--log-dir", "--run-dir", dest="run_dir", type=Path, help="where the logs go (default: runs/<time>-<object>)"
    )
    p.add_argument("--mock", type=Path, metavar="RULES", help="replace nodes by scripted leaves (no robot needed)")
    p.add_argument("--quiet", action="store_true", help="no live view")
    p.add_argument(
        "--view",
        choices=("compact", "tree"),
        default="compact",
        help="the live view: the running branch and the leaves' feedback (default), or the whole tree",
    )
    p.add_argument("--realtime", action="store_true", help="pace simulated time to the wall clock")
    p.add_argument(
        "--groot",
        type=int,
        nargs="?",
        const=1667,  # BehaviorTree.CPP's default port (dream_bt.groot2_protocol.DEFAULT_PORT, not imported here)
        metavar="PORT",
        help="serve the run to Groot2 on PORT and PORT+1 (default 1667, BehaviorTree.CPP's); see docs/groot2.md",
    )
    p.add_argument(
        "--groot-bind",
        default="127.0.0.1",
        metavar="HOST",
        help="the address --groot binds (default: %(default)s; BehaviorTree.CPP binds every interface: 0.0.0.0)",
    )
    p.add_argument(
        "--bag",
        type=Path,
        metavar="DIR",
        help="also write the run as a rosbag2 folder (MCAP): camera, odometry, map, path, tree state (docs/ros2.md)",
    )
    add_live_page_arguments(p)
    _tree_options(p)
    p.set_defaults(func=cmd_run)
    add_view_parser(sub, cmd_view)


def _add_tree_parsers(sub: _Subparsers) -> None:
    """The commands on tree files: validate, show, convert, nodes, tick."""
    p = sub.add_parser("validate", help="check tree files without running them")
    p.add_argument("trees", nargs="+", type=Path, metavar="TREE")
    _tree_options(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("show", help="print a tree, or draw it with graphviz")
    p.add_argument("tree", type=Path, metavar="TREE")
    p.add_argument("--tree-id", help="the tree to show (default: the main tree)")
    p.add_argument("--format", choices=("text", "dot", "svg", "png"), default="text")
    p.add_argument("-o", "--output", type=Path, help="write to this file")
    p.add_argument("--collapse-subtrees", action="store_true", help="draw each called tree on its own")
    p.add_argument("--no-ports", action="store_true", help="leave the ports out")
    _tree_options(p)
    p.set_defaults(func=cmd_show)

    p = sub.add_parser("convert", help="convert a tree between XML and YAML (by the output's suffix)")
    p.add_argument("input", type=Path)
    p.add_argument("output", type=Path)
    p.set_defaults(func=cmd_convert)

    p = sub.add_parser("nodes", help="list the registered nodes, or print them as a Groot2 palette")
    p.add_argument("--format", choices=("text", "xml"), default="text")
    p.add_argument("--no-builtin", action="store_true", help="only the nodes that plugins register")
    p.set_defaults(func=cmd_nodes)

    p = sub.add_parser("tick", help="tick a tree without a robot and print each tick")
    p.add_argument("tree", type=Path, metavar="TREE")
    p.add_argument("--tree-id", help="the tree to tick (default: the main tree)")
    p.add_argument("--ticks", type=int, default=12, help="the most ticks (default: 12)")
    p.add_argument("--mock", type=Path, metavar="RULES", help="substitution rules (YAML or JSON)")
    p.add_argument("--json", action="store_true", help="one JSON object per tick")
    p.add_argument("--period-ms", type=float, default=100.0, help="simulated time per tick (default: 100)")
    _tree_options(p)
    p.set_defaults(func=cmd_tick)


def _add_room_parsers(sub: _Subparsers, command: str | None) -> None:
    """The rooms' commands, wired in by name; their options are added only when ``command`` is theirs."""
    for name, (module, adder, runner, what, help_text) in _ROOM_COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        add, run = _delegate(module, adder, runner, what)
        if command == name:
            add(p)
        p.set_defaults(func=run)

    p = sub.add_parser(
        "bench", help="the paper's tables: memory (Table II), localizer (Table III), navigation, manipulation (Sec. IV)"
    )
    bench = p.add_subparsers(dest="bench", metavar="BENCH", required=True)
    for name, (module, adder, runner, what, help_text) in _BENCH_COMMANDS.items():
        bp = bench.add_parser(name, help=help_text, description=help_text)
        add, run = _delegate(module, adder, runner, what)
        if command == "bench":
            add(bp)
        bp.set_defaults(func=run)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; return its exit status (:class:`~dream_bt.exit_status.ExitStatus`)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    arguments = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(arguments)
    args = parser.parse_args(arguments)
    try:
        return int(args.func(args))
    except CommandError as exc:
        print(exc, file=sys.stderr)
        return exc.status
    except TreeValidationError as exc:
        for error in exc.errors:
            print(error, file=sys.stderr)
        return ExitStatus.BAD_INPUT
    except (UserFileError, TreeRuntimeError) as exc:  # a file a user wrote; a script or port of a tree
        print(exc, file=sys.stderr)
        return ExitStatus.BAD_INPUT
    except MissingImplementationError as exc:
        print(f"dream-bt: {exc}", file=sys.stderr)
        return ExitStatus.FAILURE
    except KeyboardInterrupt:
        print("dream-bt: interrupted", file=sys.stderr)
        return ExitStatus.INTERRUPTED
    except BrokenPipeError:
        return ExitStatus.SUCCESS
    except Exception as exc:  # a bug, not bad input: one paragraph, and the traceback on request
        if os.environ.get("DREAM_BT_DEBUG"):
            raise
        print(
            f"dream-bt: internal error ({type(exc).__name__}: {exc}); this is a bug in dream-bt, please report it "
            "with the command that caused it (DREAM_BT_DEBUG=1 shows the traceback)",
            file=sys.stderr,
        )
        return ExitStatus.FAILURE


if __name__ == "__main__":
    sys.exit(main())
