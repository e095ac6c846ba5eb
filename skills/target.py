"""The Target that skill leaves pass each other on the blackboard: where an object is, and how sure we are.

Localize writes it; Navigate, Reacquire, Pickup and Place read it, and Navigate and Reacquire write it back when
they see the object again (the cached target of the paper, Sec. III-B). In a tree file a target can also be
written as a literal, ``target="2.1;6.0;0.8"`` (x;y;z in the map frame), for a tree that goes to a known place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Target:
    """A localized object in the map frame.

    Attributes:
        query: the words it was found for ("green bowl").
        position: (x, y, z) in metres, map frame.
        image_id: the memory image it was verified in (-1: none, e.g. a literal target).
        retrieval_score: the best voxel's inner product with the query (the localizer's first stage).
        detector_score: the detector's confidence on that image.
        caption: the verifier's caption ("" without a verifier).
        seen_at: robot time (s) of the image it was last seen in.
        box: the detection box (x0, y0, x1, y1) in that image, pixels.
        rejected: floor-plan places (x, y) where this object was looked for and judged gone (a stale cache):
            Localize, Reacquire and Navigate pass over candidates within `stale_distance` of them, so that a
            look-alike standing where the object was is not taken for it again.
    """

    query: str
    position: tuple[float, float, float]
    image_id: int = -1
    retrieval_score: float = 0.0
    detector_score: float = 0.0
    caption: str = ""
    seen_at: float = 0.0
    box: tuple[float, float, float, float] | None = None
    rejected: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        pos = tuple(float(v) for v in self.position)
        if len(pos) != 3 or not all(math.isfinite(v) for v in pos):
            raise ValueError(f"a Target's position must be three finite numbers, got {self.position!r}")
        object.__setattr__(self, "position", pos)

    def rejecting(self, *places: tuple[float, float]) -> Target:
        """The same target with more places where it was judged gone."""
        return replace(self, rejected=self.rejected + tuple((float(x), float(y)) for x, y in places))

    @property
    def xy(self) -> tuple[float, float]:
        """The position on the floor plan."""
        return (self.position[0], self.position[1])

    def distance_xy(self, xy: tuple[float, float]) -> float:
        """Distance (m) on the floor plan from `xy`."""
        return math.hypot(self.position[0] - xy[0], self.position[1] - xy[1])

    def moved_to(self, position: np.ndarray | tuple[float, float, float], **changes: Any) -> Target:
        """The same target seen somewhere else (and with other scores, image, time)."""
        x, y, z = (float(v) for v in position)
        return replace(self, position=(x, y, z), **changes)

    @classmethod
    def from_localization(cls, result: Any, seen_at: float) -> Target:
        """A target from a `memory.localizer.pipeline.LocalizationResult`."""
        x, y, z = (float(v) for v in result.position)
        b0, b1, b2, b3 = (float(v) for v in result.box)
        return cls(
            query=result.query,
            position=(x, y, z),
            image_id=int(result.image_id),
            retrieval_score=float(result.retrieval_score),
            detector_score=float(result.detector_score),
            caption=str(result.caption),
            seen_at=float(seen_at),
            box=(b0, b1, b2, b3),
        )

    @classmethod
    def from_bt_string(cls, text: str) -> Target:
        """A literal target ``"x;y;z"`` (metres, map frame), as BehaviorTree.CPP's ``convertFromString``.

        Raises:
            ValueError: the text is not three numbers separated by ';'.
        """
        parts = [p.strip() for p in text.split(";")]
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"'{text}' is not a target; expected 'x;y;z' in metres (e.g. '2.1;6.0;0.8')")
        return cls(query="", position=(values[0], values[1], values[2]))

    def to_event(self) -> dict[str, Any]:
        """JSON-able values for the event log and the result."""
        return {
            "query": self.query,
            "position": [round(v, 3) for v in self.position],
            "image_id": self.image_id,
            "retrieval_score": round(self.retrieval_score, 4),
            "detector_score": round(self.detector_score, 4),
            "caption": self.caption,
            "seen_at": round(self.seen_at, 3),
        }

    def __str__(self) -> str:
        x, y, z = self.position
        return f"{self.query or 'target'} at ({x:.2f}, {y:.2f}, {z:.2f})"


__all__ = ["Target"]
