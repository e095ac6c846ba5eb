"""Regional reintegration repairs a map built with slipped poses (issue 9, 1b), on a slice of redkitchen-300.

Frames 0, 10, ..., 290 there and back (59 positions); every 4th position is a keyframe; from position 35 on the
poses slip by 0.15 m and 2°: as in the full experiment (slip from 346, keyframe at 348), the slip starts just
before a keyframe, so the frames in between (here one, there two), attached to the last unslipped keyframe, are
the only ones no keyframe correction can move. One pose-graph update gives the keyframes their true poses. The
repaired map must agree with the true-pose map: at least 95 % of its voxels within 5 cm of it, at most 5 % more
voxels. (The full experiment: `dream-bt bench memory LOG --repair`.)
"""

from __future__ import annotations

from pathlib import Path

import pytest

from memory.config import MemoryConfig
from memory.logformat import LogReader
from memory.repair import SlipExperiment, run_slip_experiment

pytestmark = pytest.mark.slow


def test_regional_reintegration_repairs_a_slipped_map(shared_dir: Path) -> None:
    root = shared_dir / "data" / "redkitchen-300"
    if not root.is_dir():
        pytest.fail(f"{root} is missing: the shared test data should hold redkitchen-300")
    frames = tuple(range(0, 300, 10))
    exp = SlipExperiment(frames=frames, slip_from=35, keyframe_every=4, feature_dim=32)
    result = run_slip_experiment(
        LogReader(root), exp, MemoryConfig.preset("dream", feature_dim=32), repairs=("regional",)
    )
    r = result["regional"]
    assert r["branch"] == "regional" and r["intermediate"] > 0
    assert r["before"]["within"] < 0.9  # the slip really is visible
    assert r["after"]["within"] >= 0.95
    assert r["after"]["voxel_ratio"] <= 1.05
