"""`dream-bt bench navigation`: the go-to task on the simulator's scenes, scored by the paper's criterion, and the
A* time on the S3 map at 5 cm.

Protocol (after DREAM Sec. IV, navigation success): per scene, `trials` trials (`skills.bench.nav_trial`): a
fresh simulator and an empty memory, the go-to tree (`trees/go_to.xml`: AcquireTarget, then ApproachTarget) to a
seeded object that is not a container, the human moving it once after the robot first localized it, a
robot-time limit. Success: the robot stopped within 1 m of the target with the target fully visible in the
wrist camera (ground truth). Each trial reports its time, its true path length against the shortest path on
the true map, Navigate's replans and Reacquire's attempts; each failed one its stage and reason.

Trial k of a scene runs with simulator seed `seed * 1000 + k` and a target drawn from `(seed, scene, k)`, so a
scene's trials are the same whichever other scenes run beside it, and `--jobs N` (trials in N processes) gives
the results of a serial run. Success rates are raw counts with Wilson 95 % intervals (`skills.bench.stats`).

The engine's tree runner is handed in by the composition root (``dream_bt.app.cli``): see `nav_trial`.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dream_bt.errors import MissingImplementationError
from skills.bench.arguments import scenes_argument
from skills.bench.astar_timing import AstarTiming, time_astar
from skills.bench.nav_trial import RunTree, TrialResult, TrialSpec, inline_includes, run_trial
from skills.bench.processes import run_in_processes
from skills.bench.stats import Rate

SCENES = ("S1", "S2", "S3", "S4")
GO_TO_TREE = Path(__file__).resolve().parents[2] / "trees" / "go_to.xml"
"""The navigation-only task tree."""


@dataclass(frozen=True)
class NavBenchConfig:
    """The benchmark's parameters.

    Attributes:
        scenes: the scenes.
        trials: trials per scene.
        seed: the benchmark's seed (trial seeds and targets follow from it).
        jobs: processes running trials (1: in this process).
        time_limit_s: robot seconds per trial.
        width, height: the wrist camera's resolution.
        tree: the go-to tree file.
        astar_pairs: A* searches timed on the S3 map (0: none).
    """

    scenes: tuple[str, ...] = SCENES
    trials: int = 20
    seed: int = 0
    jobs: int = 1
    time_limit_s: float = 300.0
    width: int = 320
    height: int = 240
    tree: Path = GO_TO_TREE
    astar_pairs: int = 50


def command_line(cfg: NavBenchConfig) -> str:
    """The command that reruns this configuration."""
    parts = [
        "dream-bt bench navigation",
        f"--scenes {','.join(cfg.scenes)}",
        f"--trials {cfg.trials}",
        f"--seed {cfg.seed}",
        f"--jobs {cfg.jobs}",
        f"--time-limit {cfg.time_limit_s:g}",
    ]
    if (cfg.width, cfg.height) != (NavBenchConfig.width, NavBenchConfig.height):
        parts.append(f"--width {cfg.width} --height {cfg.height}")
    if cfg.tree != GO_TO_TREE:
        parts.append(f"--tree {cfg.tree}")
    if cfg.astar_pairs != NavBenchConfig.astar_pairs:
        parts.append(f"--astar-pairs {cfg.astar_pairs}")
    return " ".join(parts)


def trial_specs(cfg: NavBenchConfig) -> list[TrialSpec]:
    """Every trial of the run, scene by scene.

    Raises:
        OSError, xml.etree.ElementTree.ParseError: the tree file cannot be read.
    """
    text = inline_includes(cfg.tree)
    return [
        TrialSpec(scene, k, cfg.seed, text, cfg.time_limit_s, cfg.width, cfg.height)
        for scene in cfg.scenes
        for k in range(cfg.trials)
    ]


def run_trials(specs: Sequence[TrialSpec], run_tree: RunTree, jobs: int) -> Iterator[TrialResult]:
    """The trials' results in the order of `specs`, from this process (`jobs` 1) or from `jobs` processes
    (`skills.bench.processes`: the same results as a serial run)."""
    return run_in_processes(run_trial, specs, run_tree, jobs)


def progress_line(r: TrialResult, done: int, total: int) -> str:
    """One line per trial: which, how it went, and for a failure the stage and the reason."""
    verdict = "ok  " if r.success else "FAIL"
    line = (
        f"[{done}/{total}] {r.scene} #{r.index} {r.target!r}: {verdict} {r.status}, {r.robot_time_s:.0f} s robot "
        f"/ {r.wall_s:.0f} s wall, path {r.path_m:.1f} m (shortest {r.shortest_m:.1f}), d {r.distance_m:.2f} m, "
        f"replans {r.replans}, reacquisitions {r.reacquisitions}{', relocated' if r.relocated else ''}"
    )
    if not r.success:
        line += f"\n      stage {r.stage}: {r.reason}"
    return line


def _median(values: list[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return round(statistics.median(finite), 3) if finite else None


def scene_summary(results: Sequence[TrialResult]) -> dict[str, Any]:
    """Counts, the rate with its Wilson interval, medians, and the failures by stage, for one scene's trials."""
    rate = Rate(sum(r.success for r in results), len(results))
    ratios = [r.path_m / r.shortest_m for r in results if r.success and r.shortest_m > 0]
    stages: dict[str, int] = {}
    for r in results:
        if not r.success:
            stages[r.stage] = stages.get(r.stage, 0) + 1
    return {
        "trials": rate.trials,
        "success": rate.successes,
        "rate": rate.value,
        "wilson95": list(rate.interval),
        "relocated": sum(r.relocated for r in results),
        "median_robot_time_s": _median([r.robot_time_s for r in results]),
        "median_path_ratio": _median(ratios),
        "replans": sum(r.replans for r in results),
        "reacquisitions": sum(r.reacquisitions for r in results),
        "failures_by_stage": stages,
    }


