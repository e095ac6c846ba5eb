"""The simulated SLAM's pose-graph updates, taken through RMP's decision, reach every branch on a tour-like drive.

No images: the SLAM model alone drives a there-and-back route with pans at six stops (the shape of the S1 tour),
and a stand-in for the memory keeps each keyframe's integration pose the way `SpatialMemory` does (a refreshed
keyframe takes its optimised pose; global reintegration takes them all; at most `l_k` keyframes, oldest dropped).
"""

from __future__ import annotations

import functools
import math
from collections import Counter

import numpy as np

from drivers.interfaces import Pose2D
from drivers.sim.slam import SlamConfig, SlamModel
from memory.config import MemoryConfig
from memory.rmp import RmpBranch, decide

STOPS = ((4.7, 1.5), (6.2, 2.0), (6.7, 2.9), (6.5, 6.7), (2.5, 7.2), (1.6, 3.0))
START = (4.0, 3.5, math.pi / 2)
STEP_M = 0.12  # 0.6 m/s at SLAM's 5 Hz
STEP_RAD = 0.12
PAN_RAD = math.radians(30)


def camera_in_base() -> np.ndarray:
    """A camera 0.9 m up looking along the base's x axis (optical z forward, x right, y down)."""
    t = np.eye(4)
    t[:3, :3] = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
    t[2, 3] = 0.9
    return t


@functools.cache
def route() -> tuple[Pose2D, ...]:
    """Base poses at SLAM's ticks: to every stop and back the same way to the start, panning ±30° at each."""
    x, y, th = START
    out = [Pose2D(x, y, th)]

    def go(gx: float, gy: float) -> None:
        nonlocal x, y
        n = max(1, math.ceil(math.hypot(gx - x, gy - y) / STEP_M))
        x0, y0 = x, y
        for i in range(1, n + 1):
            x, y = x0 + (gx - x0) * i / n, y0 + (gy - y0) * i / n
            out.append(Pose2D(x, y, th))

    def turn(to: float) -> None:
        nonlocal th
        n = max(1, math.ceil(abs(to - th) / STEP_RAD))
        t0 = th
        for i in range(1, n + 1):
            th = t0 + (to - t0) * i / n
            out.append(Pose2D(x, y, th))

    def pan() -> None:
        centre = math.atan2(y - 4.0, x - 4.0)  # facing the wall behind the stop, where the furniture stands
        centre = th + math.atan2(math.sin(centre - th), math.cos(centre - th))
        turn(centre - PAN_RAD)
        turn(centre + PAN_RAD)

    for gx, gy in STOPS + STOPS[-2::-1]:
        go(gx, gy)
        pan()
    go(START[0], START[1])
    turn(START[2] - PAN_RAD)
    turn(START[2] + PAN_RAD)
    return tuple(out)


@functools.cache
def drive(seed: int) -> tuple[Counter[RmpBranch], list[float], list[float], SlamModel]:
    """RMP's branch for every pose-graph update of one drive (the paper's thresholds and windows), the largest
    keyframe move (from its previous optimised pose) of each slip fix and of each other local correction."""
    config = MemoryConfig()
    slam = SlamModel(SlamConfig(), np.random.default_rng(seed), route()[0])
    t_bc = camera_in_base()
    integration: dict[int, np.ndarray] = {}
    optimised: dict[int, np.ndarray] = {}
    branches: Counter[RmpBranch] = Counter()
    slip_moves: list[float] = []
    refinements: list[float] = []
    for i, pose in enumerate(route()[1:]):
        slam.move(pose)
        caught = slam.slip_corrections
        est = slam.observe_frame(i, 0.2 * i, t_bc, slam_tick=True)
        if est.is_keyframe:
            integration[i] = est.T_map_camera
            optimised[i] = est.T_map_camera
            while len(integration) > config.l_k:
                oldest = next(iter(integration))
                del integration[oldest], optimised[oldest]
        for update in slam.drain_updates():
            named = {k: p for k, p in update.poses.items() if k in integration}
            moved = max((float(np.linalg.norm(p[:3, 3] - optimised[k][:3, 3])) for k, p in named.items()), default=0)
            if slam.slip_corrections > caught:
                slip_moves.append(moved)
            elif not update.loop_closure:
                refinements.append(moved)
            optimised.update(named)
            decision = decide(list(integration), integration, named, config)
            branches[decision.branch] += 1
            refresh = list(integration) if decision.branch is RmpBranch.GLOBAL else decision.refresh
            for k in refresh:
                integration[k] = optimised[k]
    return branches, slip_moves, refinements, slam


SEEDS = range(10)


def test_every_rmp_branch_occurs_over_seeds() -> None:
    """Loop closures on the way back take the global or regional branch, caught slips the local one."""
    runs_with: Counter[RmpBranch] = Counter()
    for seed in SEEDS:
        branches, _, _, slam = drive(seed)
        assert 30.0 < slam.path_m < 40.0
        runs_with.update(set(branches))
    for branch in (RmpBranch.GLOBAL, RmpBranch.REGIONAL, RmpBranch.LOCAL):
        assert runs_with[branch] >= 3, f"{branch} in {runs_with[branch]} of {len(SEEDS)} drives"


def test_caught_slips_often_exceed_tau_trans_and_refinements_never_do() -> None:
    tau = MemoryConfig().tau_trans
    slip_moves: list[float] = []
    refinements: list[float] = []
    slips = caught = 0
    for seed in SEEDS:
        _, s, r, slam = drive(seed)
        slip_moves += s
        refinements += r
        slips += slam.slips
        caught += slam.slip_corrections
    # about one slip per 20 m; the others were removed with the drift by a loop closure before local
    # registration caught them
    assert 8 <= slips <= 30 and slips / 2 <= caught <= slips
    assert sum(m > tau for m in slip_moves) >= len(slip_moves) / 4
    assert max(slip_moves) < 0.6  # a slip is a jump of centimetres to decimetres, not a lost robot
    assert refinements and max(refinements) < tau / 2
