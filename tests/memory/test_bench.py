"""The bench command runs both presets side by side and prints the README table (a smoke test, not timed)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from memory.bench import add_bench_memory_arguments, run_bench_memory
from memory.synthetic import write_tour_log


def test_bench_prints_the_table_and_writes_json(tmp_path: Path, capsys) -> None:
    log = write_tour_log(tmp_path / "tour", n_frames=24, shape=(60, 80), laps=1.0)
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    out = tmp_path / "bench.json"
    args = parser.parse_args([str(log), "--keyframes", "4", "--json", str(out), "--no-progress"])
    assert run_bench_memory(args) == 0
    text = capsys.readouterr().out
    assert "| dream |" in text and "| dynamem |" in text and "footprint dynamem / dream" in text
    data = json.loads(out.read_text())
    assert data["frames_first_pass"] == 24 and data["frames_replayed"] == 47
    assert data["reintegration"]["branch"] == "global" and data["reintegration"]["ok"]
    dream, dyn = data["presets"]["dream"], data["presets"]["dynamem"]
    assert dream["frames"] == dyn["frames"] == 47
    assert dyn["footprint_mb"]["final"] > dream["footprint_mb"]["final"]
    assert data["ratio"]["final"] > 1


def test_bench_rejects_a_missing_log(tmp_path: Path, capsys) -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    assert run_bench_memory(parser.parse_args([str(tmp_path / "none"), "--no-progress"])) == 2
    assert "is not a directory" in capsys.readouterr().err