def bench_json(
    cfg: NavBenchConfig, results: Sequence[TrialResult], astar: AstarTiming | None, timing: bool = True
) -> dict[str, Any]:
    """The benchmark's JSON: the command and seed, per scene a summary, every trial, and the A* time.

    `timing=False` leaves out every wall-clock number (what differs between two runs of the same command).
    """
    out: dict[str, Any] = {"command": command_line(cfg), "seed": cfg.seed}
    out["scenes"] = {s: scene_summary([r for r in results if r.scene == s]) for s in cfg.scenes}
    out["overall"] = Rate(sum(r.success for r in results), len(results)).to_json()
    out["trials"] = [r.to_json(timing) for r in results]
    if timing:
        robot = sum(r.robot_time_s for r in results)
        wall = sum(r.wall_s for r in results)
        out["robot_per_wall"] = round(robot / wall, 3) if wall > 0 else None
        out["astar_ms"] = astar.to_json() if astar is not None else None
    return out


def format_table(cfg: NavBenchConfig, results: Sequence[TrialResult], astar: AstarTiming | None) -> str:
    """The summary as text: the command and seed, one row per scene, the A* time."""
    head = (
        f"{'scene':<6} {'success':>9} {'rate':>6}   {'Wilson 95 %':<14} {'reloc':>5} {'time s':>7} "
        f"{'path/shortest':>13}"
    )
    lines = [
        f"Navigation benchmark (DREAM Sec. IV criterion): {cfg.trials} trials per scene, seed {cfg.seed}",
        f"command: {command_line(cfg)}",
        "",
        head,
        "-" * len(head),
    ]
    for s in cfg.scenes:
        sm = scene_summary([r for r in results if r.scene == s])
        lo, hi = sm["wilson95"]
        ratio = sm["median_path_ratio"]
        count = f"{sm['success']}/{sm['trials']}"
        shown = f"{ratio:.2f}" if ratio is not None else "-"
        lines.append(
            f"{s:<6} {count:>9} {sm['rate']:>6.2f}   [{lo:.2f}, {hi:.2f}]{'':<2} "
            f"{sm['relocated']:>5} {sm['median_robot_time_s'] or 0:>7.1f} {shown:>13}"
        )
    lines.append(f"all    {Rate(sum(r.success for r in results), len(results))}")
    wall = sum(r.wall_s for r in results)
    if wall > 0:
        lines.append(f"robot time / wall time: {sum(r.robot_time_s for r in results) / wall:.2f}")
    if astar is not None:
        lines.append(
            f"A* on {astar.scene} ({astar.shape[0]} x {astar.shape[1]} cells of {astar.cell_m * 100:g} cm): median "
            f"{astar.median_ms:.1f} ms, p95 {astar.p95_ms:.1f} ms over {astar.pairs} far-apart pairs"
        )
    return "\n".join(lines)


