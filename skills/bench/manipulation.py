"""`dream-bt bench manipulation`: pick and place on the simulator's scenes, the grasping ablation at a table, and
the arm stack's timings, each against the targets of issue 11.

Protocol (after DREAM Sec. IV and Tables I and III):

* Scenes: per scene, `trials` trials of the project's task tree (`trees/pick_and_place.xml`) from the scene's
  start pose, with an empty memory, a seeded graspable object and a seeded bowl, the human never moving anything
  (`skills.bench.manip_trial`). Pickup and place are scored with stage-conditioned denominators: pickup k/n over
  the trials whose Pickup leaf started, place k/n over those whose Place leaf started, on the ground truth.
* Ablation: `ablation_trials` trials per configuration of Pickup at S1's cleared table_1, ten objects in seeded
  poses, the same placements for every configuration (`skills.bench.tabletop`).
* Timing: IK, OMPL planning past a table-top obstacle, one ruckig calculation (`skills.bench.arm_timing`).

Trial k of a scene runs with simulator seed `seed * 1000 + k` and choices drawn from `(seed, scene, k)`, so
`--jobs N` (trials in N processes) gives the results of a serial run. Rates are raw counts with Wilson 95 %
intervals (`skills.bench.stats`). The engine's tree runner is handed in by the composition root
(``dream_bt.app.cli``): see `skills.bench.nav_trial`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from dream_bt.errors import MissingImplementationError
from skills.bench import arm_timing
from skills.bench.arguments import scenes_argument
from skills.bench.manip_trial import HARM_KINDS, ManipResult, SceneTrialSpec, format_trial, run_scene_trial
from skills.bench.nav_trial import RunTree, inline_includes
from skills.bench.processes import run_in_processes
from skills.bench.stats import Rate
from skills.bench.tabletop import TabletopTrialSpec, ablation_configs, run_tabletop_trial

SCENES = ("S1", "S2", "S3", "S4")
PICK_AND_PLACE_TREE = Path(__file__).resolve().parents[2] / "trees" / "pick_and_place.xml"
"""The project's task tree."""
RATE_TARGET = 0.9
"""Issue 11: pickup and place succeed in at least 90 % of their attempts in every scene."""
IK_TARGET_MS, PLAN_TARGET_MS, RUCKIG_TARGET_US = 1.0, 50.0, 50.0
"""Issue 11: median IK under 1 ms, OMPL under 50 ms past a table-top obstacle, ruckig under 50 µs."""

Spec = SceneTrialSpec | TabletopTrialSpec


@dataclass(frozen=True)
class ManipBenchConfig:
    """The benchmark's parameters.

    Attributes:
        scenes: the scenes.
        trials: pick-and-place trials per scene (0: none).
        seed: the benchmark's seed (trial seeds and choices follow from it).
        jobs: processes running trials (1: in this process).
        time_limit_s: robot seconds per scene trial.
        ablation_trials: tabletop trials per ablation configuration (0: no ablation).
        grasp_server: a grasp server's URL; adds the configurations with proposals.
    """

    scenes: tuple[str, ...] = SCENES
    trials: int = 20
    seed: int = 0
    jobs: int = 1
    time_limit_s: float = 600.0
    ablation_trials: int = 20
    grasp_server: str = ""


def command_line(cfg: ManipBenchConfig) -> str:
    """The command that reruns this configuration."""
    parts = [
        "dream-bt bench manipulation",
        f"--scenes {','.join(cfg.scenes)}",
        f"--trials {cfg.trials}",
        f"--seed {cfg.seed}",
        f"--jobs {cfg.jobs}",
        f"--time-limit {cfg.time_limit_s:g}",
        f"--ablation-trials {cfg.ablation_trials}",
    ]
    if cfg.grasp_server:
        parts.append(f"--grasp-server {cfg.grasp_server}")
    return " ".join(parts)


