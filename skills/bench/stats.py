"""Statistics the benchmarks report: success rates as raw counts with Wilson score intervals.

A rate from a few hundred episodes is an estimate; the Wilson interval (Wilson 1927; Newcombe 1998, method 3) says
how far it can be from the true rate. It stays inside [0, 1] and is sensible at 0 or n successes, where the normal
approximation collapses to a width of zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

Z95 = 1.959963984540054
"""The 97.5 % quantile of the standard normal: the z of a two-sided 95 % interval."""


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion.

    Args:
        successes: k, with 0 <= k <= n.
        trials: n (0 gives the uninformative interval (0, 1)).
        z: the normal quantile (default: 95 % two-sided).

    Raises:
        ValueError: if the counts are negative, k > n, or z is not positive.
    """
    if trials < 0 or successes < 0 or successes > trials:
        raise ValueError(f"wilson_interval needs 0 <= successes <= trials; got {successes} of {trials}")
    if not z > 0:
        raise ValueError(f"wilson_interval needs a positive z; got {z}")
    if trials == 0:
        return 0.0, 1.0
    n = float(trials)
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    # at k = 0 or k = n one end is exactly 0 or 1; rounding must not push it past
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


@dataclass(frozen=True)
class Rate:
    """A success count over trials, with its Wilson 95 % interval.

    Attributes:
        successes: k.
        trials: n.
    """

    successes: int
    trials: int

    @property
    def value(self) -> float:
        """k / n (0 when n is 0)."""
        return self.successes / self.trials if self.trials else 0.0

    @property
    def interval(self) -> tuple[float, float]:
        """The Wilson 95 % interval."""
        return wilson_interval(self.successes, self.trials)

    def to_json(self) -> dict[str, Any]:
        """`{"successes": k, "trials": n, "rate": k/n, "wilson95": [lo, hi]}` as plain values."""
        lo, hi = self.interval
        return {"successes": self.successes, "trials": self.trials, "rate": self.value, "wilson95": [lo, hi]}

    def __str__(self) -> str:
        lo, hi = self.interval
        return f"{self.successes}/{self.trials} = {self.value:.2f} [{lo:.2f}, {hi:.2f}]"