def run_bench(
    cfg: NavBenchConfig, run_tree: RunTree, log: Callable[[str], None] = print
) -> tuple[list[TrialResult], AstarTiming | None]:
    """Run every trial (a progress line each) and time A*.

    Raises:
        SceneError, ValueError, OSError: a scene or the tree cannot be loaded.
    """
    specs = trial_specs(cfg)
    results: list[TrialResult] = []
    for r in run_trials(specs, run_tree, cfg.jobs):
        results.append(r)
        log(progress_line(r, len(results), len(specs)))
    astar = time_astar("S3", cfg.astar_pairs, cfg.seed) if cfg.astar_pairs > 0 else None
    return results, astar


# ---------------------------------------------------------------------------------------------------- CLI
def add_bench_navigation_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `dream-bt bench navigation`."""
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scenes (default S1,S2,S3,S4)")
    parser.add_argument("--trials", type=int, default=NavBenchConfig.trials, help="trials per scene (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trials and targets (default 0)")
    parser.add_argument("--jobs", type=int, default=1, help="processes running trials (default 1)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the results as JSON")
    parser.add_argument(
        "--time-limit", type=float, default=NavBenchConfig.time_limit_s, help="robot seconds per trial (300)"
    )
    parser.add_argument("--width", type=int, default=NavBenchConfig.width, help="camera width (default 320)")
    parser.add_argument("--height", type=int, default=NavBenchConfig.height, help="camera height (default 240)")
    parser.add_argument("--tree", type=Path, default=GO_TO_TREE, help="the go-to tree (default trees/go_to.xml)")
    parser.add_argument(
        "--astar-pairs", type=int, default=NavBenchConfig.astar_pairs, help="A* searches timed on S3 (0: none)"
    )


def config_from_args(args: argparse.Namespace) -> NavBenchConfig:
    """The configuration the arguments describe.

    Raises:
        ValueError: an unknown scene or an out-of-range number.
    """
    scenes = scenes_argument(args.scenes)
    for name, value, low in (
        ("--trials", args.trials, 1),
        ("--jobs", args.jobs, 1),
        ("--astar-pairs", args.astar_pairs, 0),
    ):
        if value < low:
            raise ValueError(f"{name} is {value}; expected at least {low}")
    if not args.time_limit > 0:
        raise ValueError(f"--time-limit is {args.time_limit}; expected a positive number of seconds")
    if not Path(args.tree).is_file():
        raise ValueError(f"--tree: no such file {args.tree}")
    return NavBenchConfig(
        scenes or SCENES,
        args.trials,
        args.seed,
        args.jobs,
        float(args.time_limit),
        args.width,
        args.height,
        Path(args.tree),
        args.astar_pairs,
    )


def run_bench_navigation(args: argparse.Namespace, run_tree: RunTree) -> int:
    """Run `dream-bt bench navigation`: print the command and seed, a line per trial, the table; write the JSON.

    Args:
        args: the parsed arguments.
        run_tree: the engine's tree runner, from the composition root (``dream_bt.testing.leaf.tick_leaf``).

    Returns:
        0; 1 when the tree uses leaves that have no behaviour in this installation; 2 on bad input.
    """
    try:
        cfg = config_from_args(args)
    except ValueError as exc:
        print(f"dream-bt bench navigation: {exc}", file=sys.stderr)
        return 2
    print(f"{command_line(cfg)}  (seed {cfg.seed})", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    try:
        results, astar = run_bench(cfg, run_tree, log=lambda s: print(s, file=sys.stderr, flush=True))
    except MissingImplementationError as exc:
        print(f"dream-bt bench navigation: {cfg.tree} cannot run here: {exc}", file=sys.stderr)
        return 1
    print(format_table(cfg, results, astar))
    print(f"{time.perf_counter() - t0:.0f} s wall in all", file=sys.stderr)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(bench_json(cfg, results, astar), indent=2) + "\n")
    return 0


__all__ = [
    "NavBenchConfig",
    "add_bench_navigation_arguments",
    "bench_json",
    "command_line",
    "config_from_args",
    "run_bench",
    "run_bench_navigation",
    "run_trials",
    "scene_summary",
    "trial_specs",
]
