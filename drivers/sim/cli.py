"""``dream-bt scene``: list, draw and sample the simulator's scenes (for people who write scenes).

Runnable on its own: ``python -m drivers.sim.cli --list``, ``python -m drivers.sim.cli S3 --png top.png``,
``python -m drivers.sim.cli S3 --frame DIR``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Sequence

from drivers.interfaces import Pose2D
from drivers.sim.scene import SceneError, list_scenes, load_scene


def add_scene_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``scene`` command's arguments to `parser`."""
    parser.add_argument("scene", nargs="?", help="a built-in scene name (S1..S4) or the path of a scene file")
    parser.add_argument("--list", action="store_true", help="list the built-in scenes and exit")
    parser.add_argument("--png", metavar="FILE", help="draw the scene from above into a PNG file")
    parser.add_argument(
        "--frame",
        metavar="DIR",
        help="save one wrist RGB-D frame at the start pose in the replay layout (colour, 16-bit depth in mm, "
        "intrinsics, pose)",
    )
    parser.add_argument("--seed", type=int, default=0, help="the simulator's seed for --frame (default 0)")
    parser.add_argument(
        "--at",
        type=_pose_argument,
        metavar="X,Y,YAW",
        help="for --frame: put the base here instead of the start pose (metres, degrees)",
    )
    parser.add_argument(
        "--arm",
        choices=("look_ahead", "home"),
        default="look_ahead",
        help="for --frame: the arm's configuration (default look_ahead: the camera 40 degrees down)",
    )


def _pose_argument(text: str) -> Pose2D:
    """``X,Y,YAW`` (metres, degrees) as a base pose."""
    parts = text.split(",")
    try:
        x, y, yaw = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not X,Y,YAW (three numbers: metres, metres, degrees)") from None
    return Pose2D(x, y, math.radians(yaw))


def run_scene(args: argparse.Namespace) -> int:
    """Run the ``scene`` command; returns the exit code (2 for a malformed scene file or bad usage)."""
    if args.list:
        for name in list_scenes():
            s = load_scene(name)
            graspable = sum(1 for o in s.objects if o.container is None and o.graspable)
            containers = sum(1 for o in s.objects if o.container)
            print(
                f"{name}\t{s.size[0]:g} x {s.size[1]:g} m\t{len(s.furniture)} furniture, {graspable} graspable "
                f"objects, {containers} containers\t{s.description}"
            )
        return 0
    if not args.scene:
        print("dream-bt scene: give a scene (S1..S4 or a file) or --list", file=sys.stderr)
        return 2
    try:
        scene = load_scene(args.scene)
    except SceneError as e:
        print(str(e), file=sys.stderr)
        return 2
    did = False
    if args.png:
        from drivers.sim.topview import draw_top_view

        draw_top_view(scene, args.png)
        print(f"wrote {args.png}")
        did = True
    if args.frame:
        from drivers.sim.recording import write_single_frame
        from drivers.sim.simulator import SimConfig, Simulator

        if args.at is not None:
            scene = dataclasses.replace(scene, start=args.at)
        try:
            sim = Simulator(scene, seed=args.seed, config=SimConfig(arm_start=args.arm))
        except ValueError as e:
            print(str(e), file=sys.stderr)
            return 2
        frame = sim.robot.camera.latest_frame()
        write_single_frame(args.frame, frame, sim.robot.slam.estimate(frame.frame_id))
        print(f"wrote frame {frame.frame_id} to {args.frame}")
        did = True
    if not did:
        items = [o.name for o in scene.objects if o.container is None and o.graspable]
        bins = [o.name for o in scene.objects if o.container]
        print(
            f"{scene.name}: {scene.size[0]:g} x {scene.size[1]:g} m, {len(scene.furniture)} furniture, "
            f"{len(items)} graspable objects, {len(bins)} containers; the file is valid"
        )
        print("objects: " + ", ".join(items))
        print("containers: " + ", ".join(bins))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m drivers.sim.cli``."""
    parser = argparse.ArgumentParser(prog="dream-bt scene", description=__doc__.splitlines()[0])
    add_scene_arguments(parser)
    return run_scene(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
