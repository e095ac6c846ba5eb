"""`dream-bt bench tasks` (Table I): the harness, not how well the robot does the task, which is the full
benchmark's job. Stage-conditioned denominators, the same trials for both presets, the goals, the outputs, and
Ray giving the results of a serial run.

The short run below is the CI's: two trials per scene and preset with a short robot-time limit, so that the
whole pipeline (trials, Table I, JSON, chart, and Table II from the trials' logs) runs in about a minute.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from dream_bt.app.cli import main
from dream_bt.testing.leaf import tick_leaf
from drivers.sim.human import place_at_random
from drivers.sim.scene import load_scene
from skills.bench.manip_trial import trial_rng
from skills.bench.processes import run_in_processes, run_on_ray
from skills.bench.task_trial import TaskResult, run_task_trial
from skills.bench.tasks import TaskBenchConfig, bench_json, format_markdown, scene_rates, trial_specs


def result(preset: str, nav: bool, pick: bool, place: bool, scene: str = "S3") -> TaskResult:
    stage = "" if place else ("navigation" if not nav else ("pickup" if not pick else "place"))
    return TaskResult(scene, 0, 0, preset, "lemon", "green bowl", "table_1", "SUCCESS" if place else "FAILURE",
                      nav, pick, place, place, stage, "" if place else "why")  # fmt: skip


def test_each_stage_is_counted_over_the_trials_that_reached_it() -> None:
    trials = [result("dream", *row) for row in ((True, True, True), (True, True, False), (True, False, False))]
    trials.append(result("dream", False, False, False))
    rates = scene_rates(trials)
    shown = {m: (r.successes, r.trials) for m, r in rates.items()}
    assert shown == {"navigation": (3, 4), "pickup": (2, 3), "place": (1, 2), "long_term": (1, 4)}


def test_the_goals_compare_the_presets_by_their_intervals() -> None:
    cfg = TaskBenchConfig(scenes=("S3",), trials=10)
    trials = [result("dream", True, True, True) for _ in range(10)]
    trials += [result("dynamem", True, True, k < 2) for k in range(10)]
    summary = bench_json(cfg, trials)
    verdicts = {g["goal"].split(" (")[0]: g["verdict"] for g in summary["goals"]}
    assert verdicts["dream long-term >= 85% in every scene"] == "met"
    assert verdicts["dream clearly above dynamem in S3"] == "met"
    assert verdicts["dream clearly above dynamem in S4"] == "not run"
    assert summary["presets"]["dynamem"]["S3"]["long_term"] == {
        "success": 2, "trials": 10, "rate": 0.2, "wilson95": pytest.approx([0.0567, 0.5098], abs=1e-3),
    }  # fmt: skip
    assert "| S3 | dynamem | 10/10 = 1.00" in format_markdown(summary)


def test_both_presets_run_the_same_trials_with_the_object_at_a_seeded_random_place() -> None:
    specs = trial_specs(TaskBenchConfig(scenes=("S1", "S2"), trials=2))
    assert [(s.scene, s.index, s.preset) for s in specs[:4]] == [
        ("S1", 0, "dream"), ("S1", 0, "dynamem"), ("S1", 1, "dream"), ("S1", 1, "dynamem"),
    ]  # fmt: skip
    assert specs[0].sim_seed == specs[1].sim_seed
    scene = load_scene("S1")
    one, on = place_at_random(scene, "orange", trial_rng(0, "S1", 3, "placement"))
    again, _ = place_at_random(scene, "orange", trial_rng(0, "S1", 3, "placement"))
    moved = next(o for o in one.objects if o.name == "orange")
    assert moved == next(o for o in again.objects if o.name == "orange")
    assert moved.on == on and moved.at != next(o for o in scene.objects if o.name == "orange").at


@pytest.mark.slow
def test_the_short_run_writes_table_i_its_json_and_its_chart(tmp_path: Path) -> None:
    out = tmp_path / "out"
    flags = ["--trials", "2", "--time-limit", "8", "--jobs", "2", "--out", str(out), "--memory"]
    assert main(["bench", "tasks", *flags]) == 0
    summary = json.loads((out / "table_i.json").read_text())
    assert summary["command"].startswith("dream-bt bench tasks --scenes S1,S2,S3,S4 --trials 2")
    assert set(summary["presets"]) == {"dream", "dynamem"}
    for rows in summary["presets"].values():
        assert set(rows) == {"S1", "S2", "S3", "S4"}
        for row in rows.values():
            assert row["navigation"]["attempts"] == 2 and row["long_term"]["trials"] == 2
            assert row["pickup"]["attempts"] == row["navigation"]["success"]
            assert row["place"]["attempts"] == row["pickup"]["success"]
    assert len(summary["trials"]) == 16
    streamed = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert [(t["scene"], t["index"], t["preset"]) for t in streamed] == [
        (t["scene"], t["index"], t["preset"]) for t in summary["trials"]
    ]
    assert all(t["stage"] and t["reason"] for t in summary["trials"] if not t["success"])
    assert "| scene | preset | navigation | pickup | place | long-term |" in (out / "table_i.md").read_text()
    assert (out / "table_i.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Table II: every scene's dream logs replayed through both presets, the same frames for each.
    assert set(summary["memory"]) == {"S1", "S2", "S3", "S4"}
    for row in summary["memory"].values():
        assert row["logs"] == 2 and row["dream"]["frames"] == row["dynamem"]["frames"] > 0
        assert row["dynamem"]["footprint_mb"] >= row["dream"]["footprint_mb"] > 0
    assert (out / "table_ii.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (out / "logs").iterdir()) == [f"S{s}-{k}" for s in range(1, 5) for k in (0, 1)]


@pytest.mark.slow
def test_ray_runs_the_trials_with_the_results_of_a_serial_run() -> None:
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    specs = trial_specs(TaskBenchConfig(scenes=("S2",), trials=1, time_limit_s=5.0))
    serial = [r.to_json(timing=False) for r in run_in_processes(run_task_trial, specs, tick_leaf, 1)]
    on_ray = [r.to_json(timing=False) for r in run_on_ray(run_task_trial, specs, tick_leaf, "local", jobs=2)]
    assert on_ray == serial
    assert [r["preset"] for r in on_ray] == ["dream", "dynamem"]
