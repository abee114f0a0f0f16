"""The force-limiting mode (controller.mode 'force_limit'): phase logic, the admittance law, and the
drop-landing target inside the feasible region; the shortfall reported outside it."""

from __future__ import annotations

import math

import pytest

from hopper_controller.controller import HopperController
from hopper_controller.force_limit import FLIGHT, HOLD, LIMIT, ForceLimiter
from hopper_controller.params import ForceLimitParams
from hopper_msgs.params import ParamError
from hopper_msgs.types import RobotState, ToeReference
from hopper_sim.analysis.landings import check_landing, force_limit_extra, predict_drop
from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.config import load_config
from hopper_sim.report.runs import base_config, drop, replay_states

PERIOD = 1e-3


def state(f: float, v_b: float, v_t: float = 0.0) -> RobotState:
    return RobotState(0.0, 0.5, v_b, 0.0, v_t, f)


GROUND = ToeReference(0.0, 0.0, 0.0)


def test_phases_follow_contact_and_body_velocity():
    fl = ForceLimiter(ForceLimitParams(), PERIOD)
    assert fl.step(state(0.0, -1.0), GROUND, 60.0).phase == FLIGHT  # no force yet
    assert fl.step(state(50.0, -1.0), GROUND, 60.0).phase == LIMIT  # touchdown while falling
    assert fl.step(state(60.0, -0.5), GROUND, 60.0).phase == LIMIT
    held = fl.step(state(60.0, 0.0), GROUND, 60.0)
    assert (held.phase, held.alpha) == (HOLD, 0.0)  # body stopped: hold the leg
    assert fl.step(state(20.0, 0.0), ToeReference(0.0, 0.01, 0.5), 60.0).phase == FLIGHT  # reference lifts off


def test_limit_phase_reference_flow_is_the_admittance_law():
    p = ForceLimitParams(admittance_gain=0.02, admittance_integral_gain=3.0, yield_ratio=0.5)
    fl = ForceLimiter(p, PERIOD)
    fl.step(state(50.0, -1.0, -1.2), GROUND, 60.0)
    s = fl.step(state(70.0, -1.0, -0.4), GROUND, 60.0)
    integral = PERIOD * (50.0 - 60.0) + PERIOD * (70.0 - 60.0)
    assert s.force_error_integral == pytest.approx(integral, abs=1e-15)
    assert s.f_ref == pytest.approx(0.5 * -0.4 + 0.02 * 10.0 + 3.0 * integral)
    assert s.alpha == 1.0


def test_flight_phase_equals_alpha_fixed_one():
    """Before touchdown the mode is the impedance law with alpha = 1 on the scenario's reference."""
    cfg = load_config(None, ["controller.mode=force_limit"])
    fixed = HopperController(cfg.with_values({"controller.mode": "alpha_fixed"}).controller_config())
    mode = HopperController(cfg.controller_config())
    for k in range(20):
        st = RobotState(k * PERIOD, 0.6 - 0.001 * k, -1.0, 0.1 - 0.001 * k, -1.0 + 0.01 * k, 0.0)
        ref = ToeReference(st.t, 0.1, -0.9)
        assert mode.step(st, ref) == fixed.step(st, ref)
    assert mode.last_state.phase == FLIGHT and fixed.last_state is None


def test_update_swaps_params_and_reset_rearms():
    cfg = load_config(None, ["controller.mode=force_limit"])
    ctrl = HopperController(cfg.controller_config())
    ctrl.step(state(50.0, -1.0), GROUND)
    assert ctrl.last_state.phase == LIMIT
    ctrl.update(force_limit=ForceLimitParams(admittance_gain=0.0, admittance_integral_gain=0.0, yield_ratio=1.0))
    ctrl.step(state(55.0, -1.0, -0.3), GROUND)
    assert ctrl.last_state.f_ref == pytest.approx(-0.3)
    ctrl.reset()
    assert ctrl.last_state is None and ctrl.force_limiter.phase == FLIGHT


@pytest.mark.parametrize("bad", [{"yield_ratio": 1.5}, {"admittance_gain": -1.0}, {"contact_force_n": -0.1}])
def test_bad_parameters_name_the_key(bad):
    with pytest.raises(ParamError, match="force_limit." + next(iter(bad))):
        ForceLimitParams(**bad)


@pytest.mark.parametrize("delay", [0, 1])
@pytest.mark.parametrize(("h", "f_lim"), [(0.05, 60.0), (0.065, 50.0), (0.08, 60.0), (0.08, 80.0), (0.05, 100.0)])
def test_drop_landing_meets_the_target(h, f_lim, delay):
    """1 kHz, delay 0 and 1: force within F_lim +/- 10 % from touchdown + 10 ms until the body stops,
    no limiter, robot at rest standing; and the metrics.py numbers agree with the check."""
    cfg = base_config()
    c, log = drop(cfg, h, "force_limit", delay=delay, **{"alpha.f_lim": f_lim})
    chk = check_landing(log, c)
    assert chk.window_min_n >= 0.9 * f_lim and chk.window_max_n <= 1.1 * f_lim
    assert not chk.limiter_hit and chk.at_rest and chk.target_met(f_lim)
    m = run_metrics(vars(log), "drop", (c.robot.z_bls, c.robot.z_bus, c.robot.z_tus))
    assert m.extra["landing_force_max_N"] == chk.window_max_n and not m.limiter_hit
    # standing: the ground carries the whole weight, the body clear of both stops
    assert log.f_contact[-1] == pytest.approx((c.robot.m_b + c.robot.m_t) * c.scenario.g, abs=0.5)
    assert c.robot.z_bls < log.z_b[-1] < c.robot.z_bus


