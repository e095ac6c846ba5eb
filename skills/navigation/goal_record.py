"""What an exploring leaf remembers across its runs: the goals that failed, the places it looked around from, and
the places where a look met furniture (`skills.leaves.explore`; Revisit inherits it).

A retrying tree starts the leaf again and again; without this record each run would choose the goal that just
failed, drive back to where it just looked, or turn again where the base cannot turn. Each list keeps its newest
entries only, so an old failure is tried again in the end (the map may have changed since).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from skills.navigation.frontier import FrontierGoal

EXCLUSION_RADIUS = 0.5
"""A frontier this close (m) to a goal that failed is not chosen while that goal is remembered."""

REMEMBERED_FAILURES = 12
"""How many failed goals (and cut-short looks) the record keeps (the oldest is forgotten first)."""

LOOKED_RADIUS = 1.0
"""A frontier this close (m) to a place the node looked around from is not a goal: the look sees the floor from
0.5 to 2.6 m around the base, so what it left unknown this near is hidden from that side. (1.5 m also dropped
the frontier beyond a narrow door seen at a slant, measured on S4.)"""

REMEMBERED_LOOKS = 60
"""How many look-around places the record keeps."""

CUT_SHORT_RADIUS = 0.3
"""A base this close (m) to where a look met furniture does not look around there first: it drives to a goal."""


@dataclass
class GoalRecord:
    """The leaf's memory of its runs, newest last.

    Attributes:
        failed: (x, y) of goals that failed (unreachable, blocked, or still unknown after a look from next to them).
        looks: (x, y, robot time) of the places the leaf looked around from.
        cut_short: (x, y) of the places where a look met furniture and stopped.
    """

    failed: list[tuple[float, float]] = field(default_factory=list)
    looks: list[tuple[float, float, float]] = field(default_factory=list)
    cut_short: list[tuple[float, float]] = field(default_factory=list)

    def excluded(self, xy: tuple[float, float]) -> bool:
        """Whether `xy` lies within `EXCLUSION_RADIUS` of a goal that failed."""
        return any(math.dist(xy, bad) < EXCLUSION_RADIUS for bad in self.failed)

    def remember_failure(self, xy: tuple[float, float]) -> None:
        """Record a goal that failed."""
        self.failed.append(xy)
        del self.failed[:-REMEMBERED_FAILURES]

    def forget_failures(self) -> None:
        """Forget every failed goal (each reachable goal lay near one: a later run tries them again)."""
        self.failed.clear()

    def remember_look(self, x: float, y: float, time: float) -> None:
        """Record a look around from (x, y) at robot `time`."""
        self.looks.append((x, y, time))
        del self.looks[:-REMEMBERED_LOOKS]

    def looked_near(self, goals: list[FrontierGoal], lost_since: float | None = None) -> np.ndarray:
        """(n,) bool: the goals within `LOOKED_RADIUS` of a place looked around from.

        A frontier that a full look from nearby left unknown cannot be seen from where the base can stand (the
        floor behind a table, the strip at a wall's foot that depth misses at a grazing angle): driving there again
        shows nothing. A revisit goal of a search for a target lost at `lost_since` counts as looked at only by a
        look since then: what a look there left stale is hidden from there (behind a wall: the count is of cells,
        not of lines of sight).
        """
        if not self.looks or not goals:
            return np.zeros(len(goals), bool)
        xy = np.array([goal.xy for goal in goals])
        looks = np.array(self.looks)
        gaps = np.linalg.norm(xy[:, None, :] - looks[None, :, :2], axis=2) < LOOKED_RADIUS
        revisits = np.array([goal.revisit for goal in goals])
        since = -np.inf if lost_since is None else lost_since
        recent = looks[:, 2] >= since
        return np.asarray(np.where(revisits, (gaps & recent[None, :]).any(axis=1), gaps.any(axis=1)))

    def remember_cut_short(self, xy: tuple[float, float]) -> None:
        """Record where a look met furniture."""
        self.cut_short.append(xy)
        del self.cut_short[:-REMEMBERED_FAILURES]

    def cut_short_near(self, xy: tuple[float, float]) -> bool:
        """Whether a look met furniture within `CUT_SHORT_RADIUS` of `xy`."""
        return any(math.dist(xy, at) < CUT_SHORT_RADIUS for at in self.cut_short)


__all__ = [
    "CUT_SHORT_RADIUS",
    "EXCLUSION_RADIUS",
    "LOOKED_RADIUS",
    "REMEMBERED_FAILURES",
    "REMEMBERED_LOOKS",
    "GoalRecord",
]
