"""One configuration file with the paper's defaults; bad files are refused at their line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import cli_env  # type: ignore[import-not-found]

from dream_bt.app.config import ConfigError, DreamConfig, dump_config, load_config


def test_defaults_are_the_papers() -> None:
    config = DreamConfig()
    assert config.memory.voxel_size == 0.05 and config.memory.max_depth == 3.0
    assert (config.memory.tau_trans, config.memory.tau_rot_deg) == (0.1, 5.0)
    assert (config.memory.w_sm, config.memory.w_rt, config.memory.l_mc, config.memory.l_k) == (50, 10, 500, 100)
    assert config.memory.ground_threshold == 0.2
    assert config.navigation.min_goal_distance == config.navigation.docking_distance == 0.85
    assert config.navigation.horizon_waypoints == 16
    assert (config.navigation.focus_radius, config.navigation.stale_distance) == (2.0, 0.5)
    assert config.manipulation.pregrasp_offset == 0.25 and config.manipulation.gripper_step == 0.005
    assert config.manipulation.place_margin == 0.1 and config.runner.rate_hz == 10.0


def test_a_file_overrides_some_values_and_round_trips(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text("runner: {rate_hz: 20}\nmemory:\n  l_mc: 300\n  up: [0, -1, 0]\n")
    config = load_config(path)
    assert config.runner.rate_hz == 20.0 and config.memory.l_mc == 300 and config.memory.up == (0.0, -1.0, 0.0)
    assert config.memory.voxel_size == 0.05
    again = tmp_path / "again.yaml"
    again.write_text(dump_config(config))
    assert load_config(again) == config


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("runer: {}\n", 1, "unknown section 'runer'"),
        ("memory:\n  voxel: 1\n", 2, "'voxel' is not a setting of memory"),
        ("memory:\n  l_mc: many\n", 2, "memory.l_mc: expected an integer"),
        ("memory:\n  l_mc: 2.5\n", 2, "expected an integer"),
        ("memory:\n  voxel_size: -1\n", 2, "expected a positive number"),
        ("memory: [1, 2]\n", 1, "must be a mapping"),
        ("a: &x [1]\nb: *x\n", 1, "anchors"),
        ("runner: {rate_hz: 1\n", 2, "malformed YAML"),
    ],
)
def test_bad_files_are_refused_at_their_line(tmp_path: Path, text: str, line: int, words: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}:{line}: ")
    assert words in str(info.value)


def test_the_localizer_section_takes_model_folders(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text("localizer:\n  siglip_path: /models/siglip\n  detector_threshold: 0.2\n")
    config = load_config(path)
    assert config.localizer.siglip_path == Path("/models/siglip")
    assert config.localizer.detector_threshold == 0.2 and config.localizer.retrieval_threshold == 0.05
    path.write_text("localizer:\n  siglip_path: 3\n")
    with pytest.raises(ConfigError, match="expected a path"):
        load_config(path)


def test_the_configuration_loads_no_model_library() -> None:
    # `dream-bt config` and importing the configuration must stay light: no torch (1.7 s) on the way.
    code = (
        "import io, sys, contextlib\n"
        "import dream_bt.app.config\n"
        "from dream_bt.app.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
        "    assert main(['config']) == 0\n"
        "assert 'voxel_size' in out.getvalue()\n"
        "heavy = [m for m in ('torch', 'transformers', 'open3d', 'cv2') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=cli_env())
    assert done.returncode == 0, done.stderr
