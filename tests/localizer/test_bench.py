"""The ablation harness on a tiny run (S1, three viewpoints, 12 episodes) and its command line.

The tiny run uses the default seed and asserts what holds for any seed: the counts add up, each stage lets through
no more than the one before, every verdict is counted, and the run is deterministic. Which variant wins is a
measured property of the full benchmark (docs/localizer.md), not something a test can pin with a chosen seed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from memory.localizer.minilm import MiniLMTextEncoder
from skills.bench.localizer import (
    STAGES,
    VARIANTS,
    BenchConfig,
    BenchResult,
    add_bench_localizer_arguments,
    command_line,
    format_table,
    main,
    run_bench,
    simulated_models,
)
from skills.bench.tour import TourConfig


@pytest.fixture(scope="module")
def tiny(minilm: MiniLMTextEncoder) -> tuple[BenchConfig, BenchResult]:
    cfg = BenchConfig(episodes=12, scenes=("S1",), tour=TourConfig(max_viewpoints=3), absent_per_scene=2)
    return cfg, run_bench(cfg, simulated_models(cfg.seed, cfg.verifier), log=lambda s: None)


def test_tiny_run_counts_add_up_and_stages_filter(tiny: tuple[BenchConfig, BenchResult]) -> None:
    cfg, result = tiny
    assert cfg.seed == BenchConfig().seed  # the default seed, not one picked for its outcome
    data = result.to_json()
    assert data["episodes"] == 12 and len(result.episodes) == 12
    for v in VARIANTS:
        rate = data["success"][v]
        assert rate["trials"] == 12 and rate["successes"] == sum(e.ok[v] for e in result.episodes)
        lo, hi = rate["wilson95"]
        assert 0.0 <= lo <= rate["rate"] <= hi <= 1.0
    for e in result.episodes:
        # a stage sees only what the one before let through, and a variant can only be right where it answered
        assert e.stages["retrieved"] >= e.stages["detected"] >= e.stages["verified"]
        assert e.ok["detector"] <= e.stages["detected"] and e.ok["full"] <= e.stages["verified"]
        assert e.ok["retrieval"] <= e.stages["retrieved"]
        # the verifier is asked about each candidate it judged, and accepts at most one
        assert e.verdicts["accepted_on"] + e.verdicts["accepted_off"] == int(e.stages["verified"])
        assert sum(e.verdicts.values()) <= cfg.localizer.max_images * cfg.localizer.max_candidates_per_image
        if e.stages["verified"]:
            assert e.ok["full"] == (e.verdicts["accepted_on"] == 1)
    passed = [data["stages"][st]["successes"] for st in STAGES]
    assert passed == sorted(passed, reverse=True)
    assert data["absent_not_found"]["trials"] == 2
    tour = data["tours"]["S1"]
    assert tour["frames"] > 20 and tour["queryable"] >= 5 and tour["collisions"] == 0
    json.dumps(data)
    table = format_table(result, cfg)
    assert "12 query episodes" in table and f"seed {cfg.seed}" in table
    assert f"command: {command_line(cfg)}" in table and "--episodes 12 --seed 0 --scenes S1" in table
    full = result.success("full")
    assert f"{full.successes}/12" in table and "Wilson 95 %" in table


def test_tiny_run_is_deterministic(tiny: tuple[BenchConfig, BenchResult], minilm: MiniLMTextEncoder) -> None:
    cfg, result = tiny
    again = run_bench(cfg, simulated_models(cfg.seed, cfg.verifier), log=lambda s: None)
    assert [(e.query, e.ok, e.verdicts) for e in again.episodes] == [
        (e.query, e.ok, e.verdicts) for e in result.episodes
    ]


def test_arguments_and_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_bench_localizer_arguments(parser)
    args = parser.parse_args([])
    assert args.episodes == 300 and args.seed == 0 and args.json is None and args.encoder == "sim"
    assert main(["--scenes", "S9", "--json", str(tmp_path / "out.json")]) == 2
    err = capsys.readouterr().err
    assert "unknown scene 'S9'" in err and "Traceback" not in err
    assert main(["--episodes", "0"]) == 2
    assert main(["--verifier-false-accept-peak", "1.5"]) == 2
    assert "--verifier-false-accept-peak 1.5" in capsys.readouterr().err
    assert main(["--encoder", "siglip"]) == 2  # no --siglip-path: a clear ModelFolderError, exit 2
    assert "siglip_path is not set" in capsys.readouterr().err
