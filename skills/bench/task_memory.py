"""Table II from the task trials' own logs (`dream-bt bench tasks --memory`): both memory presets replay each log
the `dream` trials recorded, side by side, and report footprint and per-frame update time per scene.

A trial's log is the RGB-D stream the memory was given, with SLAM's poses and pose-graph updates, in the replay
layout (`drivers.sim.recording`). Each log is replayed into a fresh memory per preset with those updates
(`memory.replay.replay`: every frame read and encoded once, then added to both), so the two presets see exactly
the same frames; the encoder is the replay's fixed colour projection, not timed. Per scene: the final and peak
footprint and the median per-frame update time of each preset, over that scene's logs; and a picture of
footprint and update time against frame count (`table_ii.png`).
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

import numpy as np

from memory.logformat import LogReader, read_pose_graph
from memory.replay import MB, replay

PRESETS = ("dream", "dynamem")


def replay_log(log_dir: Path) -> dict[str, dict[str, Any]]:
    """Replay one trial's log into both presets.

    Returns:
        Per preset: frames, final and peak footprint (MB), median and p95 update time (ms), and the per-frame
        series of both.

    Raises:
        LogFormatError: the log is not in the replay layout.
    """
    log = LogReader(log_dir)
    graph = log_dir / "pose-graph.jsonl"
    updates = read_pose_graph(graph) if graph.is_file() else []
    stats = replay(log, PRESETS, pose_graph=updates, progress=False)
    out: dict[str, dict[str, Any]] = {}
    for st in stats:
        ms = np.asarray(st.update_s) * 1000.0
        mb = np.asarray(st.footprint_b, np.float64) / MB
        out[st.preset] = {
            "frames": int(ms.size),
            "footprint_mb": {"final": round(float(mb[-1]), 2), "peak": round(float(mb.max()), 2)},
            "update_ms": {"median": round(float(np.median(ms)), 2), "p95": round(float(np.percentile(ms, 95)), 2)},
            "series": {"footprint_mb": [round(float(v), 2) for v in mb], "update_ms": [round(float(v), 2) for v in ms]},
        }
    return out


def table_ii(logs: dict[str, list[Path]]) -> dict[str, Any]:
    """Every scene's logs replayed; per scene and preset the medians over its logs.

    Args:
        logs: per scene, the log folders of its `dream` trials.
    """
    scenes: dict[str, Any] = {}
    for scene, dirs in logs.items():
        runs = [replay_log(d) for d in dirs if (d / "timestamps.txt").is_file()]
        if not runs:
            continue
        row: dict[str, Any] = {"logs": len(runs), "runs": runs}
        for preset in PRESETS:
            mine = [r[preset] for r in runs if r[preset]["frames"]]
            row[preset] = {
                "frames": sum(r["frames"] for r in mine),
                "footprint_mb": round(statistics.median(r["footprint_mb"]["final"] for r in mine), 2),
                "peak_mb": round(max(r["footprint_mb"]["peak"] for r in mine), 2),
                "update_ms": round(statistics.median(r["update_ms"]["median"] for r in mine), 2),
            }
        scenes[scene] = row
    return scenes


def format_table_ii(memory: dict[str, Any]) -> str:
    """Table II as Markdown: per scene, both presets' footprint and per-frame update time."""
    lines = [
        "| scene | logs | frames | dream footprint (MB) | dynamem footprint (MB) | dream update (ms) "
        "| dynamem update (ms) |",
        "|---|---|---|---|---|---|---|",
    ]
    for scene, row in memory.items():
        d, y = row["dream"], row["dynamem"]
        lines.append(
            f"| {scene} | {row['logs']} | {d['frames']} | {d['footprint_mb']:.1f} (peak {d['peak_mb']:.1f}) | "
            f"{y['footprint_mb']:.1f} (peak {y['peak_mb']:.1f}) | {d['update_ms']:.1f} | {y['update_ms']:.1f} |"
        )
    return "\n".join(lines)


def draw_table_ii(memory: dict[str, Any], path: Path) -> None:
    """Footprint and update time against frame count, one line per preset and log, one column per scene."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = list(memory)
    fig, axes = plt.subplots(2, max(1, len(scenes)), figsize=(4 * max(1, len(scenes)), 6), squeeze=False)
    colours = {"dream": "tab:blue", "dynamem": "tab:orange"}
    for col, scene in enumerate(scenes):
        for run in memory[scene]["runs"]:
            for preset in PRESETS:
                series = run[preset]["series"]
                label = preset if run is memory[scene]["runs"][0] else None
                axes[0][col].plot(series["footprint_mb"], color=colours[preset], linewidth=1, label=label)
                axes[1][col].plot(series["update_ms"], color=colours[preset], linewidth=0.6, alpha=0.7)
        axes[0][col].set_title(scene)
        axes[1][col].set_xlabel("frame")
    axes[0][0].set_ylabel("footprint (MB)")
    axes[1][0].set_ylabel("update time (ms)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


__all__ = ["draw_table_ii", "format_table_ii", "replay_log", "table_ii"]
