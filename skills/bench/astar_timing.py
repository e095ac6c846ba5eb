"""The A* time of `dream-bt bench navigation`: `plan_path` alone on a scene's true floor plan at 5 cm.

The grid is the scene's true layout (walls and furniture footprints, `skills.bench.floorplan`) rasterised as a
`GridMaps` whose every non-obstacle cell is navigable: the largest map the robot could build of the room, so the
search has the most cells it can have there. The costmap is built once (`build_costmap`, the navigation
configuration's footprint margin) and `plan_path` is timed between seeded pairs of free cells at least
`min_separation_m` apart in the same connected free region, so that every timed search succeeds and is long.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import label

from drivers.sim.scene import HumanSpec
from drivers.sim.simulator import make_sim
from memory.maps2d import GridMaps
from skills.bench.floorplan import FloorPlan
from skills.config import NavigationConfig
from skills.navigation.astar import plan_path
from skills.navigation.costmap import Costmap, build_costmap

BASE_HALF_WIDTH_M = 0.25
"""Half the base's 0.50 m width (the inflation radius is this plus the footprint margin)."""


@dataclass(frozen=True)
class AstarTiming:
    """Median and 95th percentile of `plan_path`'s wall time, in milliseconds, over `pairs` searches."""

    median_ms: float
    p95_ms: float
    pairs: int
    scene: str
    cell_m: float
    shape: tuple[int, int]

    def to_json(self) -> dict[str, object]:
        """`{"median": ms, "p95": ms, "pairs": n, "scene": ..., "cell_m": ..., "shape": [ni, nj]}`."""
        return {
            "median": round(self.median_ms, 2),
            "p95": round(self.p95_ms, 2),
            "pairs": self.pairs,
            "scene": self.scene,
            "cell_m": self.cell_m,
            "shape": list(self.shape),
        }


def true_grid_maps(scene: str, cell_m: float = 0.05) -> GridMaps:
    """The scene's true floor plan as planning maps: obstacle where a wall or a piece of furniture stands (the
    cell's centre inside its footprint), navigable everywhere else, nothing unknown.

    Raises:
        SceneError: the scene cannot be loaded.
    """
    sim = make_sim(scene, seed=0, width=32, height=24, human=HumanSpec(mode="never"))
    plan = FloorPlan(sim, cell_m, 0.0)
    return GridMaps.from_obstacles(plan.clear <= 0.0, cell_m)


Pair = tuple[tuple[float, float], tuple[float, float]]
"""A search's start and goal, world (x, y)."""


def far_pairs(costmap: Costmap, count: int, seed: int, min_separation_m: float) -> list[Pair]:
    """`count` seeded (start, goal) world points on free cells of one connected region, far apart.

    Raises:
        ValueError: the map has no two free cells that far apart.
    """
    regions, _ = label(costmap.traversable, structure=np.ones((3, 3), bool))
    sizes = np.bincount(regions.ravel())
    sizes[0] = 0
    cells = np.argwhere(regions == int(np.argmax(sizes)))
    rng = np.random.default_rng(seed)
    need = min_separation_m / costmap.grids.cell_size
    pairs: list[Pair] = []
    for _ in range(200 * count):
        if len(pairs) == count:
            break
        a, b = cells[rng.integers(len(cells), size=2)]
        if float(np.hypot(*(a - b))) >= need:
            wa, wb = costmap.world_of(np.stack([a, b]))
            pairs.append(((float(wa[0]), float(wa[1])), (float(wb[0]), float(wb[1]))))
    if len(pairs) < count:
        raise ValueError(f"found only {len(pairs)} free cell pairs {min_separation_m} m apart")
    return pairs


def time_astar(
    scene: str = "S3", pairs: int = 50, seed: int = 0, cell_m: float = 0.05, min_separation_m: float = 6.0
) -> AstarTiming:
    """Time `plan_path` on the scene's true floor plan (see the module).

    Args:
        scene: the scene (S3: the largest, 12 x 14 m, 240 x 280 cells at 5 cm).
        pairs: searches timed.
        seed: seed of the pairs.
        cell_m: the grid's cell size.
        min_separation_m: the least straight-line distance between a pair's start and goal.

    Raises:
        SceneError, ValueError: see `true_grid_maps` and `far_pairs`.
    """
    grids = true_grid_maps(scene, cell_m)
    costmap = build_costmap(grids, half_width=BASE_HALF_WIDTH_M, footprint_margin=NavigationConfig().footprint_margin)
    chosen = far_pairs(costmap, pairs, seed, min_separation_m)
    plan_path(
        costmap, chosen[0][0], chosen[0][1]
    )  # warm the caches once, so the first timed search is not the odd one out
    times = []
    for start, goal in chosen:
        t0 = time.perf_counter()
        plan_path(costmap, start, goal)
        times.append(time.perf_counter() - t0)
    ms = np.asarray(times) * 1e3
    return AstarTiming(
        statistics.median(ms.tolist()), float(np.percentile(ms, 95)), len(times), scene, cell_m, grids.shape
    )


__all__ = ["AstarTiming", "far_pairs", "time_astar", "true_grid_maps"]
