"""Same scene, seed and commands give the same run; another seed gives another run."""

from __future__ import annotations

import hashlib
import math

import numpy as np

from drivers.sim import make_sim


def run(seed: int, read_every: int) -> tuple[list[str], list[str], list[str]]:
    sim = make_sim("S3", seed=seed, width=80, height=60)
    frames: list[str] = []
    poses: list[str] = []
    base = sim.robot.base
    for i in range(60):
        base.set_velocity(0.3, 0.0, 0.1 * math.sin(i / 10))
        sim.step(0.1)
        if i % read_every == 0:
            f = sim.robot.camera.latest_frame()
            est = sim.robot.slam.estimate(f.frame_id)
            h = hashlib.sha256(f.color.tobytes() + f.depth.tobytes() + est.T_map_camera.tobytes()).hexdigest()
            frames.append(f"{f.frame_id}:{h}")
        poses.append(repr(sim.robot.slam.base_pose()))
    sim.robot.gripper.move_to(0.02)
    sim.step(1.0)
    events = [f"{e.time:.2f} {e.kind} {e.detail}" for e in sim.ground_truth.events()]
    updates = [f"{u.at_frame}:{sorted(u.poses)}" for u in sim.robot.slam.poll_updates()]
    return frames, poses, events + updates


def test_same_seed_same_run() -> None:
    a = run(7, 5)
    b = run(7, 5)
    assert a == b


def test_frames_do_not_depend_on_when_they_are_read() -> None:
    a = run(7, 5)
    b = run(7, 10)  # reads half as many frames: the ones read coincide
    fa = dict(x.split(":") for x in a[0])
    fb = dict(x.split(":") for x in b[0])
    common = set(fa) & set(fb)
    assert common and all(fa[k] == fb[k] for k in common)
    assert a[1] == b[1]


def test_another_seed_another_run() -> None:
    a = run(7, 5)
    c = run(8, 5)
    assert a[0] != c[0] and a[1] != c[1]
    assert np.isfinite(len(c[0]))