def trial_specs(cfg: ManipBenchConfig) -> list[Spec]:
    """Every trial of the run: the scenes' (scene by scene), then the ablation's (configuration by configuration;
    the rows this installation cannot run have none).

    Raises:
        OSError, xml.etree.ElementTree.ParseError: the task tree cannot be read.
    """
    specs: list[Spec] = []
    if cfg.trials > 0:
        text = inline_includes(PICK_AND_PLACE_TREE)
        specs += [SceneTrialSpec(s, k, cfg.seed, text, cfg.time_limit_s) for s in cfg.scenes for k in range(cfg.trials)]
    for row in ablation_configs(cfg.grasp_server):
        specs += [TabletopTrialSpec(j, cfg.seed, row, cfg.grasp_server) for j in range(cfg.ablation_trials)]
    return specs


def run_spec(spec: Spec, run_tree: RunTree) -> ManipResult:
    """Run one trial of either kind."""
    if isinstance(spec, SceneTrialSpec):
        return run_scene_trial(spec, run_tree)
    return run_tabletop_trial(spec, run_tree)


def run_trials(specs: Sequence[Spec], run_tree: RunTree, jobs: int) -> Iterator[ManipResult]:
    """The trials' results in the order of `specs`, from this process (`jobs` 1) or from `jobs` processes
    (`skills.bench.processes`: the same results as a serial run)."""
    return run_in_processes(run_spec, specs, run_tree, jobs)


# ------------------------------------------------------------------------------------------------ summaries
def _rate_json(rate: Rate, denominator: str) -> dict[str, Any]:
    lo, hi = rate.interval
    return {"success": rate.successes, denominator: rate.trials, "rate": round(rate.value, 4), "wilson95": [lo, hi]}


def scene_rates(results: Sequence[ManipResult]) -> tuple[Rate, Rate]:
    """Pickup and place of one scene's trials, each over its own attempts."""
    pickup = Rate(sum(r.pickup_success for r in results), sum(r.pickup_attempted for r in results))
    place = Rate(sum(r.place_success for r in results), sum(r.place_attempted for r in results))
    return pickup, place


def scene_summary(results: Sequence[ManipResult]) -> dict[str, Any]:
    """One scene's pickup and place counts with Wilson intervals, failures by stage, the median robot time."""
    pickup, place = scene_rates(results)
    stages: dict[str, int] = {}
    for r in results:
        if not r.success:
            stages[r.stage] = stages.get(r.stage, 0) + 1
    times = [r.robot_time_s for r in results]
    return {
        "pickup": _rate_json(pickup, "attempts"),
        "place": _rate_json(place, "attempts"),
        "trials": len(results),
        "failures_by_stage": stages,
        "median_robot_time_s": round(statistics.median(times), 3) if times else None,
    }


def ablation_summary(results: Sequence[ManipResult]) -> dict[str, Any]:
    """One configuration's success over its trials, with the object's pushed / tipped / fell / slipped events."""
    out = _rate_json(Rate(sum(r.success for r in results), len(results)), "trials")
    for kind in HARM_KINDS:
        out[kind] = sum(r.count(kind) for r in results)
    return out


