# ruff: noqa: N806 - math names (T_base_tcp, T) follow the robotics convention
"""Timings of the arm motion stack on fixed, seeded cases: IK, OMPL planning, single ruckig calculations.

* IK: top-down grasp poses over a 0.75 m table in front of the robot (TCP 5 to 12 cm above the top, 0.38 to
  0.48 m ahead of the base centre, up to 0.3 m to either side, a seeded random yaw), solved from the home
  configuration with the table and the floor as obstacles (`skills.manipulation.ik.solve_ik`).
* Planning: between a grasp pose left of an object on that table and one right of it (the object, a
  0.10 x 0.10 x 0.24 m box, blocks the direct joint segment), seeded (`skills.manipulation.joint_planner`).
* ruckig: one 6-DoF rest-to-rest calculation between seeded random configurations
  (`skills.manipulation.timing.measure_calculate_us`).

Nothing is printed; :func:`measure` returns the numbers.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.manipulation.collision import ArmCollision
from skills.manipulation.ik import OutOfReach, solve_ik
from skills.manipulation.joint_planner import JointPlanner
from skills.manipulation.scene_boxes import FLOOR_BOX
from skills.manipulation.timing import ArmLimits, measure_calculate_us

TABLE: Box = ((0.70, 0.0, 0.375), (0.30, 0.60, 0.375), 0.0)
"""A 0.75 m table whose near edge is 0.40 m ahead of the base centre, 1.2 m wide (robot base frame)."""

OBJECT: Box = ((0.47, 0.0, 0.87), (0.05, 0.05, 0.12), 0.0)
"""A 0.24 m tall box standing on the table straight ahead."""


def top_down(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    """A TCP pose pointing straight down (z approach down) at (x, y, z), turned by ``yaw`` about the vertical."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (x, y, z)
    return T


def _stats(values: list[float]) -> dict[str, float]:
    ordered = sorted(values)
    return {
        "median": round(statistics.median(ordered), 4),
        "p95": round(ordered[min(len(ordered) - 1, int(0.95 * len(ordered)))], 4),
    }


def measure(seed: int = 0, repeats: int = 30) -> dict[str, dict[str, float]]:
    """``{"ik_ms": {"median", "p95"}, "ik_near_ms": ..., "plan_ms": ..., "ruckig_us": ...}``, ``repeats`` cases each.

    ``ik_ms`` solves from the home configuration; ``ik_near_ms`` solves the same pose 1 cm lower from that
    solution (a step of the Cartesian descent).
    IK cases the seeds do not reach are left out of the IK timing (their count is ``ik_ms["unreached"]``).
    """
    model = RobotModel.load()
    rng = np.random.default_rng(seed)
    collision = ArmCollision(model, [FLOOR_BOX, TABLE])
    ik_ms: list[float] = []
    near_ms: list[float] = []
    unreached = 0
    for _ in range(repeats):
        T = top_down(rng.uniform(0.38, 0.48), rng.uniform(-0.3, 0.3), rng.uniform(0.80, 0.87), rng.uniform(-1.5, 1.5))
        start = time.perf_counter()
        try:
            q = solve_ik(model, T, [model.home], collision, restarts=0)
        except OutOfReach:
            unreached += 1
            continue
        ik_ms.append((time.perf_counter() - start) * 1000.0)
        # A step of the Cartesian descent: 1 cm lower, seeded with the solution above.
        T[2, 3] -= 0.01
        start = time.perf_counter()
        solve_ik(model, T, [q], collision, restarts=0)
        near_ms.append((time.perf_counter() - start) * 1000.0)
    planner = JointPlanner(model, [FLOOR_BOX, TABLE, OBJECT])
    q_left = solve_ik(model, top_down(0.45, 0.25, 0.80), [model.home], planner.collision)
    q_right = solve_ik(model, top_down(0.45, -0.25, 0.80), [model.home], planner.collision)
    plan_ms = []
    for k in range(repeats):
        start = time.perf_counter()
        planner.plan(q_left, q_right, timeout_s=1.0, seed=seed + k)
        plan_ms.append((time.perf_counter() - start) * 1000.0)
    limits = ArmLimits.from_model(model)
    ruckig_us = measure_calculate_us(limits, model.lower, model.upper, repeats=max(200, repeats), seed=seed)
    ik = _stats(ik_ms) if ik_ms else {"median": float("nan"), "p95": float("nan")}
    ik["unreached"] = float(unreached)
    near = _stats(near_ms) if near_ms else {"median": float("nan"), "p95": float("nan")}
    return {"ik_ms": ik, "ik_near_ms": near, "plan_ms": _stats(plan_ms), "ruckig_us": _stats(ruckig_us)}
