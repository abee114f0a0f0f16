"""The robot interface (ros2_control-style read/write) and the plant's command gate, without ROS."""

from __future__ import annotations

import math

import pytest

from hopper_msgs.params import ParamError
from hopper_msgs.robot_interface import RobotInterface, backend_class
from hopper_sim.bag.gaps import GridCoverage, grid_gaps
from hopper_sim.closed_loop import make_plant
from hopper_sim.config import RunConfig
from hopper_sim.interface import SimulatedRobot
from hopper_sim.nodes.command_gate import CommandGate, FloodMeter, Refusal, Throttle


def test_simulated_robot_is_the_core_plant_behind_read_and_write():
    cfg = RunConfig()
    robot, plant = SimulatedRobot.from_config(cfg), make_plant(cfg)
    for f in (0.0, 12.5, -40.0, 300.0):
        assert robot.read(0.0) == plant.sample()
        robot.write(f)
        plant.step(f)
        assert robot.applied_force == f
    assert robot.read(0.0) == plant.sample() and robot.read(0.0).t == pytest.approx(4 * cfg.timing.period)


def test_simulated_robot_saturates_the_motor_force():
    cfg = RunConfig()
    lim = cfg.robot.max_motor_force
    robot, plant = SimulatedRobot.from_config(cfg), make_plant(cfg)
    robot.write(10 * lim)
    plant.step(lim)
    assert robot.applied_force == lim and robot.read(0.0) == plant.sample()


def test_backends_are_entry_points_the_simulator_included():
    from importlib.metadata import entry_points

    found = {ep.name: ep.value for ep in entry_points(group="hopper.robot_interfaces")}
    assert found["sim"] == "hopper_sim.interface:SimulatedRobot"  # registered like any driver
    assert backend_class("sim") is SimulatedRobot
    assert issubclass(backend_class("sim"), RobotInterface) and SimulatedRobot.simulated_time
    with pytest.raises(ParamError, match=r"parameter 'node.backend': unknown robot interface 'hw'"):
        backend_class("hw")


def test_no_code_tests_a_backend_by_its_name():
    import re
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src"
    hits = [f"{p}: {m.group(0)}" for p in src.rglob("*.py")
            for m in re.finditer(r"backend\s*[!=]=\s*['\"]\w+['\"]", p.read_text())]
    assert hits == []


def test_gate_refuses_and_counts_non_finite_commands_and_keeps_the_last_valid_one():
    gate = CommandGate(timeout=0.02)
    assert gate.offer_realtime(0.010, 5.0, newest_sample=0.010) is None
    for bad in (math.nan, math.inf, -math.inf):
        assert gate.offer_realtime(0.011, bad, newest_sample=0.011) == Refusal.NAN
    assert gate.refused[Refusal.NAN] == 3 and gate.force_at(0.011) == 5.0
    assert gate.offer_realtime(0.005, 7.0, newest_sample=0.011) == Refusal.OUT_OF_ORDER  # older than the held one
    assert gate.refused_total == 4 and gate.force == 5.0


def test_gate_applies_zero_once_the_command_is_older_than_the_timeout():
    gate = CommandGate(timeout=0.02)
    assert gate.force_at(0.0) == 0.0  # nothing received yet
    gate.offer_realtime(1.0, -8.0, newest_sample=1.0)
    assert gate.force_at(1.0) == -8.0 and gate.force_at(1.02) == -8.0
    assert gate.stale(1.0201) and gate.force_at(1.0201) == 0.0
    gate.offer_realtime(1.05, 3.0, newest_sample=1.05)  # commands return: control resumes
    assert gate.force_at(1.051) == 3.0


def test_a_future_stamped_command_never_takes_over_the_motor():
    """The fault-injection case: commands stamped seconds (or years) ahead of the plant pinned the motor."""
    gate = CommandGate(timeout=0.02)
    assert gate.offer_realtime(0.100, 10.0, newest_sample=0.100) is None
    for ahead in (0.001, 3.0, 1e9):
        assert gate.offer_realtime(0.100 + ahead, 4000.0, newest_sample=0.100) == Refusal.FUTURE
    assert gate.force_at(0.101) == 10.0  # the controller's command still rules
    assert gate.offer_realtime(0.101, 11.0, newest_sample=0.101) is None and gate.force == 11.0
    assert gate.refused == {Refusal.FUTURE: 3}
    assert "future 3" in gate.summary()