@pytest.mark.parametrize(("h", "f_lim"), [(0.05, 60.0), (0.08, 60.0), (0.08, 80.0)])
def test_stop_time_and_stroke_match_the_momentum_balance(h, f_lim):
    """Ground force ~F_lim after touchdown: stop time M v_td / (F_lim - M g) and body stroke
    M^2 v_td^2 / (2 m_b (F_lim - M g)), within 10 % (the first 10 ms differ from F_lim)."""
    cfg = base_config()
    c, log = drop(cfg, h, "force_limit", delay=1, **{"alpha.f_lim": f_lim})
    chk, p = check_landing(log, c), predict_drop(c, h, f_lim)
    assert chk.body_stopped_after_s == pytest.approx(p.stop_time_s, rel=0.1)
    assert chk.stroke_used_m == pytest.approx(p.stroke_needed_m, rel=0.1)


def test_replayed_controller_reproduces_the_run():
    """The controller is a function of its inputs: stepping a fresh one through the logged samples gives
    the logged motor force; the internal state it exposes covers flight, limit and hold."""
    cfg = base_config()
    c, log = drop(cfg, 0.08, "force_limit", delay=1)
    states, f_motor = replay_states(log, c)
    assert (f_motor == log.f_motor).all()
    assert list(dict.fromkeys(s.phase for s in states)) == [FLIGHT, LIMIT, HOLD]


def test_not_enough_stroke_is_reported():
    """F_lim = 30 N from 0.08 m needs more stroke than L_b - Z_bls: the body hits its stop, and the
    report says so instead of claiming the target."""
    cfg = base_config()
    c, log = drop(cfg, 0.08, "force_limit", delay=1, **{"alpha.f_lim": 30.0})
    extra = force_limit_extra(log, c)
    assert extra["stroke_needed_m"] > extra["stroke_available_m"]
    assert not extra["target_met"]
    assert check_landing(log, c).limiter_hit


def test_force_below_the_touchdown_floor_is_reported():
    """F_lim = 45 N < R_g v_td at 0.08 m: the touchdown peak exceeds F_lim (floor flag set), whatever
    happens after the first 10 ms."""
    cfg = base_config()
    c, log = drop(cfg, 0.08, "force_limit", delay=1, **{"alpha.f_lim": 45.0})
    extra = force_limit_extra(log, c)
    assert extra["touchdown_floor_N"] == pytest.approx(c.robot.r_g * math.sqrt(2 * c.scenario.g * 0.08))
    assert extra["floor_above_f_lim"] and extra["touchdown_peak_N"] > 45.0


def test_literal_law_misses_the_target_where_the_mode_meets_it():
    cfg = base_config()
    c, log = drop(cfg, 0.08, "paper", delay=1)
    assert not check_landing(log, c).target_met(c.alpha.f_lim)


def test_periodic_hopping_keeps_its_apex_after_each_limited_landing():
    """Outside the feasible region (A = 0.2 m: floor 100 N > F_lim) the mode must not break hopping:
    the bumpless re-arm at lift-off restores the toe's tracking, so every later flight reaches the
    same apex as with the literal law (2A = 0.4 m)."""
    from hopper_sim.closed_loop import simulate

    apex = {}
    for mode in ("paper", "force_limit"):
        cfg = load_config(None, [f"controller.mode={mode}"])
        log = simulate(cfg, 4.0)
        r = cfg.robot
        apex[mode] = run_metrics(vars(log), "hop", (r.z_bls, r.z_bus, r.z_tus)).hop_apex_m
    later = [a for a in apex["force_limit"] if a > 0.1]
    assert len(later) >= 3
    assert max(abs(a - 2 * 0.2) for a in later) < 0.005
    assert max(abs(a - apex["paper"][-1]) for a in later) < 0.005


def test_rearm_restarts_the_impedance_integral_at_the_position_error():
    ctrl = HopperController(load_config(None, ["controller.mode=force_limit"]).controller_config())
    ctrl.step(RobotState(0.0, 0.5, -1.0, -0.001, -1.0, 80.0), ToeReference(0.0, 0.0, 0.0))  # limit
    assert ctrl.force_limiter.phase == LIMIT
    ctrl.step(RobotState(0.5, 0.4, -0.5, -0.002, 0.0, 20.0), ToeReference(0.5, 0.01, 1.0))  # lift-off
    assert ctrl.force_limiter.phase == FLIGHT
    # rebased to z_ref - z_t = 0.012, then one backward-Euler increment T * f1 = 1e-3 * (1.0 - 0.0)
    assert ctrl.impedance.integral == pytest.approx(0.012 + 1e-3, abs=1e-12)
