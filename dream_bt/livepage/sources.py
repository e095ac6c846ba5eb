"""What the live page shows besides the tree: the map and the camera, as plain data.

The engine does not know the memory, the simulator or the skills; the application hands the live page a
:class:`SceneSource` that reads them (``dream_bt.app.live_sources`` for the simulator) and returns plain
dataclasses of numpy arrays and tuples. The page calls the source on the tick thread, a few times a second at
most and only when someone looks or a snapshot is due, so a source may read the memory without locks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree

#: The map's layers the page knows how to colour, in drawing order.
OCCUPANCY = "occupancy"
RECENCY = "recency"
SEMANTIC = "semantic"


@dataclass
class MapFrame:
    """The robot's 2D map of one moment, with where it is and where it goes.

    Attributes:
        origin: (x, y) in metres of the corner of cell [0, 0].
        resolution: cell edge in metres.
        occupancy: (ni, nj) int8 grid, rows along x and columns along y: -1 unknown, 0 navigable, 1 obstacle,
            2 frontier.
        values: value maps over the same grid, 0..1 and NaN where nothing was seen: ``recency`` (V_T),
            ``semantic`` (V_S for the task's words), any other name the source has.
        pose: (x, y, heading) of the base, metres and radians.
        path: (n, 2) the base's positions so far.
        plan: (m, 2) the path the base is following (the planned waypoints ahead).
        target: (x, y) of the cached target, or None.
        dock: (x, y) of the docking point, or None.
        label: the target's words, shown beside it.
    """

    origin: tuple[float, float]
    resolution: float
    occupancy: np.ndarray
    values: dict[str, np.ndarray] = field(default_factory=dict)
    pose: tuple[float, float, float] | None = None
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    plan: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    target: tuple[float, float] | None = None
    dock: tuple[float, float] | None = None
    label: str = ""


@dataclass
class CameraFrame:
    """The wrist camera's latest images, and the localizer's latest detection.

    Attributes:
        rgb: (h, w, 3) uint8 colour image, or None.
        depth: (h, w) depth in metres (0 or NaN where unknown), or None.
        stamp: robot time of the images (s).
        detection: (h, w, 3) uint8 image the target was detected in, or None.
        box: the detection's box (x0, y0, x1, y1) in pixels of ``detection``, or None.
        answer: the verifier's answer on that image ("" when there is none).
        query: the words the detection was for.
    """

    rgb: np.ndarray | None = None
    depth: np.ndarray | None = None
    stamp: float = 0.0
    detection: np.ndarray | None = None
    box: tuple[float, float, float, float] | None = None
    answer: str = ""
    query: str = ""


class SceneSource(Protocol):
    """What the live page reads the map and the camera from; both are called on the tick thread."""

    def map_frame(self, tree: BuiltTree) -> MapFrame | None:
        """The map now, or None while there is none."""

    def camera_frame(self, tree: BuiltTree) -> CameraFrame | None:
        """The camera now, or None while there is nothing to show."""
