"""Check dream-bt's robot model against UFACTORY's xArm6 and print the numbers.

Usage::

    python -m drivers.robot.check [--reference ../shared/robots/xarm6-reference] [-n 10000] [--seed 0]

Prints the largest flange (``link6``) position and orientation error over ``n`` random configurations drawn
within the joint limits, whether the joint limits are the manufacturer's, and the cost of FK, IK and a collision
check on this machine. Exits 0 when FK agrees within 1 mm and 0.1° and the limits agree, 1 otherwise, 2 when the
reference cannot be read.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from drivers.robot.model import RobotModel
from drivers.robot.reference import ReferenceArm, ReferenceModelError, load_reference_arm

POSITION_TOLERANCE_M = 1e-3
ANGLE_TOLERANCE_DEG = 0.1


def default_reference() -> Path:
    """``$DREAM_BT_SHARED/robots/xarm6-reference``, else ``../shared/robots/xarm6-reference`` beside the checkout."""
    shared = os.environ.get("DREAM_BT_SHARED")
    root = Path(shared) if shared else Path(__file__).resolve().parents[3] / "shared"
    return root / "robots" / "xarm6-reference"


@dataclass(frozen=True)
class FkComparison:
    """The largest disagreement of the flange pose over a set of configurations."""

    n: int
    max_position_m: float
    max_angle_deg: float

    @property
    def ok(self) -> bool:
        """Whether both errors are within 1 mm and 0.1°."""
        return self.max_position_m <= POSITION_TOLERANCE_M and self.max_angle_deg <= ANGLE_TOLERANCE_DEG


def rotation_angle_deg(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """The angle of the rotation taking ``r_a`` to ``r_b`` (degrees)."""
    return float(np.degrees(np.linalg.norm(pin.log3(r_a.T @ r_b))))


def compare_flange(robot: RobotModel, reference: ReferenceArm, n: int, seed: int = 0) -> FkComparison:
    """Compare ``link6`` in ``link_base`` between the two models over ``n`` seeded random configurations.

    The all-zero configuration is always included.
    """
    rng = np.random.default_rng(seed)
    qs = [np.zeros(6)] + [robot.random_configuration(rng) for _ in range(max(n - 1, 0))]
    max_pos = 0.0
    max_ang = 0.0
    for q in qs:
        ours = robot.fk(q, "link6")
        theirs = reference.fk(q, "link6")
        max_pos = max(max_pos, float(np.linalg.norm(ours[:3, 3] - theirs[:3, 3])))
        max_ang = max(max_ang, rotation_angle_deg(ours[:3, :3], theirs[:3, :3]))
    return FkComparison(n=len(qs), max_position_m=max_pos, max_angle_deg=max_ang)


def limits_agree(robot: RobotModel, reference: ReferenceArm) -> bool:
    """Whether position limits, URDF velocity limits and the MoveIt velocity limits are the manufacturer's."""
    ref = reference.model
    return (
        reference.joint_names == robot.joint_names
        and np.allclose(robot.lower, ref.lowerPositionLimit, atol=1e-9)
        and np.allclose(robot.upper, ref.upperPositionLimit, atol=1e-9)
        and np.allclose(robot.urdf_velocity_limits, ref.velocityLimit, atol=1e-9)
        and np.allclose(robot.velocity_limits, reference.moveit_velocity_limits, atol=1e-9)
    )


COVERED_LINKS: dict[str, str] = {
    "link_base": "xarm_description/meshes/xarm6/visual/base.stl",
    **{f"link{i}": f"xarm_description/meshes/xarm6/visual/link{i}.stl" for i in range(1, 7)},
    "gripper_base": "xarm_gripper/meshes/base_link.STL",
}
"""Our link (frame) -> the manufacturer's visual mesh of the same body, for :func:`shape_coverage`."""


