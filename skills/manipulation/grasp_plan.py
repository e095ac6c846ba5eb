"""Choose the grasp to execute: the first candidate whose grasp, pre-grasp and straight final approach the arm
can reach without touching the scene (DREAM Sec. III-C's two-stage execution: pre-grasp at p - 0.25 a,
then straight to p).

Candidates come best first (the proposals that lie on the target's mask, then the heuristic grasp, top-down before
tilted); a candidate is kept when

* the object fits the open gripper with a margin (`width` under the opening less `width_margin`);
* inverse kinematics puts the TCP at the grasp, free of collisions with the robot itself and the scene's boxes
  (the object itself is not among them);
* with two stages, the pre-grasp too, and the straight line from the pre-grasp to the grasp, by IK along the line.

Without two stages (the paper's ablation) the arm is sent to the grasp configuration directly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.manipulation.cartesian import straight_line
from skills.manipulation.collision import ArmCollision
from skills.manipulation.grasp import Grasp
from skills.manipulation.ik import OutOfReach, solve_ik

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PlannedGrasp:
    """A grasp the arm can execute.

    Attributes:
        grasp: the candidate.
        q_grasp: the joint configuration at the grasp.
        q_pregrasp: at the pre-grasp (None: single stage).
        rank: its place among the candidates (0: the first).
    """

    grasp: Grasp
    q_grasp: FloatArray
    q_pregrasp: FloatArray | None
    rank: int


def choose_grasp(
    model: RobotModel,
    grasps: Sequence[Grasp],
    q_now: FloatArray,
    obstacles: Sequence[Box] | ArmCollision,
    *,
    pregrasp_offset: float = 0.25,
    two_stage: bool = True,
    max_width: float = 0.086,
    width_margin: float = 0.006,
    seeds: Sequence[FloatArray] = (),
) -> PlannedGrasp:
    """The first candidate the arm can execute.

    Args:
        model: the robot model.
        grasps: the candidates, best first.
        q_now: the arm's configuration now (the first IK seed).
        obstacles: the scene's boxes (robot base frame) or a prepared checker.
        pregrasp_offset: the pre-grasp lies this far back along the approach (m).
        two_stage: with a pre-grasp and a straight final approach.
        max_width: the gripper's largest opening (m).
        width_margin: the object must be this much narrower than the opening (m).
        seeds: more IK seeds.

    Raises:
        OutOfReach: no candidate can be executed; the message says why the first six failed.
    """
    why: list[str] = []
    for rank, grasp in enumerate(grasps):
        if grasp.width > max_width - width_margin:
            why.append(f"{grasp.source} grasp {rank}: {grasp.width * 1000:.0f} mm wide, more than the gripper takes")
            continue
        try:
            q_grasp = solve_ik(model, grasp.tcp_pose(), [q_now, *seeds], obstacles)
            q_pre = _pregrasp(model, grasp, q_grasp, [q_now, *seeds], obstacles, pregrasp_offset) if two_stage else None
        except OutOfReach as exc:
            why.append(f"{grasp.source} grasp {rank} (pitch {grasp.pitch_deg:.0f} deg): {exc}")
            continue
        return PlannedGrasp(grasp, q_grasp, q_pre, rank)
    if not why:
        raise OutOfReach("no grasp candidate to try")
    shown = "; ".join(why[:6]) + (f"; and {len(why) - 6} more" if len(why) > 6 else "")
    raise OutOfReach(f"none of {len(why)} grasp candidates can be executed: {shown}")


def _pregrasp(
    model: RobotModel,
    grasp: Grasp,
    q_grasp: FloatArray,
    seeds: Sequence[FloatArray],
    obstacles: Sequence[Box] | ArmCollision,
    offset: float,
) -> FloatArray:
    """The pre-grasp configuration at p - offset a whose straight line to the grasp the arm can follow; where the
    paper's 0.25 m is out of reach (a tilted approach near the edge of the workspace climbs above it), 0.15 m and
    0.10 m (our addition).

    Raises:
        OutOfReach: none of them works (the message is the paper's offset's).
    """
    first: OutOfReach | None = None
    for d in (offset, *(o for o in PREGRASP_FALLBACKS if o < offset)):
        try:
            q_pre = solve_ik(model, grasp.tcp_pose(d), [q_grasp, *seeds], obstacles)
            straight_line(model, q_pre, grasp.tcp_pose(), obstacles=obstacles)
            return q_pre
        except OutOfReach as exc:
            first = first or exc
    assert first is not None
    raise first


PREGRASP_FALLBACKS = (0.15, 0.10)
"""Shorter pre-grasp offsets tried when the configured one is out of reach (m)."""


__all__ = ["PREGRASP_FALLBACKS", "PlannedGrasp", "choose_grasp"]
