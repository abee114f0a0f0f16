"""The offline closed loop (plant + reference + controller): tracking, hop apex, alpha-fixed vs Eq. 25,
and the sampling model (command delay)."""

from __future__ import annotations

import numpy as np
import pytest

from hopper_controller.reference import hop_reference
from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.closed_loop import SIGNALS, simulate
from hopper_sim.config import load_config


@pytest.fixture(scope="module")
def cfg():
    return load_config(None, ["sim.duration=4.0"])


@pytest.fixture(scope="module")
def paper_log(cfg):
    return simulate(cfg)


def test_toe_tracks_the_reference_in_flight(cfg, paper_log):
    """RMS of z_t - y over the flight half-periods (y > 0) is below 3 mm; the reference is Eq. 26."""
    log = paper_log
    for k in range(0, len(log.t), 97):
        assert log.z_ref[k] == hop_reference(log.t[k], cfg.reference).z
    flying = log.z_ref > 0.0
    assert flying.mean() == pytest.approx(0.5, abs=0.01)
    rms = float(np.sqrt(np.mean((log.z_t[flying] - log.z_ref[flying]) ** 2)))
    assert rms < 3e-3
    # The metric of the table is the same figure.
    r = cfg.robot
    m = run_metrics(vars(log), "hop", (r.z_bls, r.z_bus, r.z_tus))
    assert m.toe_rms_flight_m == pytest.approx(rms, rel=1e-12)


def test_hop_apex_is_constant_across_cycles(cfg, paper_log):
    """The toe apex of every complete cycle is 2A within 1 % and the cycles agree within 1 mm."""
    log = paper_log
    apexes = []
    for cycle in range(int(log.t[-1])):
        window = (log.t >= cycle + 0.5) & (log.t < cycle + 1.0)
        apexes.append(float(log.z_t[window].max()))
    assert len(apexes) == 3
    assert apexes == pytest.approx([2 * cfg.reference.amplitude] * 3, rel=1e-2)
    assert max(apexes) - min(apexes) < 1e-3
    r = cfg.robot
    metric = run_metrics(vars(log), "hop", (r.z_bls, r.z_bus, r.z_tus)).hop_apex_m
    assert metric == pytest.approx(apexes, abs=1e-12)  # the table's per-cycle apex is the same figure


@pytest.mark.parametrize("scenario", ["hop", "drop"])
def test_alpha_fixed_equals_eq_25_until_the_force_first_reaches_f_lim(scenario):
    """controller.mode=alpha_fixed with alpha 1 and the paper mode are the same run (bit for bit) up to
    the first sample with F >= F_lim, and differ after it (Eq. 25 acts only above F_lim). The hop
    lands at t = 0; the drop from 0.3 m falls for ~0.25 s first."""
    cfg = load_config(None, ["sim.duration=1.5", f"scenario.name={scenario}", "scenario.drop_height=0.3"])
    paper_log = simulate(cfg)
    fixed = simulate(cfg.with_values({"controller.mode": "alpha_fixed", "controller.alpha_fixed": 1.0}))
    first = int(np.argmax(paper_log.f_contact >= cfg.alpha.f_lim))
    assert first >= (200 if scenario == "drop" else 1)
    assert paper_log.f_contact[first] >= cfg.alpha.f_lim > paper_log.f_contact[:first].max()
    for name in SIGNALS:
        assert np.array_equal(getattr(fixed, name)[:first], getattr(paper_log, name)[:first]), name
    # F > F_lim strictly at that sample: Eq. 25 lowers alpha there, and the motion differs afterwards.
    assert paper_log.alpha[first] < 1.0 == fixed.alpha[first]
    assert paper_log.f_motor[first] != fixed.f_motor[first]
    assert not np.array_equal(paper_log.z_b[first + 1 :], fixed.z_b[first + 1 :])


def test_command_delay_holds_the_command_of_an_earlier_sample():
    """Sampling model: the plant holds over period k the command computed from sample k - delay."""
    for delay in (0, 2):
        log = simulate(load_config(None, ["sim.duration=0.3", f"timing.command_delay_samples={delay}"]))
        assert np.array_equal(log.f_applied[delay:], log.f_motor[: len(log.t) - delay])
        assert np.all(log.f_applied[:delay] == 0.0)
        assert np.allclose(np.diff(log.t), 1e-3, atol=1e-12)


def test_applied_force_is_the_saturated_command():
    """f_applied is what the plant held: the command, clamped at robot.max_motor_force."""
    cfg = load_config(None, ["robot.max_motor_force=50.0"])
    log = simulate(cfg, 1.0)
    assert np.abs(log.f_motor).max() > 50.0  # the limit binds in this run
    assert np.array_equal(log.f_applied, np.clip(log.f_motor, -50.0, 50.0))