def test_realtime_commands_must_answer_a_recent_sample_once():
    gate = CommandGate(timeout=0.02)
    assert gate.offer_realtime(0.050, 1.0, newest_sample=0.080) == Refusal.STALE  # 30 ms old
    assert gate.offer_realtime(0.060, 1.0, newest_sample=0.080) is None  # exactly at the timeout: valid
    assert gate.offer_realtime(0.060, 2.0, newest_sample=0.080) == Refusal.DUPLICATE
    assert gate.force == 1.0


def test_only_the_controller_commands_and_a_second_one_takes_over_only_when_the_first_went_silent():
    gate = CommandGate(timeout=0.02)
    assert gate.offer_realtime(0.010, 5.0, 0.010, source="ctrl-A") is None
    assert gate.offer_realtime(0.011, 99.0, 0.011, source="impostor", controller=False) == Refusal.FOREIGN
    assert gate.offer_realtime(0.011, 42.0, 0.011, source="ctrl-B") == Refusal.FOREIGN  # A is alive
    assert gate.force == 5.0 and gate.source == "ctrl-A"
    assert gate.offer_realtime(0.040, 42.0, 0.040, source="ctrl-B") is None  # A silent for 30 ms > timeout
    assert gate.source == "ctrl-B" and gate.force == 42.0
    assert gate.offer_realtime(0.041, 1.0, 0.041, source="impostor", controller=False) == Refusal.FOREIGN


def test_lockstep_takes_exactly_the_awaited_sample():
    gate = CommandGate(timeout=0.02)
    ms = 1_000_000
    assert gate.offer_lockstep(5 * ms, 1.0, awaited_ns=4 * ms) == Refusal.FUTURE
    assert gate.offer_lockstep(3 * ms, 1.0, awaited_ns=4 * ms) == Refusal.STALE
    assert gate.offer_lockstep(4 * ms, 2.0, awaited_ns=4 * ms, source="A") is None
    assert gate.offer_lockstep(4 * ms, 2.0, awaited_ns=5 * ms, source="A") == Refusal.DUPLICATE  # a re-sent answer
    assert gate.offer_lockstep(5 * ms, 3.0, awaited_ns=5 * ms, source="B") == Refusal.FOREIGN
    assert gate.offer_lockstep(5 * ms, 3.0, awaited_ns=5 * ms, source="B", source_silent=True) is None  # restarted
    assert gate.offer_lockstep(6 * ms, math.nan, awaited_ns=6 * ms, source="B") == Refusal.NAN
    assert dict(gate.refused) == {"future": 1, "stale": 1, "duplicate": 1, "foreign": 1, "nan": 1}


def test_throttle_and_flood_meter():
    warn = Throttle(1.0)
    assert warn("future", 0.0) and not warn("future", 0.5) and warn("stale", 0.5) and warn("future", 1.0)
    floods: list[float] = []
    meter = FloodMeter(rate_hz=100.0, on_flood=floods.append)
    for k in range(201):  # 200 per second: twice the rate, not a flood
        meter.count(k * 0.005)
    assert floods == []
    for k in range(1001):  # 1000 per second: ten times the rate
        meter.count(2.0 + k * 0.001)
    assert len(floods) == 1 and floods[0] == pytest.approx(1000.0, rel=0.01)


def test_grid_coverage_counts_missing_samples_at_the_start_and_inside():
    ms = 1_000_000
    cov = GridCoverage(ms, from_zero=True)
    for k in [*range(170, 300), *range(301, 400), 350]:  # a late recorder, one lost sample, a duplicate
        cov.add(k * ms)
    cov.add(5 * ms + 400_000)  # off the grid
    g = cov.gaps()
    got = (g.received, g.first_k, g.last_k, g.missing_start, g.missing_inside, g.off_grid)
    assert got == (229, 170, 399, 170, 1, 1)
    assert "170 missing at the start (first sample t = 0.170 s)" in g.describe(1e-3) and g.missing == 171
    wall = GridCoverage(ms, from_zero=False)  # system clock: only gaps between first and last count
    for k in (1_700_000_000_000, 1_700_000_000_001, 1_700_000_000_003):
        wall.add(k * ms)
    assert (wall.gaps().missing_start, wall.gaps().missing_inside, len(wall.seen)) == (0, 1, 4)
    assert grid_gaps([], True).describe(1e-3) == "nothing received"


