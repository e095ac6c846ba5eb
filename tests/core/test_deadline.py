"""The tree-time deadline that Delay, Timeout and Sleep share."""

from __future__ import annotations

from dream_bt.nodes.deadline import Deadline


def test_a_deadline_passes_at_its_end_despite_float_rounding() -> None:
    deadline = Deadline()
    assert not deadline.armed and not deadline.passed(10.0)
    deadline.arm(0.1, 200)
    assert deadline.armed and deadline.ends_at is not None and abs(deadline.ends_at - 0.3) < 1e-12
    assert not deadline.passed(0.1 + 0.1)
    # Three periods of 0.1 s are 0.30000000000000004 s; the 200 ms deadline armed at 0.1 s has passed there.
    assert deadline.passed(0.1 + 0.1 + 0.1)
    deadline.cancel()
    assert not deadline.armed and not deadline.passed(5.0) and deadline.ends_at is None


def test_a_zero_deadline_has_passed_as_soon_as_it_is_armed() -> None:
    deadline = Deadline()
    deadline.arm(1.5, 0)
    assert deadline.passed(1.5)
