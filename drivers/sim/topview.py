# ruff: noqa: N806 - math names (T_world_camera, R, K) follow the robotics convention
"""A top view of a scene as a PNG: walls, furniture, objects and containers with their names, the start pose."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from drivers.sim.geometry import Rect, rect_of_box, wall_boxes
from drivers.sim.scene import Scene, surface_height

PX_PER_M = 80
MARGIN_PX = 30
FOOTPRINT = (0.74, 0.50)

_FURN_FILL = {"table": (222, 196, 160), "counter": (210, 205, 190), "shelf": (170, 130, 95), "chair": (150, 150, 155)}


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    for name in ("DejaVuSans.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"):
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            continue
    return ImageFont.load_default()


def draw_top_view(
    scene: Scene,
    path: str | Path | None = None,
    px_per_m: int = PX_PER_M,
    object_xy: dict[str, tuple[float, float]] | None = None,
    base_pose: tuple[float, float, float] | None = None,
) -> Image.Image:
    """Draw `scene` from above (x to the right, y up) and save it to `path` when given.

    Args:
        object_xy: current object positions to draw instead of the scene's start positions.
        base_pose: (x, y, yaw) of the robot to draw instead of the start pose.
    """
    w_m, h_m = scene.size
    W = int(w_m * px_per_m) + 2 * MARGIN_PX + 110  # room on the right for labels
    H = int(h_m * px_per_m) + 2 * MARGIN_PX
    small, label, title = _font(11), _font(12), _font(16)
    heading = f"{scene.name}: {scene.description}  ({w_m:g} x {h_m:g} m, grid 1 m)"
    W = max(W, int(ImageDraw.Draw(Image.new("RGB", (1, 1))).textlength(heading, font=title)) + 2 * MARGIN_PX)
    img = Image.new("RGB", (W, H), (250, 250, 248))
    d = ImageDraw.Draw(img)

    def px(x: float, y: float) -> tuple[float, float]:
        return (MARGIN_PX + x * px_per_m, H - MARGIN_PX - y * px_per_m)

    def poly(r: Rect, fill: tuple[int, int, int], outline: tuple[int, int, int]) -> None:
        d.polygon([px(float(c[0]), float(c[1])) for c in r.corners()], fill=fill, outline=outline)

    # a 1 m grid
    for gx in range(int(w_m) + 1):
        d.line([px(gx, 0), px(gx, h_m)], fill=(232, 232, 232))
    for gy in range(int(h_m) + 1):
        d.line([px(0, gy), px(w_m, gy)], fill=(232, 232, 232))
    for box in wall_boxes(scene.all_walls):
        poly(rect_of_box(box), (90, 90, 95), (60, 60, 60))
    for f in scene.furniture:
        r = Rect(f.pose.x, f.pose.y, f.size[0] / 2, f.size[1] / 2, f.pose.theta)
        poly(r, _FURN_FILL.get(f.type, (200, 200, 200)), (90, 70, 50))
        if f.type != "chair":
            cx, cy = px(f.pose.x, f.pose.y)
            d.text((cx, cy), f.name, fill=(70, 50, 30), font=small, anchor="mm")
    placed: list[tuple[float, float, float, float]] = []

    labels: list[tuple[str, float, float, float, tuple[int, int, int], Any]] = []

    def place(text: str, cx: float, cy: float, rr: float, fill: tuple[int, int, int], font: Any) -> None:
        labels.append((text, cx, cy, rr, fill, font))

    def put_label(text: str, cx: float, cy: float, rr: float, fill: tuple[int, int, int], font: Any) -> None:
        """Put a label beside a marker where it overlaps no earlier label (greedy), with a leader line."""
        tries = [(rr + 3, 0, "lm"), (-rr - 3, 0, "rm"), (0, rr + 2, "mt"), (0, -rr - 2, "mb")]
        tries += [(rr + 3, dy, "lm") for dy in (14, -14, 28, -28, 42, -42)]
        tries += [(-rr - 3, dy, "rm") for dy in (14, -14, 28, -28)]
        best = tries[0]
        for dx, dy, anchor in tries:
            bb = d.textbbox((cx + dx, cy + dy), text, font=font, anchor=anchor)
            if not any(bb[0] < p[2] and p[0] < bb[2] and bb[1] < p[3] and p[1] < bb[3] for p in placed):
                best = (dx, dy, anchor)
                break
        dx, dy, anchor = best
        bb = d.textbbox((cx + dx, cy + dy), text, font=font, anchor=anchor)
        placed.append((float(bb[0]), float(bb[1]), float(bb[2]), float(bb[3])))
        if abs(dy) > rr + 3:
            d.line([(cx, cy), (cx + dx, cy + dy)], fill=(140, 140, 140))
        d.rectangle(bb, fill=(255, 255, 255))
        d.text((cx + dx, cy + dy), text, fill=fill, font=font, anchor=anchor)

    # containers first (their labels are wider), then objects
    for o in sorted(scene.objects, key=lambda o: o.container is None):
        x, y = (object_xy or {}).get(o.name, o.at)
        cx, cy = px(x, y)
        colour = tuple(int(c) for c in o.colour)
        if o.container:
            rr = o.extents[0] / 2 * px_per_m
            if o.container == "bowl":
                d.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], outline=colour, width=3)
            else:
                r = Rect(x, y, o.extents[0] / 2, o.extents[1] / 2, o.yaw)
                d.polygon([px(float(c[0]), float(c[1])) for c in r.corners()], outline=colour, width=3)
            place(o.name, cx, cy, rr, (20, 20, 120), label)
        else:
            rr = max(3.0, max(o.extents[0], o.extents[1]) / 2 * px_per_m)
            d.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], fill=colour, outline=(0, 0, 0))
            z = surface_height(scene, o)
            on_shelf = o.on in scene.furniture_by_name and scene.furniture_by_name[o.on].type == "shelf"
            place(o.name + (f" @{z:.2f}m" if on_shelf else ""), cx, cy, rr, (0, 0, 0), small)
    for args in labels:
        put_label(*args)
    sx, sy, syaw = base_pose if base_pose is not None else (scene.start.x, scene.start.y, scene.start.theta)
    robot = Rect(sx, sy, FOOTPRINT[0] / 2, FOOTPRINT[1] / 2, syaw)
    d.polygon([px(float(c[0]), float(c[1])) for c in robot.corners()], outline=(220, 0, 0), width=3)
    tip = (sx + 0.6 * math.cos(syaw), sy + 0.6 * math.sin(syaw))
    d.line([px(sx, sy), px(*tip)], fill=(220, 0, 0), width=3)
    d.text(px(sx, sy - 0.45), "start", fill=(220, 0, 0), font=label, anchor="mt")
    d.text((MARGIN_PX, 6), heading, fill=(0, 0, 0), font=title)
    if path is not None:
        img.save(str(path))
    return img


def as_array(img: Image.Image) -> np.ndarray:
    """The image as a uint8 array."""
    return np.asarray(img)
