"""`dream-bt bench memory [LOG_DIR] [--json OUT]`: both presets on the same log, in one process, side by side.

The log is replayed there and back (frames 0..N-1, then N-2..0): the first pass covers the scene, the return pass
revisits it, where DREAM's footprint stays flat and DynaMem's keeps growing. Each frame is read and encoded once
and added to both memories (the encoder, a fixed random projection of colour to 1152-d per 20-px patch, is not
timed). Then a third memory holds 100 keyframes spread over the log, and a pose-graph update that moves every
keyframe by 0.15 m and 3° must take the global-reintegration branch; its time is measured.

With `--posegraph FILE` (the replay's pose-graph format, docs/memory.md) both memories take its updates on the way,
and the table counts the RMP refreshes of each branch and their time. `--laps N` replays there and back N times
(e.g. 2 laps of redkitchen-300 for a footprint after 1,000 frames, with `--max-replayed 1000`). `--repair` runs the
map-repair experiment of `memory.repair` instead.

Without LOG_DIR, a synthetic tour (`memory.synthetic`: a rendered room, one lap, one box moved half-way) is
written to a temporary folder and used; the simulator of drivers/sim will replace it as the default log.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from memory.config import MemoryConfig
from memory.features import RandomColourProjection
from memory.logformat import LogFormatError, LogReader, PoseGraphUpdate, read_pose_graph
from memory.replay import (
    MB,
    ReplayStats,
    add_replay_tuning_arguments,
    format_rmp_counts,
    frame_selection,
    process_rss,
    replay,
)
from memory.rmp import RmpBranch
from memory.spatial_memory import SpatialMemory


def add_bench_memory_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `dream-bt bench memory`."""
    parser.add_argument("log_dir", type=Path, nargs="?", default=None, help="log directory (default: synthetic tour)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the measurements as JSON")
    parser.add_argument("--every", type=int, default=1, metavar="N", help="replay every N-th frame (default: 1)")
    parser.add_argument("--max-frames", type=int, default=None, help="use at most this many frames of the log")
    parser.add_argument("--no-return", action="store_true", help="replay only forwards (no revisiting pass)")
    parser.add_argument("--keyframes", type=int, default=100, help="keyframes for the reintegration test (100)")
    parser.add_argument("--tour-frames", type=int, default=300, help="frames of the synthetic tour (300)")
    parser.add_argument(
        "--posegraph", type=Path, default=None, help="pose-graph JSON-lines file applied during the replay"
    )
    parser.add_argument("--laps", type=int, default=1, help="replay there and back this many times (default: 1)")
    parser.add_argument("--max-replayed", type=int, default=None, help="stop after this many replayed frames")
    parser.add_argument("--repair", action="store_true", help="run the map-repair experiment (memory.repair) instead")
    add_replay_tuning_arguments(parser)


