"""RateGuard (hopper_sim.nodes.rate_guard): distinct commands per second of robot time, against closed
forms: a loop that answers every sample, every other one, and one that stops answering (the watchdog's)."""

from __future__ import annotations

import pytest

from hopper_sim.nodes.rate_guard import RateGuard

T = 0.001


def run(guard: RateGuard, periods: int, answered) -> list[float | None]:
    """``answered(k)``: the sample whose command period k applies (a loop that skips samples holds one)."""
    return [guard.observe(k * T, answered(k)) for k in range(periods)]


def test_a_loop_that_answers_every_sample_is_never_reported():
    guard = RateGuard(1000.0)
    assert set(run(guard, 1000, lambda k: k * T)) == {None} and guard.low == 0


def test_a_loop_that_answers_every_other_sample_runs_at_500_hz_and_is_reported():
    """Each command held for two periods: 500 Hz of control, below 750 (0.75 of 1 kHz)."""
    guard = RateGuard(1000.0)
    out = run(guard, 300, lambda k: (k - k % 2) * T)
    assert out[:99] == [None] * 99  # the first window is still filling
    assert all(r == pytest.approx(500.0, abs=10.0) for r in out[100:])


def test_four_of_five_answered_is_800_hz_and_passes():
    guard = RateGuard(1000.0)
    stamps = [k for k in range(300) if k % 5 != 4]
    held = lambda k: max(s for s in stamps if s <= k) * T  # noqa: E731
    assert set(run(guard, 300, held)) == {None}


def test_no_valid_command_is_the_watchdogs_and_restarts_the_window():
    """0 N periods (a dead controller) are not a slow loop; afterwards a full window is measured anew."""
    guard = RateGuard(1000.0)
    out = run(guard, 400, lambda k: None if 100 <= k < 200 else (k - k % 2) * T)
    assert out[100:300] == [None] * 200  # stale, then a new window filling from k = 200
    assert out[300] is not None


def test_the_minimum_scales_with_the_configured_rate():
    assert RateGuard(250.0).min_rate_hz == pytest.approx(187.5)
    guard = RateGuard(250.0, window=0.2)
    assert set(guard.observe(k * 0.004, (k - k % 2) * 0.004) for k in range(50)) == {None}
    assert guard.observe(50 * 0.004, 50 * 0.004) == pytest.approx(125.0, abs=5.0)