def shape_coverage(
    robot: RobotModel, folder: Path, tolerance_m: float = 0.005, samples: int = 3000, seed: int = 0
) -> dict[str, tuple[float, float]]:
    """How well our primitive collision shapes enclose the manufacturer's meshes, link by link.

    Points are sampled uniformly over each visual mesh's surface (in its link frame) and their distance to the
    nearest of our shapes on that link is measured.

    Returns:
        link -> (fraction of points inside a shape or within ``tolerance_m`` of one, largest distance outside (m)).
    """
    import coal
    import open3d as o3d

    model, geom = robot._model, robot._geom  # the check is part of this package
    probe = coal.Sphere(1e-6)
    rng = np.random.default_rng(seed)
    out: dict[str, tuple[float, float]] = {}
    for link, rel in COVERED_LINKS.items():
        mesh = o3d.io.read_triangle_mesh(folder / rel)
        v, t = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
        k = rng.choice(len(t), samples, p=area / area.sum())
        uv = rng.random((samples, 2))
        flip = uv.sum(axis=1) > 1
        uv[flip] = 1 - uv[flip]
        points = a[k] + uv[:, :1] * (b[k] - a[k]) + uv[:, 1:] * (c[k] - a[k])
        frame = model.frames[model.getFrameId(link)]
        shapes = [
            (g.geometry, coal.Transform3s(g.placement.rotation, g.placement.translation))
            for g in geom.geometryObjects
            if g.parentFrame == model.getFrameId(link)
        ]
        dists = np.empty(samples)
        for n, x in enumerate(points):
            at = coal.Transform3s(np.eye(3), frame.placement.act(x))
            dists[n] = min(
                coal.distance(shape, tf, probe, at, coal.DistanceRequest(), coal.DistanceResult())
                for shape, tf in shapes
            )
        out[link] = (float(np.mean(dists <= tolerance_m)), float(max(dists.max(), 0.0)))
    return out


def _time_us(fn: Callable[[], object], reps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps * 1e6


def main(argv: list[str] | None = None) -> int:
    """Run the check and print its report; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m drivers.robot.check", description=__doc__.split("\n\n")[0])
    parser.add_argument("--reference", type=Path, default=default_reference(), help="UFACTORY's xArm6 folder")
    parser.add_argument("-n", type=int, default=10000, help="random configurations (default 10000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--coverage", action="store_true", help="also measure how well the collision shapes enclose UFACTORY's meshes"
    )
    args = parser.parse_args(argv)
    try:
        reference = load_reference_arm(args.reference)
    except ReferenceModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    robot = RobotModel.load()
    fk = compare_flange(robot, reference, args.n, args.seed)
    limits = limits_agree(robot, reference)
    print(f"robot description: {robot.urdf_path}")
    print(f"reference:         {args.reference}")
    print(
        f"flange FK over {fk.n} configurations (seed {args.seed}): "
        f"max position error {fk.max_position_m * 1e3:.2e} mm, "
        f"max angle error {fk.max_angle_deg:.2e} deg (tolerance 1 mm, 0.1 deg): {'OK' if fk.ok else 'FAIL'}"
    )
    print(
        "joint limits (position, URDF velocity, MoveIt velocity) equal the manufacturer's: "
        f"{'OK' if limits else 'FAIL'}"
    )

    rng = np.random.default_rng(args.seed)
    q = robot.random_configuration(rng)
    target = robot.fk(robot.home + 0.2, "tcp")
    box = [((0.6, 0.0, 0.6), (0.1, 0.1, 0.1), 0.0)]
    print(
        f"cost here: FK {_time_us(lambda: robot.fk(q), 2000):.1f} us, "
        f"IK (from home) {_time_us(lambda: robot.ik(target), 50) / 1e3:.2f} ms, "
        f"self-collision {_time_us(lambda: robot.self_collision(q), 500):.1f} us, "
        f"one-box collision {_time_us(lambda: robot.collides_with_boxes(q, box), 500):.1f} us"
    )
    if args.coverage:
        print("collision shapes vs UFACTORY's visual meshes (3000 surface points per link, 5 mm tolerance):")
        for link, (covered, worst) in shape_coverage(robot, args.reference).items():
            print(f"  {link:13s} {covered * 100:6.2f} % covered, farthest point {worst * 1e3:5.1f} mm outside")
    return 0 if fk.ok and limits else 1


if __name__ == "__main__":
    sys.exit(main())
