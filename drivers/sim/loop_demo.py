"""A scripted drive around S3's central island that shows odometry drift, then a loop closure.

Run ``python -m drivers.sim.loop_demo [--seed 0]``. The drive steers on the true pose (it demonstrates the SLAM
model, not navigation) and prints the estimate's error as it grows, then the pose-graph update of the loop closure
that moves many earlier keyframes at once.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field

import numpy as np

from drivers.interfaces import PoseGraphUpdate
from drivers.sim.scene import HumanSpec
from drivers.sim.simulator import Simulator, make_sim

S3_LOOP = ((8.3, 3.6), (8.3, 8.3), (3.8, 8.3), (3.8, 4.2), (6.0, 3.6))
"""Waypoints around the island of S3, from and back to the start (6.0, 3.6)."""


@dataclass
class LoopResult:
    """What the drive showed."""

    sim: Simulator
    errors: list[tuple[float, float]] = field(default_factory=list)  # (robot time, base position error)
    loop_update: PoseGraphUpdate | None = None
    error_before_loop: float = 0.0
    keyframes_before_loop: dict[int, np.ndarray] = field(default_factory=dict)
    local_updates: int = 0


def drive_loop(seed: int = 0, speed: float = 0.5, width: int = 32, height: int = 24) -> LoopResult:
    """Drive the S3 loop holonomically (heading held at 0) and record the SLAM estimate's behaviour."""
    sim = make_sim("S3", seed=seed, width=width, height=height, human=HumanSpec(mode="never"))
    res = LoopResult(sim)
    base, slam = sim.robot.base, sim.robot.slam
    for wx, wy in S3_LOOP:
        t_end = sim.time + 60.0
        while sim.time < t_end:
            p = sim.ground_truth.base_pose()
            dx, dy = wx - p.x, wy - p.y
            d = math.hypot(dx, dy)
            if d < 0.03:
                break
            v = min(speed, 1.2 * d)
            c, s = math.cos(p.theta), math.sin(p.theta)
            base.set_velocity(c * v * dx / d + s * v * dy / d, -s * v * dx / d + c * v * dy / d, -p.theta)
            snapshot = slam.keyframe_poses()
            err = sim.ground_truth.base_position_error()
            sim.step(0.1)
            for u in slam.poll_updates():
                if u.loop_closure and res.loop_update is None:
                    res.loop_update, res.error_before_loop, res.keyframes_before_loop = u, err, snapshot
                elif not u.loop_closure:
                    res.local_updates += 1
            res.errors.append((sim.time, sim.ground_truth.base_position_error()))
    base.stop()
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    res = drive_loop(args.seed)
    sim = res.sim
    print(
        f"S3 loop, seed {args.seed}: {sim.slam.path_m:.1f} m in {sim.time:.1f} s, {len(sim.slam.keyframes)} keyframes, "
        f"{res.local_updates} local corrections ({sim.slam.slip_corrections} of them catching one of "
        f"{sim.slam.slips} odometry slips)"
    )
    for t, e in res.errors[:: max(1, len(res.errors) // 12)]:
        print(f"  t = {t:5.1f} s   base position error {e:.3f} m")
    u = res.loop_update
    if u is None:
        print("no loop closure (try another seed)")
        return
    shifts = [
        float(np.linalg.norm(u.poses[k][:3, 3] - res.keyframes_before_loop[k][:3, 3]))
        for k in sorted(u.poses)
        if k in res.keyframes_before_loop
    ]
    print(
        f"loop closure at frame {u.at_frame} (t = {u.stamp:.1f} s): {len(u.poses)} keyframes moved, "
        f"by {min(shifts):.3f} to {max(shifts):.3f} m"
    )
    print(
        f"base position error {res.error_before_loop:.3f} m before, "
        f"{sim.ground_truth.base_position_error():.3f} m at the end"
    )


if __name__ == "__main__":
    main()
