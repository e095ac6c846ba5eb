"""The floor plan of a scripted tour: a clearance grid of the scene's floor, paths on it, and the viewpoints.

The operator of the paper's tours saw the room; the script plans on the scene's true layout in the same way (a
benchmark's tour is its protocol, not a skill: the skills never plan on the truth).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from drivers.sim.geometry import Rect
from drivers.sim.simulator import Simulator


@dataclass
class Viewpoint:
    """Where the tour stops: a base position, the point it looks at, and the objects meant to be seen."""

    x: float
    y: float
    target: tuple[float, float, float]
    support: str
    objects: list[str]


def _rect_distance(rects: list[Rect], xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Distance from each grid point to the nearest rectangle (0 inside one)."""
    out = np.full(xs.shape, np.inf)
    for r in rects:
        c, s = math.cos(r.yaw), math.sin(r.yaw)
        dx, dy = xs - r.cx, ys - r.cy
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex, ey = np.maximum(np.abs(lx) - r.hx, 0.0), np.maximum(np.abs(ly) - r.hy, 0.0)
        out = np.minimum(out, np.hypot(ex, ey))
    return out


class FloorPlan:
    """A clearance grid of the scene's floor and shortest paths on it."""

    def __init__(self, sim: Simulator, cell: float, clearance: float) -> None:
        w, h = sim.scene.size
        self.cell = cell
        self.nx, self.ny = math.ceil(w / cell), math.ceil(h / cell)
        xs = (np.arange(self.nx) + 0.5) * cell
        ys = (np.arange(self.ny) + 0.5) * cell
        self.gx, self.gy = np.meshgrid(xs, ys, indexing="ij")
        self.clear = _rect_distance(list(sim.world.obstacle_rects), self.gx, self.gy)
        self.free = self.clear >= clearance
        start = sim.ground_truth.base_pose()
        self.start_cell = self.nearest_free(start.x, start.y)
        self.dist = self._bfs(self.start_cell)

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        return min(self.nx - 1, max(0, int(x / self.cell))), min(self.ny - 1, max(0, int(y / self.cell)))

    def centre(self, c: tuple[int, int]) -> tuple[float, float]:
        return (c[0] + 0.5) * self.cell, (c[1] + 0.5) * self.cell

    def nearest_free(self, x: float, y: float) -> tuple[int, int]:
        d = np.where(self.free, np.hypot(self.gx - x, self.gy - y), np.inf)
        i = int(np.argmin(d))
        return i // self.ny, i % self.ny

    def _neighbours(self, c: tuple[int, int]) -> list[tuple[tuple[int, int], float]]:
        out = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                n = (c[0] + dx, c[1] + dy)
                if 0 <= n[0] < self.nx and 0 <= n[1] < self.ny and self.free[n]:
                    out.append((n, math.hypot(dx, dy)))
        return out

    def _bfs(self, start: tuple[int, int]) -> np.ndarray:
        dist = np.full((self.nx, self.ny), np.inf)
        dist[start] = 0.0
        heap = [(0.0, start)]
        while heap:
            d, c = heapq.heappop(heap)
            if d > dist[c]:
                continue
            for n, step in self._neighbours(c):
                if d + step < dist[n]:
                    dist[n] = d + step
                    heapq.heappush(heap, (d + step, n))
        return dist

    def path(self, a: tuple[int, int], b: tuple[int, int]) -> list[tuple[float, float]]:
        """A* from cell a to cell b (8-connected, a small cost for low clearance); [] if unreachable."""
        g = {a: 0.0}
        came: dict[tuple[int, int], tuple[int, int]] = {}
        heap = [(0.0, a)]
        while heap:
            _, c = heapq.heappop(heap)
            if c == b:
                cells = [c]
                while cells[-1] in came:
                    cells.append(came[cells[-1]])
                return [self.centre(x) for x in reversed(cells)]
            for n, step in self._neighbours(c):
                cost = g[c] + step * (1.0 + 2.0 / (1.0 + 10.0 * float(self.clear[n])))
                if cost < g.get(n, np.inf):
                    g[n] = cost
                    came[n] = c
                    h = math.hypot(n[0] - b[0], n[1] - b[1])
                    heapq.heappush(heap, (cost + h, n))
        return []


def plan_viewpoints(sim: Simulator, plan: FloorPlan, standoff_m: float) -> list[Viewpoint]:
    """One viewpoint per supporting piece of furniture (and the floor groups), reachable from the start, about
    `standoff_m` from the objects it looks at."""
    groups: dict[str, list[str]] = {}
    for o in sim.scene.objects:
        groups.setdefault(o.on if o.on in sim.scene.furniture_by_name else f"floor:{o.name}", []).append(o.name)
    # containers hold objects: group an object on a container with what the container stands on
    by_name = {o.name: o for o in sim.scene.objects}
    for key in list(groups):
        if key in by_name:
            groups.setdefault(by_name[key].on, []).extend(groups.pop(key))
    out: list[Viewpoint] = []
    reach = np.isfinite(plan.dist)
    for support, names in groups.items():
        pts = np.array([sim.ground_truth.object_pose(n)[:3, 3] for n in names])
        target = pts.mean(axis=0)
        d = np.hypot(plan.gx - target[0], plan.gy - target[1])
        score = np.abs(d - standoff_m)
        furn = sim.scene.furniture_by_name.get(support)
        if furn is not None and furn.type == "shelf":  # look into the open side (local -y)
            c, s = math.cos(furn.pose.theta), math.sin(furn.pose.theta)
            ly = -s * (plan.gx - furn.pose.x) + c * (plan.gy - furn.pose.y)
            score = np.where(ly < 0, score, np.inf)
        score = np.where(reach & (d > 0.6), score, np.inf)
        if not np.isfinite(score).any():
            continue
        i = int(np.argmin(score))
        x, y = plan.centre((i // plan.ny, i % plan.ny))
        out.append(Viewpoint(x, y, (float(target[0]), float(target[1]), float(target[2])), support, names))
    return out


def order_viewpoints(plan: FloorPlan, vps: list[Viewpoint]) -> list[Viewpoint]:
    """Greedy nearest-first order from the start (straight-line distance between viewpoints)."""
    left = list(vps)
    x, y = plan.centre(plan.start_cell)
    out = []
    while left:
        nxt = min(left, key=lambda v: math.hypot(v.x - x, v.y - y))
        left.remove(nxt)
        out.append(nxt)
        x, y = nxt.x, nxt.y
    return out
