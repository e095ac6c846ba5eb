"""The tree's clock: timing nodes read it, so a simulated run can go faster than real time."""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    """A source of robot time in seconds."""

    def now(self) -> float:
        """The current robot time in seconds."""
        ...


class WallClock:
    """Robot time is the machine's monotonic time (a real robot)."""

    def __init__(self) -> None:
        self._start = time.monotonic()

    def now(self) -> float:
        """Seconds since this clock was made."""
        return time.monotonic() - self._start


class SimulatedClock:
    """Robot time that moves only when told to (the simulator, tests, ``dream-bt tick``).

    Args:
        start: the initial time in seconds.
    """

    def __init__(self, start: float = 0.0) -> None:
        self._now = start

    def now(self) -> float:
        """The current simulated time."""
        return self._now

    def advance(self, seconds: float) -> None:
        """Move time forward.

        Raises:
            ValueError: for a negative step (time never runs backwards).
        """
        if seconds < 0:
            raise ValueError(f"a clock cannot go back in time (asked to advance by {seconds} s)")
        self._now += seconds

    def set(self, seconds: float) -> None:
        """Jump to an absolute time not earlier than now."""
        self.advance(seconds - self._now)
