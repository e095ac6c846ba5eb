"""The simulator as a test session for skill leaves (with :func:`dream_bt.testing.leaf.tick_leaf`).

.. code-block:: python

    from dream_bt.testing.sim import sim_session, true_position

    session = sim_session("S2", seed=1, human="never")
    ...
    error = math.dist(run.outputs["t"].xy, true_position(session, "orange")[:2])

Like ``dream-bt run``'s session it gives the leaves the simulated robot, a memory fed by perception beside the
tree, the hybrid localizer with the simulated detector and verifier, and the configuration. The helpers that read
the simulator's ground truth (:func:`true_position`, :func:`true_base_pose`, :func:`in_slam_frame`) are for a
test's assertions only, never for a leaf. This module composes every room (drivers, memory, skills), as
``dream_bt.app`` does.
"""

from __future__ import annotations

import math
from typing import Any

from drivers.interfaces import Pose2D
from drivers.sim.scene import HumanSpec
from skills.session import SimSession


def sim_session(
    scene: str = "S1",
    seed: int = 0,
    *,
    human: str | HumanSpec | None = None,
    width: int = 320,
    height: int = 240,
    config: Any = None,
) -> SimSession:
    """A simulated robot in a scene, its memory empty.

    Args:
        scene: S1..S4 or a scene file.
        seed: the simulator's and the models' seed.
        human: None keeps the scene's human; "never" makes nobody move anything; or a `HumanSpec`.
        width, height: the wrist camera's resolution (320 x 240 keeps tests quick; the models scale with it).
        config: the whole configuration (`dream_bt.app.config.DreamConfig`); None: the paper's defaults.

    Raises:
        SceneError, ValueError: see `skills.session.SimSession.start`.
    """
    spec = HumanSpec(mode="never") if human == "never" else human
    if isinstance(spec, str):
        raise ValueError(f"human must be None, 'never' or a HumanSpec, not {spec!r}")
    memory = getattr(config, "memory", None)
    localizer = getattr(config, "localizer", None)
    return SimSession.start(scene, seed, memory, localizer, config, width=width, height=height, human=spec)


def true_position(session: SimSession, name: str) -> tuple[float, float, float]:
    """Where an object really is now (ground truth, for assertions)."""
    pose = session.sim.ground_truth.object_pose(name)
    x, y, z = (float(v) for v in pose[:3, 3])
    return (x, y, z)


def true_base_pose(session: SimSession) -> Pose2D:
    """Where the base really is now (ground truth, for assertions)."""
    return session.sim.ground_truth.base_pose()


def in_slam_frame(session: SimSession, point: tuple[float, float, float]) -> tuple[float, float, float]:
    """Where SLAM's map puts a true world point now: the point moved by the base's present pose error (the
    estimate composed with the inverse of the truth, on the floor plan). A skill's positions live in SLAM's map,
    so a test of what it found compares with this, not with the truth, when the base has driven far enough to
    drift (for assertions)."""
    est, true = session.robot.slam.base_pose(), true_base_pose(session)
    turn = est.theta - true.theta
    dx, dy = point[0] - true.x, point[1] - true.y
    c, s = math.cos(turn), math.sin(turn)
    return (est.x + c * dx - s * dy, est.y + s * dx + c * dy, point[2])


__all__ = ["in_slam_frame", "sim_session", "true_base_pose", "true_position"]
