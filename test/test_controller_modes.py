"""HopperController in every mode with non-default values, against hand computations of Eq. 15-19
(impedance law), Eq. 25 (alpha law) and the force-limiting mode's admittance law, sample by sample."""

from __future__ import annotations

import math

import pytest

from hopper_controller.alpha import AlphaLaw
from hopper_controller.controller import ControllerConfig, HopperController
from hopper_controller.force_limit import FLIGHT, HOLD, LIMIT
from hopper_controller.params import AlphaParams, ControllerParams, ForceLimitParams, ImpedanceParams, ReferenceParams
from hopper_controller.reference import drop_reference, hop_reference, toe_reference
from hopper_msgs.params import ScenarioParams, TimingParams
from hopper_msgs.types import RobotState, ToeReference

T = 1e-3
IMP = ImpedanceParams(mu_h=2.0, r_c=50.0, m_c=0.01, k_c=300.0)


def _controller(mode: str, alpha_fixed: float = 1.0, **alpha: float) -> HopperController:
    return HopperController(
        ControllerConfig(
            timing=TimingParams(control_rate_hz=1.0 / T),
            controller=ControllerParams(mode=mode, alpha_fixed=alpha_fixed),
            impedance=IMP,
            alpha=AlphaParams(**alpha),
            force_limit=ForceLimitParams(admittance_gain=0.02, admittance_integral_gain=3.0, yield_ratio=0.5),
        )
    )


def _impedance(f1s: list[float]) -> list[float]:
    """Eq. 15-19 discretized by hand: mu_H (M_c (f1_k - f1_{k-1}) / T + R_c f1_k + K_c T sum f1), f1_{-1} = f1_0."""
    out, integral, last = [], 0.0, None
    for f1 in f1s:
        integral += T * f1
        deriv = 0.0 if last is None else (f1 - last) / T
        last = f1
        out.append(IMP.mu_h * (IMP.m_c * deriv + IMP.r_c * f1 + IMP.k_c * integral))
    return out


SAMPLES = [  # (t, v_b, v_t, f_contact, ref.v)
    (0.0, -1.0, -1.2, 0.0, -0.9),
    (0.001, -0.8, -0.5, 30.0, -0.4),
    (0.002, -0.6, 0.1, 90.0, 0.0),
    (0.003, 0.2, 0.3, 20.0, 0.5),
]


@pytest.mark.parametrize("alpha", [0.5, 0.0, 0.25])
def test_alpha_fixed_is_the_impedance_law_with_that_alpha(alpha):
    """mode alpha_fixed, alpha = 0.5 (and 0, 0.25): f1 = f_ref + (1 - alpha) v_b - v_t with f_ref = y',
    whatever the ground force (Eq. 25 is not used); the output carries the sample's time and alpha."""
    ctrl = _controller("alpha_fixed", alpha_fixed=alpha, f_lim=10.0, k_gp=0.01)
    f1s = [v_ref + (1.0 - alpha) * v_b - v_t for _, v_b, v_t, _, v_ref in SAMPLES]
    expected = _impedance(f1s)
    for (t, v_b, v_t, f, v_ref), f_m in zip(SAMPLES, expected, strict=True):
        out = ctrl.step(RobotState(t, 0.6, v_b, 0.0, v_t, f), ToeReference(t, 0.0, v_ref))
        assert out.t == t and out.alpha == alpha
        assert out.f_motor == pytest.approx(f_m, rel=1e-12, abs=1e-12)
    assert ctrl.last_state is None


def test_first_sample_of_alpha_fixed_half_by_hand():
    """One step written out: alpha 0.5, f_ref = -0.9, v_b = -1.0, v_t = -1.2: f1 = -0.9 - 0.5 + 1.2 = -0.2,
    F = mu_H (R_c f1 + K_c T f1) = 2 (50 (-0.2) + 300e-3 (-0.2)) = -20.12 N."""
    ctrl = _controller("alpha_fixed", alpha_fixed=0.5)
    out = ctrl.step(RobotState(0.0, 0.6, -1.0, 0.0, -1.2, 0.0), ToeReference(0.0, 0.0, -0.9))
    assert out.f_motor == pytest.approx(-20.12, rel=1e-12)


def test_paper_mode_takes_alpha_from_eq_25_of_the_force_sensor():
    """mode paper: alpha = Eq. 25 of f_contact (an AlphaLaw fed the same forces), then the impedance
    law with that alpha; F_lim = 25 N, K_GP = 0.004, K_GI = 0.5 so alpha leaves 1 above 25 N."""
    params = {"f_lim": 25.0, "k_gp": 0.004, "k_gi": 0.5, "k_ini": 0.1}
    ctrl = _controller("paper", **params)
    law = AlphaLaw(AlphaParams(**params), T)
    alphas = [law.step(f) for *_, f, _ in SAMPLES]
    assert alphas[0] == 1.0 and alphas[2] == pytest.approx(1.0 - (0.1 + 0.004 * 65.0 + 0.5 * T * (5.0 + 65.0)))
    f1s = [v_ref + (1.0 - a) * v_b - v_t for (_, v_b, v_t, _, v_ref), a in zip(SAMPLES, alphas, strict=True)]
    for (t, v_b, v_t, f, v_ref), a, f_m in zip(SAMPLES, alphas, _impedance(f1s), strict=True):
        out = ctrl.step(RobotState(t, 0.6, v_b, 0.0, v_t, f), ToeReference(t, 0.0, v_ref))
        assert out.alpha == pytest.approx(a, rel=1e-12)
        assert out.f_motor == pytest.approx(f_m, rel=1e-12, abs=1e-12)


