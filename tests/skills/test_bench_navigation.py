"""`dream-bt bench navigation`: the harness on a tiny run (one scene, two trials, a few seconds of robot time).

The trials here run a stand-in tree (a LookAround cut short by the time limit), not the go-to tree: what is
tested is the harness (seeds, scoring, the JSON, the printed command, identical results from one process and
from two), not how well the robot navigates, which is the full benchmark's job.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from dream_bt.app.cli import build_parser
from dream_bt.testing.leaf import tick_leaf
from skills.bench.astar_timing import far_pairs, time_astar, true_grid_maps
from skills.bench.nav_trial import TrialSpec, choose_target, inline_includes
from skills.bench.navigation import (
    GO_TO_TREE,
    NavBenchConfig,
    bench_json,
    command_line,
    config_from_args,
    run_bench,
    run_bench_navigation,
)
from skills.bench.stats import wilson_interval
from skills.navigation.costmap import build_costmap

ROOM = """size: [8, 8]
start: [2.6, 4.0, 0]
furniture:
  - {name: t1, type: table, size: [1.2, 0.7, 0.75], pose: [3.8, 4.0, 90]}
  - {name: t2, type: table, size: [1.2, 0.7, 0.75], pose: [1.0, 7.2, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: t1, at: [3.7, 4.0]}
"""

STAND_IN = """<root BTCPP_format="4" main_tree_to_execute="GoTo">
  <BehaviorTree ID="GoTo">
    <Sequence><LookAround query="{object}" target="{object_target}"/></Sequence>
  </BehaviorTree>
</root>
"""


@pytest.fixture(scope="module")
def stand_in_tree(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("trees") / "stand_in.xml"
    path.write_text(STAND_IN)
    return path


def tiny_args(tree: Path, out: Path, jobs: int = 1) -> argparse.Namespace:
    argv = ["bench", "navigation", "--scenes", "S1", "--trials", "2", "--seed", "7", "--jobs", str(jobs)]
    argv += ["--time-limit", "3", "--tree", str(tree), "--astar-pairs", "3", "--json", str(out)]
    return build_parser(argv).parse_args(argv)


def test_the_go_to_tree_includes_the_pick_and_place_subtrees_and_inlines_them() -> None:
    text = inline_includes(GO_TO_TREE)
    for tree_id in ("GoTo", "AcquireTarget", "ApproachTarget"):
        assert f'ID="{tree_id}"' in text
    assert "<include" not in text
    assert 'main_tree_to_execute="GoTo"' in text


def test_targets_are_seeded_objects_never_containers() -> None:
    from drivers.sim.scene import load_scene

    containers = {o.name for o in load_scene("S2").objects if o.container}
    picks = [choose_target(TrialSpec("S2", k, 0, "")) for k in range(12)]
    assert picks == [choose_target(TrialSpec("S2", k, 0, "")) for k in range(12)]
    assert not containers & set(picks)
    assert len(set(picks)) > 1


def test_the_astar_timing_runs_on_the_true_s3_map_at_5_cm_between_far_pairs() -> None:
    grids = true_grid_maps("S3")
    assert grids.shape == (240, 280) and grids.obstacle.any() and grids.navigable.any()
    costmap = build_costmap(grids, half_width=0.25, footprint_margin=0.05)
    pairs = far_pairs(costmap, 5, seed=0, min_separation_m=6.0)
    assert pairs == far_pairs(costmap, 5, seed=0, min_separation_m=6.0)
    timing = time_astar("S3", pairs=3)
    assert timing.pairs == 3 and 0 < timing.median_ms <= timing.p95_ms


def test_a_tiny_run_prints_its_command_and_seed_writes_the_json_and_two_jobs_give_the_same_results(
    stand_in_tree: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "nav.json"
    assert run_bench_navigation(tiny_args(stand_in_tree, out), tick_leaf) == 0
    err = capsys.readouterr().err
    cfg = config_from_args(tiny_args(stand_in_tree, out))
    assert f"{command_line(cfg)}  (seed 7)" in err
    assert "--seed 7" in command_line(cfg) and "--trials 2" in command_line(cfg)
    assert err.count("[1/2] S1 #0") == 1 and err.count("[2/2] S1 #1") == 1
    assert "stage acquire: TIMEOUT" in err  # a failed trial says where and why

    data = json.loads(out.read_text())
    s1 = data["scenes"]["S1"]
    assert {"trials", "success", "rate", "wilson95", "failures_by_stage"} <= set(s1)
    assert s1["trials"] == 2 and s1["rate"] == s1["success"] / 2
    assert s1["wilson95"] == pytest.approx(list(wilson_interval(s1["success"], 2)))
    assert set(data["astar_ms"]) >= {"median", "p95"}
    assert data["seed"] == 7 and data["command"] == command_line(cfg)
    assert [t["index"] for t in data["trials"]] == [0, 1]

    serial = {k: v for k, v in data.items() if k not in ("astar_ms", "robot_per_wall")}
    for t in serial["trials"]:
        del t["wall_s"]
    two = NavBenchConfig(**{**cfg.__dict__, "jobs": 2, "astar_pairs": 0})
    results, _ = run_bench(two, tick_leaf, log=lambda s: None)
    parallel = bench_json(two, results, None, timing=False)
    parallel["command"] = serial["command"]  # the command names its --jobs; nothing else may differ
    assert parallel == serial


def test_bad_input_is_refused_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = tiny_args(GO_TO_TREE, tmp_path / "x.json")
    args.scenes = "S9"
    assert run_bench_navigation(args, tick_leaf) == 2
    assert "unknown scene 'S9'" in capsys.readouterr().err


def test_the_on_request_human_moves_the_target_once_after_the_request_and_out_of_view() -> None:
    from drivers.sim import SimConfig, Simulator
    from drivers.sim.scene import HumanSpec, parse_scene

    spec = HumanSpec(target="orange", mode="on_request", count=1, delay_s=1.0)
    sim = Simulator(parse_scene(ROOM, "room.yaml"), seed=0, config=SimConfig(width=64, height=48, human=spec))
    sim.step(3.0)  # the camera looks at the floor, away from the orange: without a request nothing moves
    assert sim.ground_truth.relocations() == []
    sim.human.request(sim.time)
    sim.step(0.5)  # before delay_s
    assert sim.ground_truth.relocations() == []
    sim.step(1.0)
    moves = sim.ground_truth.relocations()
    assert len(moves) == 1 and moves[0].time >= 1.0 + 3.0 and moves[0].to_support != "t1"
    sim.human.request(sim.time)  # count is 1: no second move
    sim.step(3.0)
    assert len(sim.ground_truth.relocations()) == 1
