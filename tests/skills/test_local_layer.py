"""The local obstacle layer: near the base, the last seconds of frames replace the memory's obstacle evidence.

A camera looks at a wall 1.3 m ahead over a free floor; the memory's map has the wall 0.2 m nearer (an older,
displaced copy, as SLAM drift leaves one) and an obstacle behind the camera. The layer moves the wall to where the
frame sees it, and leaves alone what the frame did not see.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from memory.maps2d import GridMaps
from memory.observations import encode_depth_mm
from memory.synthetic import Box, RoomRenderer, look_at, tour_intrinsics
from skills.navigation.local_layer import LocalLayer, LocalLayerConfig, unique_cells_counted
from skills.navigation.planner import _near

CELL = 0.05
WALL_X = 1.5
SHAPE = (120, 160)


@dataclass
class FakeObservation:
    obs_id: int
    timestamp: float
    optimised_pose: np.ndarray
    depth: np.ndarray
    depth_stride: int = 1

    @property
    def depth_png(self) -> bytes:
        return encode_depth_mm(np.rint(self.depth * 1000).astype(np.uint16))

    def decode_depth_strided(self) -> np.ndarray:
        return np.rint(self.depth * 1000).astype(np.float32) * np.float32(0.001)

    def strided_intrinsics(self) -> np.ndarray:
        return tour_intrinsics(SHAPE)


@dataclass
class FakeMemory:
    observations: list[FakeObservation]


def frame(obs_id: int, timestamp: float) -> FakeObservation:
    room = RoomRenderer(
        [
            Box((0.0, 0.0, -0.05), (2.5, 2.5, 0.05), (150, 140, 120)),  # the floor
            Box((WALL_X, 0.5, 0.0), (0.05, 1.5, 1.0), (200, 200, 190)),  # the wall ahead
        ]
    )
    pose = look_at(np.array([0.2, 1.25, 1.1]), np.array([WALL_X, 1.25, 0.3]))
    _, depth = room.render(tour_intrinsics(SHAPE), pose, SHAPE)
    return FakeObservation(obs_id, timestamp, pose, depth)


def memory_grids() -> GridMaps:
    obstacle = np.zeros((50, 50), bool)
    obstacle[26, 15:35] = True  # the wall's displaced copy at x = 1.3 m
    obstacle[1, 1] = True  # something behind the camera
    return GridMaps.from_obstacles(obstacle, CELL)


def test_the_recent_frame_puts_the_wall_where_it_sees_it_and_keeps_what_it_did_not_see() -> None:
    grids = memory_grids()
    layer = LocalLayer(FakeMemory([frame(1, 10.0)]), LocalLayerConfig(max_range=3.0))  # type: ignore[arg-type]
    out = layer.apply(grids, now=12.0)
    wall_i = int(WALL_X / CELL)
    assert out.obstacle[wall_i, 22:28].all(), "the wall the frame sees is an obstacle"
    assert not out.obstacle[26, 22:28].any(), "the displaced copy, over floor the frame sees, is gone"
    assert out.navigable[26, 22:28].all()
    assert out.obstacle[1, 1], "what the frame did not see stays as the memory had it"
    assert grids.obstacle[26, 22:28].all(), "the memory's own grid is not changed"


def test_points_beyond_the_range_and_frames_older_than_the_window_do_not_count() -> None:
    grids = memory_grids()
    old = LocalLayer(FakeMemory([frame(1, 0.0)]), LocalLayerConfig(window_s=8.0, max_range=3.0))  # type: ignore[arg-type]
    assert np.array_equal(old.apply(grids, now=12.0).obstacle, grids.obstacle)
    near = LocalLayer(FakeMemory([frame(1, 10.0)]), LocalLayerConfig(max_range=1.0))  # type: ignore[arg-type]
    out = near.apply(grids, now=12.0)
    # the wall is 1.4 m and more from the camera: out of range, so the memory's copy stands
    assert out.obstacle[26, 22:28].all() and not out.obstacle[int(WALL_X / CELL), 22:28].any()


def test_unique_cells_are_numpys_rows_in_order_with_their_counts() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        cells = rng.integers(-40, 40, size=(int(rng.integers(1, 200)), 2))
        rows, counts = unique_cells_counted(cells)
        expected_rows, expected_counts = np.unique(cells, axis=0, return_counts=True)
        assert np.array_equal(rows, expected_rows)
        assert np.array_equal(counts, expected_counts)
    rows, counts = unique_cells_counted(np.zeros((0, 2), np.int64))
    assert rows.shape == (0, 2) and counts.shape == (0,)


def test_cells_near_centres_are_those_within_the_radius_even_of_centres_off_the_grid() -> None:
    @dataclass
    class Grid:
        shape: tuple[int, int]
        cell_size: float = CELL

    rng = np.random.default_rng(4)
    grid = Grid((30, 40))
    ii, jj = np.mgrid[0:30, 0:40]
    for radius in (0.0, 0.05, 0.12, 0.3):
        centres = rng.integers(-8, 48, size=(12, 2))
        # The definition: a cell is near when its centre is within the radius of a centre cell's.
        distance = np.min(np.hypot(ii[..., None] - centres[:, 0], jj[..., None] - centres[:, 1]), axis=-1)
        assert np.array_equal(_near(grid, centres, radius), distance * CELL <= radius), radius  # type: ignore[arg-type]
