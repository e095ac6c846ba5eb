"""Simulator benchmark: rendering frames per second at 640x480, and wall time per simulated second.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--scene S3] [--frames 60] [--seconds 10]``.
Prints numbers; not run by pytest.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from drivers.sim import make_sim
from drivers.sim.scene import HumanSpec


def bench_render(scene: str, frames: int) -> dict[str, float]:
    """Render `frames` distinct frames (the base turning in place), timing ray casting + shading + depth noise."""
    sim = make_sim(scene, seed=0, human=HumanSpec(mode="never"))
    sim.robot.camera.latest_frame()  # build the ray-casting scene once
    times = []
    for _ in range(frames):
        sim.robot.base.set_velocity(0.0, 0.0, 0.6)
        sim.step(1 / 15)
        t0 = time.perf_counter()
        f = sim.robot.camera.latest_frame()
        times.append(time.perf_counter() - t0)
        assert f.depth.shape == (480, 640)
    arr = np.array(times)
    return {
        "fps": 1.0 / float(arr.mean()),
        "ms_mean": 1000 * float(arr.mean()),
        "ms_p95": 1000 * float(np.percentile(arr, 95)),
    }


def bench_sim_second(scene: str, seconds: float, read_hz: float) -> float:
    """Wall seconds per simulated second while driving, with the newest frame read at `read_hz` (0: never).

    Reading at 15 Hz renders every captured frame; at 5 Hz (the paper's memory rate) every third one.
    """
    sim = make_sim(scene, seed=0)
    tick = 0.05
    every = round(1 / (read_hz * tick)) if read_hz > 0 else 0
    t0 = time.perf_counter()
    for i in range(round(seconds / tick)):
        sim.robot.base.set_velocity(0.2, 0.0, 0.3)
        sim.step(tick)
        if every and i % every == 0:
            f = sim.robot.camera.latest_frame()
            sim.robot.slam.estimate(f.frame_id)
        sim.robot.slam.poll_updates()
    return (time.perf_counter() - t0) / seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="S3")
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    print(f"cpus: {os.cpu_count()}, load average: {os.getloadavg()[0]:.2f} (other work on the machine slows this down)")
    r = bench_render(args.scene, args.frames)
    print(
        f"render 640x480 ({args.scene}): {r['fps']:.1f} frames/s (mean {r['ms_mean']:.1f} ms, p95 {r['ms_p95']:.1f} ms)"
    )
    for hz in (0.0, 5.0, 20.0):
        w = bench_sim_second(args.scene, args.seconds, hz)
        label = "no frames read" if hz == 0 else f"the newest frame read at {hz:g} Hz"
        print(f"wall time per simulated second ({label}): {w:.3f} s")


if __name__ == "__main__":
    main()
