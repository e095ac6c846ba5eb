"""Wilson score intervals against published values, and the rate record the benches print."""

from __future__ import annotations

import pytest

from skills.bench.stats import Rate, wilson_interval


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        (81, 263, 0.2553, 0.3662),  # Newcombe (1998), Table I, method 3
        (15, 148, 0.0624, 0.1605),  # ibid.
        (0, 20, 0.0, 0.1611),  # ibid.
        (1, 29, 0.0061, 0.1718),  # ibid.
        (5, 10, 0.2366, 0.7634),
        (10, 10, 0.7225, 1.0),
    ],
)
def test_wilson_interval_matches_published_values(k: int, n: int, low: float, high: float) -> None:
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)


def test_interval_contains_the_rate_narrows_with_n_and_is_symmetric() -> None:
    widths = []
    for n in (10, 100, 1000):
        lo, hi = wilson_interval(n * 7 // 10, n)
        assert lo < 0.7 < hi
        widths.append(hi - lo)
    assert widths[0] > widths[1] > widths[2]
    lo, hi = wilson_interval(3, 10)
    lo2, hi2 = wilson_interval(7, 10)
    assert lo == pytest.approx(1 - hi2) and hi == pytest.approx(1 - lo2)
    assert wilson_interval(0, 0) == (0.0, 1.0)


@pytest.mark.parametrize(("k", "n"), [(-1, 5), (6, 5), (1, -1)])
def test_bad_counts_are_errors(k: int, n: int) -> None:
    with pytest.raises(ValueError, match="0 <= successes <= trials"):
        wilson_interval(k, n)


def test_rate_prints_counts_and_interval() -> None:
    r = Rate(81, 263)
    assert str(r) == "81/263 = 0.31 [0.26, 0.37]"
    data = r.to_json()
    assert data["successes"] == 81 and data["trials"] == 263 and data["wilson95"][0] == pytest.approx(0.2553, abs=1e-4)
    assert Rate(0, 0).value == 0.0
