"""A deadline in tree time: what Delay, Timeout and Sleep arm where BehaviorTree.CPP starts a ``TimerQueue`` timer.

BehaviorTree.CPP fires a timer thread between ticks; dream-bt checks the deadline against the tree's clock
when the node is ticked (see docs/btcpp-semantics.md, section 6). Both nodes compare the same way, so a
deadline that lands on a tick (within a microsecond of rounding) has passed on that tick.
"""

from __future__ import annotations

from dataclasses import dataclass

# Tick times are sums of float periods: 0.1 * 3 is 0.30000000000000004. Compared in milliseconds.
_ROUNDING_MS = 1e-6


@dataclass
class Deadline:
    """A duration that starts when armed and has passed once the clock reaches its end.

    Attributes:
        started_at: when it was armed (seconds of tree time), or ``None`` while it is not armed.
        duration_ms: how long it lasts once armed.
    """

    started_at: float | None = None
    duration_ms: int = 0

    @property
    def armed(self) -> bool:
        """Whether it has been started and not cancelled since."""
        return self.started_at is not None

    @property
    def ends_at(self) -> float | None:
        """When it passes (seconds of tree time), or ``None`` while it is not armed."""
        return None if self.started_at is None else self.started_at + self.duration_ms / 1000.0

    def arm(self, now: float, duration_ms: int) -> None:
        """Start it at ``now`` (seconds) for ``duration_ms`` milliseconds."""
        self.started_at = now
        self.duration_ms = duration_ms

    def passed(self, now: float) -> bool:
        """Whether it is armed and ``now`` is at or after its end."""
        if self.started_at is None:
            return False
        return (now - self.started_at) * 1000.0 >= self.duration_ms - _ROUNDING_MS

    def cancel(self) -> None:
        """Disarm it (the node completed or was halted)."""
        self.started_at = None