def test_force_limit_mode_uses_the_alpha_group_f_lim():
    """mode force_limit with alpha.f_lim = 80 N: the limit phase's reference flow is
    beta v_t + k_f (F - 80) + k_i T sum (F - 80), alpha = 1; hand computation of two samples."""
    ctrl = _controller("force_limit", f_lim=80.0)
    s1 = RobotState(0.0, 0.6, -1.0, 0.0, -1.2, 50.0)
    s2 = RobotState(0.001, 0.6, -0.9, -0.001, -0.4, 100.0)
    out1 = ctrl.step(s1, ToeReference(0.0, 0.0, 0.0))
    out2 = ctrl.step(s2, ToeReference(0.001, 0.0, 0.0))
    assert ctrl.last_state.phase == LIMIT and out1.alpha == out2.alpha == 1.0
    i1 = T * (50.0 - 80.0)
    i2 = i1 + T * (100.0 - 80.0)
    f_ref1 = 0.5 * -1.2 + 0.02 * (50.0 - 80.0) + 3.0 * i1
    f_ref2 = 0.5 * -0.4 + 0.02 * (100.0 - 80.0) + 3.0 * i2
    assert ctrl.last_state.f_ref == pytest.approx(f_ref2, rel=1e-12)
    f1 = [f_ref1 - s1.v_t, f_ref2 - s2.v_t]  # alpha = 1: f1 = f_ref - v_t
    assert [out1.f_motor, out2.f_motor] == pytest.approx(_impedance(f1), rel=1e-12)
    assert (out1.t, out2.t) == (0.0, 0.001)


def test_rebase_only_when_leaving_a_landing_for_flight():
    """The impedance integral is restarted at z_ref - z_t only on the transition limit/hold -> flight:
    not while flying, not on touchdown, not while holding (the backward-Euler sum runs on there)."""
    ctrl = _controller("force_limit")
    ref_air = ToeReference(0.0, 0.05, 0.3)
    ctrl.step(RobotState(0.0, 0.6, -1.0, 0.02, -1.0, 0.0), ref_air)  # flight
    assert ctrl.last_state.phase == FLIGHT
    assert ctrl.impedance.integral == pytest.approx(T * (0.3 - -1.0))  # no rebase in flight
    before = ctrl.impedance.integral
    ctrl.step(RobotState(0.001, 0.6, -1.0, 0.0, -1.0, 70.0), ToeReference(0.001, 0.0, 0.0))  # touchdown
    assert ctrl.last_state.phase == LIMIT
    f1 = ctrl.last_state.f_ref - -1.0
    assert ctrl.impedance.integral == pytest.approx(before + T * f1)
    ctrl.step(RobotState(0.002, 0.6, 0.0, 0.0, 0.0, 60.0), ToeReference(0.002, 0.0, 0.0))  # hold
    assert ctrl.last_state.phase == HOLD
    held = ctrl.impedance.integral
    ctrl.step(RobotState(0.003, 0.6, 0.0, 0.0, 0.0, 60.0), ToeReference(0.003, 0.0, 0.0))  # still hold
    assert ctrl.impedance.integral == pytest.approx(held)  # f1 = 0 + 0 - 0
    ctrl.step(RobotState(0.004, 0.6, 0.1, 0.001, 0.2, 10.0), ToeReference(0.004, 0.004, 0.6))  # lift-off
    assert ctrl.last_state.phase == FLIGHT
    assert ctrl.impedance.integral == pytest.approx((0.004 - 0.001) + T * (0.6 - 0.2), abs=1e-15)


def test_update_swaps_the_alpha_law_parameters():
    """update(alpha=...) reaches Eq. 25 at run time: with F_lim lowered to 10 N a 30 N sample lowers alpha."""
    ctrl = _controller("paper", f_lim=60.0, k_gp=0.01)
    assert ctrl.step(RobotState(0.0, 0.6, 0.0, 0.0, 0.0, 30.0), ToeReference(0.0, 0.0, 0.0)).alpha == 1.0
    ctrl.update(alpha=AlphaParams(f_lim=10.0, k_gp=0.01))
    out = ctrl.step(RobotState(0.001, 0.6, 0.0, 0.0, 0.0, 30.0), ToeReference(0.001, 0.0, 0.0))
    assert out.alpha == pytest.approx(1.0 - (0.01 * 20.0 + 0.0002 * T * 20.0), rel=1e-12)
    assert ctrl.alpha_law.params.f_lim == 10.0 and ctrl.config.alpha.f_lim == 10.0


