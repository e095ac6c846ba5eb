"""`dream-bt bench manipulation`: the harness (arguments, seeded choices, the tabletop scene, scoring on the truth,
the JSON), not how well the robot grasps, which is the full benchmark's job.

The slow tests run one tabletop trial per heuristic configuration, from one process and from two.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from dream_bt.app.cli import main
from dream_bt.testing.leaf import tick_leaf
from drivers.sim.scene import load_scene
from drivers.sim.simulator import make_sim
from skills.bench.manip_trial import BASKET, HARM_KINDS, ManipResult, choose_pick_and_place, reached_basket
from skills.bench.manipulation import ManipBenchConfig, bench_json, format_table, run_trials, trial_specs
from skills.bench.stats import wilson_interval
from skills.bench.tabletop import (
    ABLATION_OBJECTS,
    DEPTH_RANGE_M,
    TABLE,
    TabletopTrialSpec,
    ablation_configs,
    run_tabletop_trial,
    tabletop_scene,
)

TIMING = {
    "ik_ms": {"median": 0.4, "p95": 0.7},
    "ik_near_ms": {"median": 0.2, "p95": 0.3},
    "plan_ms": {"median": 27.0, "p95": 54.0},
    "ruckig_us": {"median": 4.0, "p95": 5.0},
}


@pytest.mark.parametrize(
    ("flags", "named", "expected"),
    [
        (["--scenes", "S9"], "--scenes", "expected built-in scenes"),
        (["--trials", "-1"], "--trials", "expected at least 0"),
        (["--ablation-trials", "-3"], "--ablation-trials", "expected at least 0"),
        (["--jobs", "0"], "--jobs", "expected at least 1"),
        (["--grasp-server", "ftp://host:1234"], "--grasp-server", "expected an http:// or https:// URL"),
        (["--grasp-server", "localhost:1234"], "--grasp-server", "expected an http:// or https:// URL"),
        (["--time-limit", "0"], "--time-limit", "expected a positive number"),
    ],
)
def test_bad_input_is_refused_with_one_line_naming_the_flag_and_exit_2(
    flags: list[str], named: str, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "manipulation", *flags]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"dream-bt bench manipulation: {named}") and expected in err


def test_each_trial_picks_a_seeded_graspable_item_and_a_seeded_bowl() -> None:
    scene = load_scene("S2")
    items = {o.name for o in scene.objects if o.graspable and not o.container}
    bowls = {o.name for o in scene.objects if o.container == "bowl"}
    choices = [choose_pick_and_place(scene, 0, k) for k in range(20)]
    assert choices == [choose_pick_and_place(load_scene("S2"), 0, k) for k in range(20)]
    assert {pick for pick, _ in choices} <= items and {bowl for _, bowl in choices} <= bowls
    assert len({pick for pick, _ in choices}) > 3 and len({bowl for _, bowl in choices}) > 1
    # Another seed gives other trials; a scene's trial does not depend on which other scenes run.
    assert [choose_pick_and_place(scene, 1, k) for k in range(20)] != choices


def test_the_tabletop_scene_is_seeded_clears_the_table_and_starts_the_robot_clear_at_its_edge() -> None:
    table = load_scene("S1").furniture_by_name[TABLE]
    for j in range(len(ABLATION_OBJECTS)):
        scene, name = tabletop_scene(0, j)
        assert (scene, name) == tabletop_scene(0, j) and name == ABLATION_OBJECTS[j]
        assert [o.name for o in scene.objects if o.on == TABLE] == [name]
        placed = scene.object(name)
        # In the table's frame: 0.08 to 0.25 m in from the +x edge, the footprint on the top.
        depth = table.pose.x + table.size[0] / 2 - placed.at[0]
        assert DEPTH_RANGE_M[0] <= depth <= DEPTH_RANGE_M[1]
        assert abs(placed.at[1] - table.pose.y) + math.hypot(*placed.extents[:2]) / 2 < table.size[1] / 2
        assert scene.human.mode == "never"
        make_sim(scene, seed=j, width=32, height=24)  # raises ValueError where the start pose collides
    assert tabletop_scene(1, 0) != tabletop_scene(0, 0)
    scene, _ = tabletop_scene(0, 0)
    front = scene.start.x - 0.74 / 2
    assert scene.start.theta == pytest.approx(math.pi) and front - (table.pose.x + 0.6) == pytest.approx(0.10)


def test_every_configuration_gets_the_same_placements_and_the_proposal_rows_need_a_server() -> None:
    cfg = ManipBenchConfig(scenes=("S1",), trials=0, ablation_trials=3)
    specs = trial_specs(cfg)
    assert [(s.configuration.name, s.index) for s in specs if isinstance(s, TabletopTrialSpec)] == [
        (row, j) for row in ("heuristic, single stage", "heuristic, two stage") for j in range(3)
    ]
    assert {s.sim_seed for s in specs[:3]} == {s.sim_seed for s in specs[3:]}
    assert len(ablation_configs("http://localhost:9000")) == 4


def test_a_pickup_succeeds_on_the_truth_only_when_the_object_reached_the_basket() -> None:
    def session(events: list[tuple[str, str]], support: str) -> SimpleNamespace:
        log = [SimpleNamespace(kind=k, detail=d) for k, d in events]
        truth = SimpleNamespace(object_support=lambda name: support)
        return SimpleNamespace(sim=SimpleNamespace(events=log, ground_truth=truth))

    assert reached_basket(session([("release", "apple -> robot_basket")], "red bowl"), "apple")
    assert reached_basket(session([], BASKET), "apple")
    assert not reached_basket(session([("release", "apple -> table_1 (slipped)")], "table_1"), "apple")
    assert not reached_basket(session([("release", "pineapple -> robot_basket")], "floor"), "apple")


def scene_result(index: int, picked: bool, placed: bool) -> ManipResult:
    r = ManipResult("scene", "S1", index, 0, "orange", bowl="red bowl", status="SUCCESS" if placed else "FAILURE")
    r.pickup_attempted, r.pickup_success = True, picked
    r.place_attempted, r.place_success, r.success = picked, placed, placed
    r.stage = "" if placed else ("place" if picked else "pickup")
    r.events = [] if picked else ["tipped: orange: by left_finger_0 at 0.04 m of 0.07 m"]
    return r


def test_the_json_counts_each_stage_over_its_own_attempts_and_marks_the_targets() -> None:
    cfg = ManipBenchConfig(scenes=("S1",), trials=3, ablation_trials=0)
    results = [scene_result(0, True, True), scene_result(1, True, False), scene_result(2, False, False)]
    data = bench_json(cfg, results, TIMING)
    s1 = data["scenes"]["S1"]
    assert s1["trials"] == 3 and s1["pickup"]["success"] == 2 and s1["pickup"]["attempts"] == 3
    assert s1["place"]["success"] == 1 and s1["place"]["attempts"] == 2
    assert s1["place"]["wilson95"] == pytest.approx(list(wilson_interval(1, 2)))
    assert s1["failures_by_stage"] == {"place": 1, "pickup": 1}
    assert data["ablation"] == {} and data["ik_ms"]["median"] == 0.4 and data["seed"] == 0
    verdicts = {t["target"]: t["verdict"] for t in data["targets"]}
    assert verdicts["pickup >= 90 % in every scene"] == "missed" and verdicts["IK median < 1 ms"] == "met"
    assert verdicts["two stage clearly above single stage (Wilson 95 % apart)"] == "not run"
    assert [t["index"] for t in data["trials"]] == [0, 1, 2] and data["trials"][2]["events"]
    table = format_table(data).splitlines()
    assert [line.split()[:3] for line in table if line.startswith("S1 ")] == [["S1", "2/3", "0.67"]]
    assert "  missed   place >= 90 % in every scene: S1 1/2" in table


def test_a_timing_only_run_writes_the_json_with_empty_blocks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "manip.json"
    argv = ["bench", "manipulation", "--scenes", "S1", "--trials", "0", "--ablation-trials", "0", "--seed", "3"]
    assert main([*argv, "--json", str(out)]) == 0
    captured = capsys.readouterr()
    assert "dream-bt bench manipulation --scenes S1 --trials 0 --seed 3" in captured.err and "(seed 3)" in captured.err
    data = json.loads(out.read_text())
    assert set(data) >= {"command", "seed", "scenes", "ablation", "ik_ms", "plan_ms", "ruckig_us", "trials"}
    assert data["scenes"] == {} and data["ablation"] == {} and data["trials"] == []
    assert data["plan_ms"]["median"] > 0 and "OMPL plan median" in captured.out


@pytest.fixture(scope="module")
def tabletop_trials() -> tuple[list[TabletopTrialSpec], list[ManipResult]]:
    """The apple (trial 1) picked once per heuristic configuration, in this process."""
    specs = [TabletopTrialSpec(1, 0, row, time_limit_s=90.0) for row in ablation_configs("")]
    return specs, [run_tabletop_trial(spec, tick_leaf) for spec in specs]


@pytest.mark.slow
def test_one_tabletop_trial_per_configuration_runs_and_is_scored_from_the_truth(
    tabletop_trials: tuple[list[TabletopTrialSpec], list[ManipResult]],
) -> None:
    specs, results = tabletop_trials
    for spec, r in zip(specs, results, strict=True):
        assert (r.kind, r.object, r.configuration, r.index) == ("tabletop", "apple", spec.configuration.name, 1)
        assert isinstance(r.success, bool) and r.success == r.pickup_success
        assert r.pickup_attempted == (r.stats["Pickup"]["attempts"] > 0)
        # A success is the basket as the support and Pickup's own success: what a failed leaf's clean-up put into
        # the basket is not a pickup.
        picked = r.stats["Pickup"].get("succeeded", 0) > 0
        assert picked or not r.success
        assert r.success or not (picked and r.support == BASKET)
        assert r.success or (r.stage in ("localize", "pickup", "timeout") and r.reason)
        assert all(e.split(":")[0] in HARM_KINDS and e.split(": ", 1)[1].startswith("apple") for e in r.events)
        assert r.robot_time_s > 0 and not r.place_attempted


@pytest.mark.slow
def test_two_jobs_give_what_one_process_gives(
    tabletop_trials: tuple[list[TabletopTrialSpec], list[ManipResult]],
) -> None:
    specs, serial = tabletop_trials
    parallel = list(run_trials(specs, tick_leaf, jobs=2))
    assert [r.to_json(timing=False) for r in parallel] == [r.to_json(timing=False) for r in serial]
