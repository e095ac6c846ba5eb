"""`dream-bt bench tasks`: the paper's Table I in simulation, both memory presets side by side.

Protocol (DREAM Sec. IV, Table I): per scene, `trials` trials of the whole task (`trees/pick_and_place.xml`),
each with a seeded object at a seeded random place, a seeded bowl, and a human who moves the object once after
the robot first localizes it (`skills.bench.task_trial`). Both presets run the same trials (the same object,
placement, bowl and simulator seed). The four metrics have the paper's stage-conditioned denominators:
navigation over the trials, pickup over the navigations that succeeded, place over the pickups that succeeded,
long-term success over the trials; each is a raw count with its Wilson 95 % interval.

Trials are independent: `--jobs N` runs them in N local processes, `--ray ADDRESS` (or ``local``) as tasks on a
Ray cluster; either gives the results of a serial run. Outputs: the Markdown table and the failures on stdout;
with `--out DIR`, ``table_i.md``, ``table_i.json`` and ``table_i.png`` (bars with the intervals) there; `--json OUT`
the JSON alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dream_bt.errors import MissingImplementationError
from memory.config import PRESETS
from skills.bench.arguments import comma_list, scenes_argument
from skills.bench.manipulation import PICK_AND_PLACE_TREE, SCENES
from skills.bench.nav_trial import RunTree, inline_includes
from skills.bench.processes import run_in_processes, run_on_ray
from skills.bench.stats import Rate
from skills.bench.task_memory import draw_table_ii, format_table_ii, table_ii
from skills.bench.task_trial import TaskResult, TaskTrialSpec, format_task_trial, run_task_trial

METRICS = ("navigation", "pickup", "place", "long_term")
LONG_TERM_GOAL = 0.85
"""Issue 12: the dream preset's long-term success in every scene."""
MARGIN_SCENES = ("S3", "S4")
"""Issue 12: where dream must beat dynamem by a clear margin (Wilson 95 % intervals apart)."""


@dataclass(frozen=True)
class TaskBenchConfig:
    """The benchmark's parameters.

    Attributes:
        scenes: the scenes.
        trials: trials per scene (each runs once per preset).
        presets: the memory presets compared.
        seed: the benchmark's seed (every trial's seed and choices follow from it).
        jobs: local processes (1: this process), or a local Ray instance's CPUs.
        ray: "" (no Ray), "local", or a Ray cluster's address.
        time_limit_s: robot seconds per trial.
        log_root: where the `dream` trials write their RGB-D logs for Table II ("" for none).
    """

    scenes: tuple[str, ...] = SCENES
    trials: int = 20
    presets: tuple[str, ...] = PRESETS
    seed: int = 0
    jobs: int = 1
    ray: str = ""
    time_limit_s: float = 900.0
    log_root: str = ""


def command_line(cfg: TaskBenchConfig) -> str:
    """The command that reruns this configuration."""
    parts = [
        "dream-bt bench tasks",
        f"--scenes {','.join(cfg.scenes)}",
        f"--trials {cfg.trials}",
        f"--presets {','.join(cfg.presets)}",
        f"--seed {cfg.seed}",
        f"--jobs {cfg.jobs}",
        f"--time-limit {cfg.time_limit_s:g}",
    ]
    if cfg.ray:
        parts.append(f"--ray {cfg.ray}")
    return " ".join(parts)


def trial_specs(cfg: TaskBenchConfig) -> list[TaskTrialSpec]:
    """Every trial, scene by scene, trial by trial, each preset in turn (so a short run compares like with like).

    Raises:
        OSError, xml.etree.ElementTree.ParseError: the task tree cannot be read.
    """
    text = inline_includes(PICK_AND_PLACE_TREE)
    return [
        TaskTrialSpec(scene, k, cfg.seed, preset, text, cfg.time_limit_s, record_dir=_log_dir(cfg, scene, k, preset))
        for scene in cfg.scenes
        for k in range(cfg.trials)
        for preset in cfg.presets
    ]


def _log_dir(cfg: TaskBenchConfig, scene: str, index: int, preset: str) -> str:
    """Where a trial writes its log: only the `dream` trials do (Table II replays them through both presets)."""
    if not cfg.log_root or preset != "dream":
        return ""
    return str(Path(cfg.log_root) / f"{Path(scene).stem}-{index}")


