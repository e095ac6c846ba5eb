"""Redundancy-Aware Memory Pruning: which branch a pose-graph update takes (DREAM Sec. III-A).

For every stored keyframe that the update names, the pose its data was integrated with is compared with its
optimised pose; it is pose-inconsistent when ‖Δt‖ > τ_trans or Δθ > τ_rot. With K the keyframes, K_u the
inconsistent ones, K_sm / K_rt the last w_sm / w_rt keyframes:

- |K_u| / |K| > ρ_L: loop-aware global reintegration (reset, reintegrate all keyframes in order);
- |K_u ∩ K_sm| / |K_sm| > ρ_M and |K_u ∩ K_rt| > 0: regional reintegration of the short-term window;
- |K_u ∩ K_rt| > 0: local refresh of the real-time window;
- otherwise nothing.

This module only decides; `SpatialMemory.apply_pose_graph_update` carries the decision out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from memory.config import MemoryConfig
from memory.geometry import pose_difference


class RmpBranch(StrEnum):
    """What a pose-graph update does to the voxel memory."""

    GLOBAL = "global"
    REGIONAL = "regional"
    LOCAL = "local"
    NONE = "none"
    DISABLED = "disabled"  # the DynaMem preset: poses are recorded, the memory is left as it is


@dataclass
class RmpDecision:
    """The branch and the keyframes involved.

    Attributes:
        branch: the RMP branch.
        inconsistent: ids of the pose-inconsistent keyframes (K_u), oldest first.
        refresh: ids of the keyframes to reintegrate, oldest first (all keyframes for GLOBAL).
        n_keyframes: |K|.
    """

    branch: RmpBranch
    inconsistent: list[int] = field(default_factory=list)
    refresh: list[int] = field(default_factory=list)
    n_keyframes: int = 0


def is_inconsistent(integration_pose: np.ndarray, optimised_pose: np.ndarray, config: MemoryConfig) -> bool:
    """Whether a keyframe's optimised pose moved by more than τ_trans or turned by more than τ_rot."""
    dt, dtheta = pose_difference(integration_pose, optimised_pose)
    return dt > config.tau_trans or dtheta > config.tau_rot_deg


def _changed(a: np.ndarray, b: np.ndarray) -> bool:
    return not np.allclose(a, b, rtol=0.0, atol=1e-9)


def decide(
    keyframe_ids: Sequence[int],
    integration_poses: Mapping[int, np.ndarray],
    optimised_poses: Mapping[int, np.ndarray],
    config: MemoryConfig,
) -> RmpDecision:
    """The RMP branch for an update.

    Args:
        keyframe_ids: the stored keyframes, oldest first (K).
        integration_poses: the pose each keyframe was integrated with.
        optimised_poses: the update's optimised poses; keyframes it does not name are consistent.
        config: thresholds and windows.

    Returns:
        The decision. Refreshing branches list only the window's keyframes whose optimised pose differs from the
        integration pose at all (refreshing the others would change nothing).
    """
    if not config.rmp:
        return RmpDecision(RmpBranch.DISABLED, n_keyframes=len(keyframe_ids))
    ids = list(keyframe_ids)
    n = len(ids)
    if n == 0:
        return RmpDecision(RmpBranch.NONE)
    inconsistent = [
        i for i in ids if i in optimised_poses and is_inconsistent(integration_poses[i], optimised_poses[i], config)
    ]
    ku = set(inconsistent)
    k_sm = ids[-config.w_sm :]
    k_rt = ids[-config.w_rt :]
    n_sm = sum(1 for i in k_sm if i in ku)
    n_rt = sum(1 for i in k_rt if i in ku)

    def moved(window: Sequence[int]) -> list[int]:
        return [i for i in window if i in optimised_poses and _changed(integration_poses[i], optimised_poses[i])]

    if len(ku) / n > config.rho_l:
        return RmpDecision(RmpBranch.GLOBAL, inconsistent, list(ids), n)
    if n_sm / len(k_sm) > config.rho_m and n_rt > 0:
        return RmpDecision(RmpBranch.REGIONAL, inconsistent, moved(k_sm), n)
    if n_rt > 0:
        return RmpDecision(RmpBranch.LOCAL, inconsistent, moved(k_rt), n)
    return RmpDecision(RmpBranch.NONE, inconsistent, [], n)
