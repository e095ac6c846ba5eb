"""The configuration holds the paper's parameters and the two presets."""

from __future__ import annotations

import pytest

from memory.config import MemoryConfig, MemoryConfigError


def test_defaults_are_the_papers() -> None:
    cfg = MemoryConfig()
    assert cfg.voxel_size == 0.05
    assert cfg.max_depth == 3.0
    assert (cfg.tau_trans, cfg.tau_rot_deg) == (0.1, 5.0)
    assert (cfg.w_sm, cfg.w_rt) == (50, 10)
    assert cfg.rho_l == pytest.approx(2 / 3) and cfg.rho_m == pytest.approx(1 / 3)
    assert (cfg.l_mc, cfg.l_k) == (500, 100)
    assert cfg.ground_threshold == 0.2
    assert cfg.feature_dim == 1152
    assert cfg.rmp and cfg.prune and not cfg.retain_all_features


def test_dynamem_preset_is_the_same_memory_without_rmp() -> None:
    dyn = MemoryConfig.preset("dynamem")
    assert not dyn.rmp and not dyn.prune and dyn.retain_all_features and dyn.retain_all_images
    assert dyn.voxel_size == MemoryConfig().voxel_size and dyn.removal_epsilon == MemoryConfig().removal_epsilon


def test_bad_values_and_names_are_rejected() -> None:
    with pytest.raises(MemoryConfigError, match="voxel_size"):
        MemoryConfig(voxel_size=0)
    with pytest.raises(MemoryConfigError, match="rho_l"):
        MemoryConfig(rho_l=1.5)
    with pytest.raises(MemoryConfigError, match="unknown memory preset"):
        MemoryConfig.preset("fast")
    with pytest.raises(MemoryConfigError, match="override"):
        MemoryConfig.preset("dream", no_such_field=1)


def test_round_trip_through_a_dict() -> None:
    cfg = MemoryConfig.preset("dynamem", up=(0.0, -1.0, 0.0))
    assert MemoryConfig.from_dict(cfg.to_dict()) == cfg


def test_the_configuration_imports_without_torch() -> None:
    import subprocess
    import sys

    code = "import sys, memory.config; assert 'torch' not in sys.modules, 'memory.config loaded torch'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_preset_sets_the_memory_policy_and_keeps_the_geometry_a_file_chose() -> None:
    mine = MemoryConfig(voxel_size=0.08)
    dyn = mine.with_preset("dynamem")
    assert (dyn.voxel_size, dyn.rmp, dyn.prune, dyn.retain_all_images) == (0.08, False, False, True)
    assert dyn.with_preset("dream") == mine