def test_reset_clears_the_alpha_integral():
    """After reset() the Eq. 25 integral starts from 0: the first sample above F_lim gives T e again."""
    law = AlphaLaw(AlphaParams(f_lim=60.0, k_gp=0.0, k_gi=1.0, integrator="hold"), T)
    first = law.step(100.0)
    law.step(100.0)
    law.reset()
    assert law.integral == 0.0
    assert law.step(100.0) == first == pytest.approx(1.0 - T * 40.0)


def test_alpha_switch_is_on_at_f_lim_and_clamp_keeps_alpha_at_most_one():
    """swi(F, F_lim) = 1 for F >= F_lim (Eq. 25): at F = F_lim with K_ini = 0.2 alpha = 0.8; a negative
    bracket (continuous integral of a long stretch below F_lim) is clamped to alpha = 1, unclamped above."""
    assert AlphaLaw(AlphaParams(f_lim=60.0, k_ini=0.2), T).step(60.0) == pytest.approx(0.8)
    for clamp, expect_above_one in ((True, False), (False, True)):
        law = AlphaLaw(AlphaParams(f_lim=60.0, k_gp=0.0, k_gi=1.0, integrator="continuous", clamp=clamp), T)
        for _ in range(1000):
            law.step(0.0)  # integral -> 1000 T (-60) = -60 N s
        a = law.step(60.0)
        assert (a > 1.0) == expect_above_one
        assert a == (1.0 if clamp else pytest.approx(1.0 + 60.0, rel=1e-9))


@pytest.mark.parametrize("freq", [1.0, 2.0])
def test_hop_reference_over_many_periods_and_frequencies(freq):
    """Eq. 26-27 at frequency f, phase 2 pi f t + pi, at times of several later periods (including the
    half-period switch instants and t well past 1 s): y = 2A sin(.) swi, y' = 4 pi A f cos(.) swi."""
    ref = ReferenceParams(amplitude=0.15, frequency_hz=freq)
    for t in (0.0, 0.05, 0.2, 0.3, 0.45, 0.6, 0.75, 1.3, 2.1, 3.7, 5.05):
        r = hop_reference(t, ref)
        ph = 2 * math.pi * freq * t + math.pi
        s = math.sin(ph)
        on = s >= -1e-9
        assert r.t == t
        assert r.z == pytest.approx(0.3 * s if on and s > 0 else 0.0, abs=1e-9)
        assert r.v == pytest.approx(0.3 * 2 * math.pi * freq * math.cos(ph) if on else 0.0, abs=1e-7)
    # half period: the switch is on, y = 0 (sin rounds just below zero), y' = +4 pi A f (lift-off)
    half = hop_reference(0.5 / freq, ref)
    assert half.z == 0.0 and half.v == pytest.approx(0.3 * 2 * math.pi * freq)


def test_drop_reference_at_the_touchdown_instant_and_the_scenario_dispatch():
    """Drop: z = h - g t^2 / 2, z' = -g t before sqrt(2h/g), (0, 0) from it on; toe_reference picks
    the drop for scenario 'drop' and Eq. 26 otherwise, with the sample's time."""
    sc = ScenarioParams(name="drop", drop_height=0.2, g=9.81)
    t_td = math.sqrt(2 * 0.2 / 9.81)
    assert drop_reference(t_td, sc) == ToeReference(t_td, 0.0, 0.0)
    before = drop_reference(0.999 * t_td, sc)
    assert before.t == 0.999 * t_td and before.v == pytest.approx(-9.81 * 0.999 * t_td)
    ref = ReferenceParams(amplitude=0.2)
    assert toe_reference(0.1, sc, ref) == drop_reference(0.1, sc)
    hop = ScenarioParams(name="hop", drop_height=0.2, g=9.81)
    assert toe_reference(0.1, hop, ref) == hop_reference(0.1, ref)
    assert drop_reference(0.3, ScenarioParams(name="drop", drop_height=0.2, g=0.0)) == ToeReference(0.3, 0.2, -0.0)


def test_hop_reference_switch_instants_stay_exact_in_long_runs():
    """At t = 1e5 s (10^5 periods) the phase is reduced modulo one period first, so t is still a
    touchdown instant: swi = 1, y = 0, y' = -4 pi A f (sin(2 pi 1e5 + pi) would round to ~1e-11)."""
    ref = ReferenceParams(amplitude=0.2)
    for k in (100000, 100001, 123457, 99999, 250001):
        r = hop_reference(float(k), ref)
        assert r.z == pytest.approx(0.0, abs=1e-12) and r.v == pytest.approx(-4 * math.pi * 0.2, rel=1e-12), k
    assert hop_reference(100000.25, ref).z == 0.0 and hop_reference(100000.75, ref).z == pytest.approx(0.4)


def test_drop_reference_lands_under_weak_gravity():
    """g = 0.5 m/s^2: the reference still lands at sqrt(2 h / g) and then rests on the ground."""
    sc = ScenarioParams(name="drop", drop_height=0.1, g=0.5)
    t_td = math.sqrt(2 * 0.1 / 0.5)
    assert drop_reference(0.99 * t_td, sc).z > 0.0
    assert drop_reference(1.01 * t_td, sc) == ToeReference(1.01 * t_td, 0.0, 0.0)
