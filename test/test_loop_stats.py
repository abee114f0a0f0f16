"""The plant's realtime loop statistics: latency, late and missed periods (ROS-free)."""

from __future__ import annotations

import pytest

from hopper_sim.nodes.loop_stats import LoopStats


def test_answer_within_the_period_is_neither_late_nor_missed():
    s = LoopStats()
    for k in range(5):
        s.sample_published(k, wall=k * 1e-3)
        s.command_received(k, wall=k * 1e-3 + 0.4e-3)
        s.tick(k)
    assert (s.periods, s.late, s.missed) == (5, 0, 0)
    assert s.latencies == pytest.approx([0.4e-3] * 5)


def test_one_sample_delay_is_late_but_not_missed():
    s = LoopStats()
    s.sample_published(0, 0.0)
    s.tick(0)  # command 0 not in yet: late
    for k in range(1, 6):
        s.sample_published(k, k * 1e-3)
        s.command_received(k - 1, k * 1e-3 + 0.1e-3)  # answers arrive one period after their sample
        s.tick(k)
    assert s.late == 6
    assert s.missed == 0


def test_no_answers_are_missed_periods():
    s = LoopStats()
    for k in range(4):
        s.sample_published(k, k * 1e-3)
        s.tick(k)
    assert s.late == 4
    assert s.missed == 3  # the first tick has no sample before it
    assert "no commands answered" in s.summary()