def run_trials(specs: Sequence[TaskTrialSpec], run_tree: RunTree, cfg: TaskBenchConfig) -> Iterator[TaskResult]:
    """The trials' results in the order of `specs`: in processes, or on Ray (the same results either way)."""
    if cfg.ray:
        return run_on_ray(run_task_trial, specs, run_tree, cfg.ray, cfg.jobs)
    return run_in_processes(run_task_trial, specs, run_tree, cfg.jobs)


# ------------------------------------------------------------------------------------------------ summaries
def scene_rates(results: Sequence[TaskResult]) -> dict[str, Rate]:
    """The four metrics of one preset on one scene, each over its stage-conditioned denominator."""
    nav = sum(r.navigation for r in results)
    pick = sum(r.pickup for r in results)
    return {
        "navigation": Rate(nav, len(results)),
        "pickup": Rate(pick, nav),
        "place": Rate(sum(r.place for r in results), pick),
        "long_term": Rate(sum(r.success for r in results), len(results)),
    }


def _rate_json(rate: Rate, denominator: str) -> dict[str, Any]:
    lo, hi = rate.interval
    return {"success": rate.successes, denominator: rate.trials, "rate": round(rate.value, 4), "wilson95": [lo, hi]}


def bench_json(cfg: TaskBenchConfig, results: Sequence[TaskResult], wall: bool = True) -> dict[str, Any]:
    """The benchmark's JSON: the command and seed, per preset and scene the four metrics, the goals, every trial."""
    presets: dict[str, dict[str, Any]] = {}
    for preset in cfg.presets:
        presets[preset] = {}
        for scene in cfg.scenes:
            mine = [r for r in results if r.preset == preset and r.scene == scene]
            rates = scene_rates(mine)
            row = {m: _rate_json(rates[m], "attempts") for m in ("navigation", "pickup", "place")}
            row["long_term"] = _rate_json(rates["long_term"], "trials")
            row["failures_by_stage"] = _count(r.stage for r in mine if not r.success)
            presets[preset][scene] = row
    out: dict[str, Any] = {"command": command_line(cfg), "seed": cfg.seed, "presets": presets}
    out["goals"] = [{"goal": g, "verdict": v, "value": n} for g, v, n in goals(out)]
    out["trials"] = [r.to_json(wall) for r in results]
    return out


