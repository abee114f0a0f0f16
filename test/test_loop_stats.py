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


def test_paced_loop_runs_at_its_deadlines_and_skips_what_it_missed_instead_of_bursting():
    from hopper_msgs.ros.pacing import PacedLoop

    now = [100.0]
    calls: list[float] = []
    loop = PacedLoop(0.001, lambda: calls.append(now[0]), clock=lambda: now[0])
    assert loop.wait(now[0]) is None and not loop.run_due(now[0])  # not started
    loop.start()
    assert loop.wait(100.0) == pytest.approx(0.001)
    assert not loop.run_due(100.0005) and calls == []
    now[0] = 100.001
    assert loop.run_due(now[0]) and calls == [100.001]
    assert loop.wait(100.001) == pytest.approx(0.001)  # the next deadline is one period on, not from now
    now[0] = 100.0025
    assert loop.run_due(now[0]) and loop.skipped == 0  # late by half a period: runs, keeps the grid
    assert loop.deadline == pytest.approx(100.003)
    now[0] = 100.0071  # 4.1 periods late: one call, the missed deadlines are skipped and counted
    assert loop.run_due(now[0]) and len(calls) == 3
    assert loop.skipped == 4 and loop.deadline == pytest.approx(100.008)  # 100.004 .. 100.007 skipped
    assert not loop.run_due(now[0])  # no burst
    loop.stop()
    assert not loop.run_due(200.0) and loop.wait(200.0) is None


def test_command_ages_are_counted_per_applied_period():
    from hopper_sim.nodes.command_gate import CommandGate

    gate = CommandGate(timeout=0.0025)
    assert gate.age(0.0, 0.001) is None  # nothing accepted yet: 0 N
    assert gate.offer_realtime(0.010, 5.0, 0.010) is None
    assert [gate.age(t, 0.001) for t in (0.010, 0.011, 0.012, 0.013)] == [0, 1, 2, None]  # stale after 2.5 ms
    stats = LoopStats()
    for age in (0, 0, 1, 2, None):
        stats.applied(age)
    assert stats.share_within(0) == pytest.approx(0.4)
    assert stats.share_within(1) == pytest.approx(0.6)
    assert LoopStats().share_within(1) is None