def reintegration_benchmark(
    log: LogReader, n_keyframes: int, repeats: int = 3, depth_stride: int = 3
) -> dict[str, Any]:
    """Time pose-graph updates that move all of `n_keyframes` keyframes (global reintegration; median of runs)."""
    memory = SpatialMemory(MemoryConfig.preset("dream", depth_stride=depth_stride))
    enc = RandomColourProjection(dim=memory.config.feature_dim)
    frames = np.unique(np.linspace(0, len(log) - 1, n_keyframes).round().astype(int))
    for i in frames:
        f = log.frame(int(i))
        memory.add_frame(f.color, f.depth, log.intrinsics, f.pose, f.timestamp, enc.encode_image(f.color), True, int(i))
    angle = np.radians(3.0)
    correction = np.eye(4)
    correction[:3, :3] = [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    correction[:3, 3] = [0.15, 0.0, 0.0]
    seconds, branches = [], []
    for _ in range(repeats):  # each update moves every keyframe again: global reintegration each time
        update = {o.obs_id: correction @ o.pose for o in memory.observations.keyframes()}
        report = memory.apply_pose_graph_update(update)
        seconds.append(report.seconds)
        branches.append(report.branch)
    return {
        "keyframes": len(update),
        "branch": branches[0].value,
        "seconds": round(float(np.median(seconds)), 3),
        "seconds_all": [round(s, 3) for s in seconds],
        "voxels_after": len(memory.voxels),
        "ok": all(b == RmpBranch.GLOBAL for b in branches),
    }


def _at(series: Sequence[float], index: int) -> float:
    return float(series[index]) / MB if series else 0.0


def summarise(stats: list[ReplayStats], forward_end: int) -> dict[str, Any]:
    """Per-preset figures: update times, footprint after the first pass and at the end, growth in the return."""
    out: dict[str, Any] = {}
    for st in stats:
        s = st.summary(series=True)
        end = len(st.footprint_b) - 1
        first, last = _at(st.footprint_b, forward_end), _at(st.footprint_b, end)
        s["footprint_mb"]["after_first_pass"] = round(first, 3)
        s["footprint_mb"]["return_growth_pct"] = round(100.0 * (last - first) / first, 2) if first else 0.0
        out[st.preset] = s
    return out


def format_table(result: dict[str, Any]) -> str:
    """The README table (markdown) and the three headline figures."""
    rows = [
        "| preset | frames | update median (ms) | p95 (ms) | footprint after pass 1 (MB) | footprint at end (MB) "
        "| growth in return pass | voxels | observations | keyframes | RMP refreshes (total time) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in ("dream", "dynamem"):
        s = result["presets"][name]
        fp = s["footprint_mb"]
        rows.append(
            f"| {name} | {s['frames']} | {s['update_ms']['median']:.1f} | {s['update_ms']['p95']:.1f} "
            f"| {fp['after_first_pass']:.1f} | {fp['final']:.1f} | {fp['return_growth_pct']:+.1f} % "
            f"| {s['voxels']} | {s['observations']} | {s['keyframes']} | {format_rmp_counts(s['rmp'])} |"
        )
    r = result["ratio"]
    g = result["reintegration"]
    rows += [
        "",
        f"footprint dynamem / dream: {r['after_first_pass']:.1f}x after pass 1, {r['final']:.1f}x at the end",
        f"global reintegration of {g['keyframes']} keyframes after moving all of them: {g['seconds']:.2f} s median "
        f"of {len(g['seconds_all'])} (branch: {g['branch']})",
        f"process RSS: {result['rss_mb']['final']:.0f} MB (peak {result['rss_mb']['peak']:.0f} MB); "
        f"load average at the end: {' '.join(f'{x:.1f}' for x in result['load_average'])} "
        f"(timings are only comparable on an idle machine)",
    ]
    return "\n".join(rows)


def run_bench_memory(args: argparse.Namespace) -> int:
    """Run `dream-bt bench memory`; returns the exit code (2 for bad input)."""
    torch.set_num_threads(max(1, int(args.threads)))
    with tempfile.TemporaryDirectory(prefix="dream-bt-tour-") as tmp:
        try:
            if args.log_dir is None:
                from memory.synthetic import write_tour_log

                print(f"rendering a synthetic tour of {args.tour_frames} frames ...", file=sys.stderr)
                log_dir = write_tour_log(Path(tmp) / "tour", n_frames=args.tour_frames, laps=1.0)
            else:
                log_dir = args.log_dir
            log = LogReader(log_dir)
            frames = frame_selection(log, None, args.every, args.max_frames)
            graph: list[PoseGraphUpdate] = read_pose_graph(args.posegraph) if args.posegraph else []
            if args.laps < 1:
                raise ValueError(f"--laps is {args.laps}; expected a positive integer")
        except (LogFormatError, ValueError) as exc:
            print(f"dream-bt bench memory: {exc}", file=sys.stderr)
            return 2
        if args.repair:
            return _run_repair(log, frames, args)
        lap = frames if args.no_return else frames + frames[::-1][1:]
        sequence = lap + [f for _ in range(args.laps - 1) for f in (lap[1:] if lap[0] == lap[-1] else lap)]
        sequence = sequence[: args.max_replayed] if args.max_replayed is not None else sequence
        start = time.perf_counter()
        configs = [MemoryConfig.preset(p, depth_stride=args.depth_stride) for p in ("dream", "dynamem")]
        stats = replay(
            log,
            ["dream", "dynamem"],
            configs=configs,
            frames=sequence,
            pose_graph=graph,
            progress=not args.no_progress,
        )
        for problem in stats[0].pose_graph_problems:
            print(f"dream-bt bench memory: warning: {args.posegraph}: {problem}", file=sys.stderr)
        presets = summarise(stats, len(frames) - 1)
        reint = reintegration_benchmark(log, args.keyframes, depth_stride=args.depth_stride)
        elapsed = time.perf_counter() - start
    dream, dyn = presets["dream"]["footprint_mb"], presets["dynamem"]["footprint_mb"]
    result: dict[str, Any] = {
        "log": getattr(args, "log_label", None) or (str(args.log_dir) if args.log_dir else "synthetic tour"),
        "frames_first_pass": len(frames),
        "frames_replayed": len(sequence),
        "presets": presets,
        "ratio": {
            "after_first_pass": round(dyn["after_first_pass"] / dream["after_first_pass"], 2),
            "final": round(dyn["final"] / dream["final"], 2),
        },
        "reintegration": reint,
        "rss_mb": process_rss(),
        "wall_s": round(elapsed, 1),
        "torch_threads": torch.get_num_threads(),
        "depth_stride": args.depth_stride,
        "load_average": _load_average(),
    }
    print(format_table(result))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
    return 0


def _run_repair(log: LogReader, frames: list[int], args: argparse.Namespace) -> int:
    """`--repair`: the map-repair experiment on the selected frames (see `memory.repair`)."""
    from memory.repair import SlipExperiment, format_slip_result, run_slip_experiment

    exp = SlipExperiment(frames=tuple(frames))
    cfg = MemoryConfig.preset("dream", depth_stride=args.depth_stride)
    start = time.perf_counter()
    result = run_slip_experiment(log, exp, cfg)
    result["wall_s"] = round(time.perf_counter() - start, 1)
    result["load_average"] = _load_average()
    print(format_slip_result(result))
    print(f"load average at the end: {' '.join(f'{x:.1f}' for x in result['load_average'])}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
    return 0


def _load_average() -> list[float]:
    try:
        return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:  # pragma: no cover - not Linux
        return []


def main(argv: Sequence[str] | None = None) -> int:
    """`python -m memory.bench ...` (the same as `dream-bt bench memory ...`)."""
    parser = argparse.ArgumentParser(prog="dream-bt bench memory", description=__doc__.splitlines()[0])
    add_bench_memory_arguments(parser)
    return run_bench_memory(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