def _count(stages: Iterator[str]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for stage in stages:
        counts[stage] = counts.get(stage, 0) + 1
    return counts


def goals(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    """Issue 12's goals as (goal, "met" / "missed" / "not run", the numbers)."""
    rows: list[tuple[str, str, str]] = []
    dream = summary["presets"].get("dream")
    if dream:
        shown = ", ".join(f"{s} {v['long_term']['success']}/{v['long_term']['trials']}" for s, v in dream.items())
        ok = all(v["long_term"]["trials"] > 0 and v["long_term"]["rate"] >= LONG_TERM_GOAL for v in dream.values())
        rows.append((f"dream long-term >= {LONG_TERM_GOAL:.0%} in every scene", "met" if ok else "missed", shown))
    dyn = summary["presets"].get("dynamem")
    for scene in MARGIN_SCENES:
        if not dream or not dyn or scene not in dream or scene not in dyn:
            rows.append((f"dream clearly above dynamem in {scene}", "not run", "-"))
            continue
        a, b = dream[scene]["long_term"], dyn[scene]["long_term"]
        clear = a["wilson95"][0] > b["wilson95"][1]
        shown = f"dream {a['success']}/{a['trials']}, dynamem {b['success']}/{b['trials']}"
        rows.append(
            (f"dream clearly above dynamem in {scene} (Wilson 95 % apart)", "met" if clear else "missed", shown)
        )
    return rows


def format_markdown(summary: dict[str, Any]) -> str:
    """Table I as Markdown: a row per scene and preset, each metric as k/n, rate and interval."""
    lines = [
        f"Table I in simulation, seed {summary['seed']}: `{summary['command']}`",
        "",
        "| scene | preset | navigation | pickup | place | long-term |",
        "|---|---|---|---|---|---|",
    ]
    scenes = sorted({s for rows in summary["presets"].values() for s in rows})
    for scene in scenes:
        for preset, rows in summary["presets"].items():
            v = rows[scene]
            cells = [_cell(v[m], "trials" if m == "long_term" else "attempts") for m in METRICS]
            lines.append(f"| {scene} | {preset} | " + " | ".join(cells) + " |")
    lines += ["", "Goals (issue 12):"]
    lines += [f"- {g['verdict']}: {g['goal']} ({g['value']})" for g in summary["goals"]]
    failed = [t for t in summary["trials"] if not t["success"]]
    if failed:
        lines += ["", "Failed trials (the first failed stage and why):"]
        for t in failed:
            lines.append(f"- {t['preset']} {t['scene']} #{t['index']} {t['object']!r}: {t['stage']}: {t['reason']}")
    return "\n".join(lines)


def _cell(rate: dict[str, Any], denominator: str) -> str:
    lo, hi = rate["wilson95"]
    if rate[denominator] == 0:
        return "0/0"
    return f"{rate['success']}/{rate[denominator]} = {rate['rate']:.2f} [{lo:.2f}, {hi:.2f}]"


def draw_chart(summary: dict[str, Any], path: Path) -> None:
    """Bars of each metric per scene, one colour per preset, with the Wilson 95 % intervals as error bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    presets = list(summary["presets"])
    scenes = sorted({s for rows in summary["presets"].values() for s in rows})
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.4), sharey=True)
    width = 0.8 / max(1, len(presets))
    for ax, metric in zip(axes, METRICS, strict=True):
        for j, preset in enumerate(presets):
            rows = [summary["presets"][preset][s][metric] for s in scenes]
            values = [r["rate"] for r in rows]
            low = [r["rate"] - r["wilson95"][0] for r in rows]
            high = [r["wilson95"][1] - r["rate"] for r in rows]
            xs = [i + (j - (len(presets) - 1) / 2) * width for i in range(len(scenes))]
            ax.bar(xs, values, width, yerr=[low, high], capsize=3, label=preset)
        ax.set_xticks(range(len(scenes)), scenes)
        ax.set_title(metric.replace("_", "-"))
        ax.set_ylim(0, 1.05)
    axes[0].set_ylabel("success rate (Wilson 95 %)")
    axes[-1].legend(loc="lower right")
    fig.suptitle(summary["command"], fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _logs_by_scene(cfg: TaskBenchConfig) -> dict[str, list[Path]]:
    """The `dream` trials' log folders, scene by scene."""
    return {
        scene: [Path(_log_dir(cfg, scene, k, "dream")) for k in range(cfg.trials)]
        for scene in cfg.scenes
        if "dream" in cfg.presets
    }


def run_bench(
    cfg: TaskBenchConfig, run_tree: RunTree, progress: bool = True, stream_to: Path | None = None
) -> list[TaskResult]:
    """Run every trial, with a progress bar and a line per trial; each result is also appended to `stream_to`
    as one JSON line as it comes (a long run stopped half-way keeps the trials it finished).

    Raises:
        SceneError, ValueError, OSError: a scene or the tree cannot be loaded.
    """
    from tqdm import tqdm

    specs = trial_specs(cfg)
    results: list[TaskResult] = []
    with tqdm(total=len(specs), desc="trials", unit="trial", disable=not progress, file=sys.stderr) as bar:
        for r in run_trials(specs, run_tree, cfg):
            results.append(r)
            if stream_to is not None:
                with stream_to.open("a", encoding="utf-8") as out:
                    out.write(json.dumps(r.to_json()) + "\n")
            bar.update(1)
            bar.write(f"[{len(results)}/{len(specs)}] {format_task_trial(r)}", file=sys.stderr)
    return results


# ---------------------------------------------------------------------------------------------------- CLI
def add_bench_tasks_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `dream-bt bench tasks`."""
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scenes (default S1,S2,S3,S4)")
    parser.add_argument("--trials", type=int, default=20, help="trials per scene and preset (default 20)")
    parser.add_argument("--presets", default=",".join(PRESETS), help="memory presets (default dream,dynamem)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trials and their choices (default 0)")
    parser.add_argument("--jobs", type=int, default=1, help="local processes, or a local Ray's CPUs (default 1)")
    parser.add_argument("--ray", default="", metavar="ADDRESS", help='run the trials on a Ray cluster ("local": here)')
    parser.add_argument("--out", type=Path, metavar="DIR", help="write table_i.md, table_i.json and table_i.png here")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write the results as JSON")
    parser.add_argument("--time-limit", type=float, default=900.0, help="robot seconds per trial (default 900)")
    parser.add_argument(
        "--memory",
        action="store_true",
        help="also Table II: the dream trials' RGB-D logs replayed through both presets (logs in --out DIR/logs)",
    )


def config_from_args(args: argparse.Namespace) -> TaskBenchConfig:
    """The configuration the arguments describe.

    Raises:
        ValueError: an unknown scene or preset, or an out-of-range number.
    """
    scenes = scenes_argument(args.scenes)
    presets = comma_list(args.presets)
    for p in presets:
        if p not in PRESETS:
            raise ValueError(f"--presets: unknown preset {p!r}; expected {', '.join(PRESETS)}")
    for name, value in (("--trials", args.trials), ("--jobs", args.jobs)):
        if value < 1:
            raise ValueError(f"{name} is {value}; expected at least 1")
    if not args.time_limit > 0:
        raise ValueError(f"--time-limit is {args.time_limit}; expected a positive number of seconds")
    if args.memory and "dream" not in (presets or PRESETS):
        raise ValueError("--memory replays the dream trials' logs; expected dream among --presets")
    return TaskBenchConfig(
        scenes or SCENES, args.trials, presets or PRESETS, args.seed, args.jobs, args.ray, args.time_limit
    )


def run_bench_tasks(args: argparse.Namespace, run_tree: RunTree) -> int:
    """Run `dream-bt bench tasks`: print the command and seed, a line per trial, Table I; write the outputs.

    Returns:
        0; 1 when the tree cannot run here or Ray is missing or unreachable; 2 on bad input.
    """
    try:
        cfg = config_from_args(args)
    except ValueError as exc:
        print(f"dream-bt bench tasks: {exc}", file=sys.stderr)
        return 2
    scratch = None
    if args.memory:
        if args.out is None:
            scratch = tempfile.TemporaryDirectory(prefix="dream-bt-logs-")
        cfg = dataclasses.replace(cfg, log_root=str(Path(scratch.name) if scratch else args.out / "logs"))
    print(f"{command_line(cfg)}{' --memory' if args.memory else ''}  (seed {cfg.seed})", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    try:
        stream_to = None
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            stream_to = args.out / "trials.jsonl"
            stream_to.write_text("", encoding="utf-8")
        results = run_bench(cfg, run_tree, progress=sys.stderr.isatty(), stream_to=stream_to)
    except MissingImplementationError as exc:
        print(f"dream-bt bench tasks: the tree cannot run here: {exc}", file=sys.stderr)
        return 1
    except ImportError as exc:
        print(
            f"dream-bt bench tasks: --ray needs Ray ({exc}); install it with pip install -e '.[ray]'", file=sys.stderr
        )
        return 1
    except ConnectionError as exc:
        print(f"dream-bt bench tasks: no Ray cluster at {cfg.ray!r}: {exc}", file=sys.stderr)
        return 1
    summary = bench_json(cfg, results)
    table = format_markdown(summary)
    if args.memory:
        summary["memory"] = table_ii(_logs_by_scene(cfg))
        table += "\n\nTable II in simulation (the dream trials' logs, replayed through both presets):\n\n"
        table += format_table_ii(summary["memory"])
    if scratch is not None:
        scratch.cleanup()
    print(table)
    print(f"{time.perf_counter() - t0:.0f} s wall in all", file=sys.stderr)
    text = json.dumps(summary, indent=2) + "\n"
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "table_i.md").write_text(table + "\n")
        (args.out / "table_i.json").write_text(text)
        draw_chart(summary, args.out / "table_i.png")
        print(f"Table I in {args.out}/table_i.md, .json and .png", file=sys.stderr)
        if args.memory and summary["memory"]:
            draw_table_ii(summary["memory"], args.out / "table_ii.png")
    return 0


__all__ = [
    "TaskBenchConfig",
    "add_bench_tasks_arguments",
    "bench_json",
    "command_line",
    "config_from_args",
    "draw_chart",
    "format_markdown",
    "goals",
    "run_bench",
    "run_bench_tasks",
    "scene_rates",
    "trial_specs",
]