def test_grid_coverage_knows_how_far_a_topic_got_and_counts_a_missing_tail():
    """What the recorder's progress line and its end-of-run check use (issue 9: a topic whose samples
    still waited for repairs when the writer went lost its tail, which nothing counted)."""
    ms = 1_000_000
    cov = GridCoverage(ms, from_zero=True)
    assert cov.last_k() is None
    for k in (*range(5, 10), *range(12, 20), 15):  # a late start, a hole at 10-11, a duplicate
        cov.add(k * ms)
    assert cov.last_k() == 19
    g = cov.gaps(end_k=25)  # the run went on to sample 25 on the other topics
    assert (g.missing_start, g.missing_inside, g.missing_end, g.missing) == (5, 2, 6, 13)
    assert "6 missing at the end (last sample t = 0.019 s)" in g.describe(1e-3)
    assert cov.gaps(end_k=19).missing_end == 0 and cov.gaps().missing_end == 0
    assert g.as_dict()["missing_end"] == 6
    wall = GridCoverage(ms, from_zero=False)  # system clock: stamps far from 0, the same answers
    base = 1_700_000_000_000
    for k in (base, base + 1, base + 3):
        wall.add(k * ms)
    assert wall.last_k() == base + 3 and wall.gaps(end_k=base + 5).missing_end == 2


def test_the_locked_controller_keeps_commanding_and_its_summary_counts_by_reason():
    gate = CommandGate(timeout=0.02)
    assert gate.offer_realtime(0.010, 1.0, 0.010, source="A") is None
    assert gate.offer_realtime(0.011, 2.0, 0.011, source="A") is None  # the locked source, again
    assert gate.offer_realtime(0.012, 3.0, 0.012, source="B") == Refusal.FOREIGN
    assert gate.offer_realtime(0.013, math.nan, 0.013, source="A") == Refusal.NAN
    assert gate.offer_realtime(0.020, 4.0, 0.013, source="A") == Refusal.FUTURE
    assert gate.summary() == "motor commands refused: 3 (foreign 1, future 1, nan 1)"
    assert CommandGate(timeout=0.02).summary() == "no motor command refused"


def test_lockstep_tells_a_duplicate_from_a_stale_answer_at_any_time():
    """Whole-nanosecond stamps at large times (5 s): the last applied sample is recognised exactly."""
    gate = CommandGate(timeout=0.02)
    ns = 5_000_000_000
    assert gate.offer_lockstep(ns, 1.0, awaited_ns=ns) is None
    assert gate.offer_lockstep(ns, 1.0, awaited_ns=ns + 1_000_000) == Refusal.DUPLICATE
    assert gate.offer_lockstep(ns - 1_000_000, 1.0, awaited_ns=ns + 1_000_000) == Refusal.STALE


def test_flood_meter_threshold_rate_and_windows_exactly():
    floods: list[float] = []
    meter = FloodMeter(rate_hz=100.0, on_flood=floods.append)  # flood: more than 300/s
    for i in range(300):  # 300 commands over exactly 1 s: at the threshold, not above it
        meter.count(i / 299)
    assert floods == [] and meter.n == 0  # the window closed and restarted from 0
    for i in range(300):  # the next window: again exactly 300/s
        meter.count(1.0 + (i + 1) / 300)
    assert floods == []
    half = FloodMeter(rate_hz=100.0, on_flood=floods.append, window=0.5)
    for i in range(200):  # 200 in 0.5 s: 400/s
        half.count(10.0 + i * 0.5 / 199)
    assert floods == [pytest.approx(400.0)]
    live = FloodMeter(rate_hz=100.0, on_flood=floods.append)
    live.count()  # the wall clock when no time is given
    assert live.n == 1 and live.start is not None


def test_a_stamp_of_another_clock_is_off_the_grid_and_allocates_nothing():
    """A reference stamped with the system clock (1.8e18 ns) in a run on simulated time: counted off the grid,
    not a bitmap of 4.5e11 samples (the recorder died of MemoryError on a two-host run)."""
    ms = 1_000_000
    cov = GridCoverage(ms, from_zero=True)
    for k in range(5):
        cov.add(k * ms)
    cov.add(1_797_359_386_000 * ms)
    assert cov.off_grid == 1 and cov.received == 5 and len(cov.seen) < 100
    cov.add(5 * ms)
    assert cov.received == 6