def targets(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    """Issue 11's targets as (target, "met" / "missed" / "not run", the numbers), from the JSON's summary."""
    rows: list[tuple[str, str, str]] = []
    for stage in ("pickup", "place"):
        per = {s: v[stage] for s, v in summary["scenes"].items()}
        shown = ", ".join(f"{s} {v['success']}/{v['attempts']}" for s, v in per.items())
        ok = all(v["attempts"] > 0 and v["rate"] >= RATE_TARGET for v in per.values())
        rows.append((f"{stage} >= 90 % in every scene", _verdict(bool(per), ok), shown or "no scene trials"))
    for key, name, limit, unit in (
        ("ik_ms", "IK median", IK_TARGET_MS, "ms"),
        ("plan_ms", "OMPL plan median (table-top obstacle)", PLAN_TARGET_MS, "ms"),
        ("ruckig_us", "ruckig median", RUCKIG_TARGET_US, "µs"),
    ):
        median = summary[key]["median"]
        rows.append((f"{name} < {limit:g} {unit}", _verdict(True, median < limit), f"{median:.3g} {unit}"))
    single = summary["ablation"].get("heuristic, single stage", {})
    two = summary["ablation"].get("heuristic, two stage", {})
    ran = "wilson95" in single and "wilson95" in two and two["trials"] > 0
    # "Clearly above": the 95 % intervals do not overlap, two-stage's above single-stage's.
    clear = ran and two["wilson95"][0] > single["wilson95"][1]
    shown = f"two stage {two['success']}/{two['trials']}, single {single['success']}/{single['trials']}" if ran else ""
    rows.append(("two stage clearly above single stage (Wilson 95 % apart)", _verdict(ran, clear), shown or "-"))
    return rows


def _verdict(ran: bool, ok: bool) -> str:
    return ("met" if ok else "missed") if ran else "not run"


def bench_json(
    cfg: ManipBenchConfig, results: Sequence[ManipResult], timing: dict[str, dict[str, float]], wall: bool = True
) -> dict[str, Any]:
    """The benchmark's JSON: the command and seed, per scene the rates, per configuration the ablation's rate, the
    arm timings, the targets, every trial. `wall=False` leaves out the trials' wall-clock times."""
    out: dict[str, Any] = {"command": command_line(cfg), "seed": cfg.seed}
    scene_trials = [r for r in results if r.kind == "scene"]
    out["scenes"] = {s: scene_summary([r for r in scene_trials if r.scene == s]) for s in cfg.scenes if cfg.trials > 0}
    out["ablation"] = {}
    if cfg.ablation_trials > 0:
        for row in ablation_configs(cfg.grasp_server):
            mine = [r for r in results if r.kind == "tabletop" and r.configuration == row.name]
            out["ablation"][row.name] = ablation_summary(mine)
    out.update(timing)
    out["targets"] = [{"target": t, "verdict": v, "value": n} for t, v, n in targets(out)]
    out["trials"] = [r.to_json(wall) for r in results]
    return out


def format_table(summary: dict[str, Any]) -> str:
    """The summary as text: the scenes' pickup and place, the ablation's rows, the timings, the targets."""
    lines = [f"Manipulation benchmark, seed {summary['seed']}", f"command: {summary['command']}", ""]
    head = f"{'scene':<6} {'pickup':>7} {'rate':>5}   {'Wilson 95 %':<13} {'place':>7} {'rate':>5}   Wilson 95 %"
    lines += [head, "-" * len(head)]
    for s, v in summary["scenes"].items():
        pk, pl = v["pickup"], v["place"]
        lines.append(f"{s:<6} {_cells(pk, 'attempts')}  {_cells(pl, 'attempts')}".rstrip())
    if not summary["scenes"]:
        lines.append("(no scene trials)")
    lines.append("")
    head = (
        f"{'grasping ablation (tabletop)':<34} {'success':>7} {'rate':>5}   {'Wilson 95 %':<13} pushed tipped slipped"
    )
    lines += [head, "-" * len(head)]
    for name, v in summary["ablation"].items():
        lines.append(f"{name:<34} {_cells(v, 'trials')} {v['pushed']:>6} {v['tipped']:>6} {v['slipped']:>7}")
    if not summary["ablation"]:
        lines.append("(no ablation trials)")
    lines += [
        "",
        f"IK median {summary['ik_ms']['median']:.3g} ms (p95 {summary['ik_ms']['p95']:.3g}), OMPL plan median "
        f"{summary['plan_ms']['median']:.3g} ms (p95 {summary['plan_ms']['p95']:.3g}), ruckig median "
        f"{summary['ruckig_us']['median']:.3g} µs (p95 {summary['ruckig_us']['p95']:.3g})",
        "",
        "targets (issue 11):",
    ]
    lines += [f"  {t['verdict']:<8} {t['target']}: {t['value']}" for t in summary["targets"]]
    return "\n".join(lines)


def _cells(rate: dict[str, Any], denominator: str) -> str:
    lo, hi = rate["wilson95"]
    count = f"{rate['success']}/{rate[denominator]}"
    return f"{count:>7} {rate['rate']:>5.2f}   [{lo:.2f}, {hi:.2f}] "


def run_bench(
    cfg: ManipBenchConfig, run_tree: RunTree, log: Callable[[str], None] = print
) -> tuple[list[ManipResult], dict[str, dict[str, float]]]:
    """Run every trial (a progress line each) and time the arm stack.

    Raises:
        SceneError, ValueError, OSError: a scene or the tree cannot be loaded.
    """
    specs = trial_specs(cfg)
    results: list[ManipResult] = []
    for r in run_trials(specs, run_tree, cfg.jobs):
        results.append(r)
        log(f"[{len(results)}/{len(specs)}] {format_trial(r)}")
    return results, arm_timing.measure(cfg.seed)


# ---------------------------------------------------------------------------------------------------- CLI
def add_bench_manipulation_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `dream-bt bench manipulation`."""
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scenes (default S1,S2,S3,S4)")
    parser.add_argument("--trials", type=int, default=20, help="pick-and-place trials per scene (default 20; 0: none)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trials and their choices (default 0)")
    parser.add_argument("--jobs", type=int, default=1, help="processes running trials (default 1)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the results as JSON")
    parser.add_argument(
        "--ablation-trials", type=int, default=20, help="tabletop trials per grasping configuration (20; 0: none)"
    )
    parser.add_argument(
        "--grasp-server", default="", metavar="URL", help="a grasp server (http or https): adds the proposal rows"
    )
    parser.add_argument(
        "--time-limit", type=float, default=ManipBenchConfig.time_limit_s, help="robot seconds per scene trial (600)"
    )


def config_from_args(args: argparse.Namespace) -> ManipBenchConfig:
    """The configuration the arguments describe.

    Raises:
        ValueError: an unknown scene, an out-of-range number, or a grasp server that is not an http(s) URL.
    """
    scenes = scenes_argument(args.scenes)
    for name, value, low in (("--trials", args.trials, 0), ("--jobs", args.jobs, 1)):
        if value < low:
            raise ValueError(f"{name} is {value}; expected at least {low}")
    if args.ablation_trials < 0:
        raise ValueError(f"--ablation-trials is {args.ablation_trials}; expected at least 0")
    if not args.time_limit > 0:
        raise ValueError(f"--time-limit is {args.time_limit}; expected a positive number of seconds")
    server = str(args.grasp_server or "")
    if server:
        parts = urlsplit(server)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise ValueError(f"--grasp-server is {server!r}; expected an http:// or https:// URL")
    return ManipBenchConfig(
        scenes or SCENES,
        args.trials,
        args.seed,
        args.jobs,
        float(args.time_limit),
        args.ablation_trials,
        server,
    )


def run_bench_manipulation(args: argparse.Namespace, run_tree: RunTree) -> int:
    """Run `dream-bt bench manipulation`: print the command and seed, a line per trial, the tables; write the JSON.

    Args:
        args: the parsed arguments.
        run_tree: the engine's tree runner, from the composition root (``dream_bt.testing.leaf.tick_leaf``).

    Returns:
        0; 1 when a tree uses leaves that have no behaviour in this installation; 2 on bad input.
    """
    try:
        cfg = config_from_args(args)
    except ValueError as exc:
        print(f"dream-bt bench manipulation: {exc}", file=sys.stderr)
        return 2
    print(f"{command_line(cfg)}  (seed {cfg.seed})", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    try:
        results, timing = run_bench(cfg, run_tree, log=lambda s: print(s, file=sys.stderr, flush=True))
    except MissingImplementationError as exc:
        print(f"dream-bt bench manipulation: the trees cannot run here: {exc}", file=sys.stderr)
        return 1
    summary = bench_json(cfg, results, timing)
    print(format_table(summary))
    print(f"{time.perf_counter() - t0:.0f} s wall in all", file=sys.stderr)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(summary, indent=2) + "\n")
    return 0


__all__ = [
    "ManipBenchConfig",
    "ablation_summary",
    "add_bench_manipulation_arguments",
    "bench_json",
    "command_line",
    "config_from_args",
    "format_table",
    "run_bench",
    "run_bench_manipulation",
    "run_trials",
    "scene_summary",
    "targets",
    "trial_specs",
]
