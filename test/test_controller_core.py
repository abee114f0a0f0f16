"""Controller core: alpha modulation (Eq. 25), impedance law (Eq. 15-19) and reference (Eq. 26-27)."""

from __future__ import annotations

import itertools
import math

import pytest

from hopper_controller.alpha import AlphaLaw
from hopper_controller.impedance import ImpedanceLaw
from hopper_controller.params import AlphaParams, ImpedanceParams, ReferenceParams
from hopper_controller.reference import drop_reference, hop_reference
from hopper_msgs.params import ScenarioParams

T = 1e-3


def _alpha(**kw) -> AlphaLaw:
    return AlphaLaw(AlphaParams(**kw), T)


@pytest.mark.parametrize("integrator", ["reset", "hold", "continuous"])
def test_alpha_is_one_below_the_force_limit(integrator):
    law = _alpha(integrator=integrator, k_ini=0.3)
    assert all(law.step(f) == 1.0 for f in (0.0, -20.0, 10.0, 59.999))


def test_alpha_decreases_while_force_exceeds_the_limit_as_eq_25():
    """Constant F > F_lim: alpha_k = 1 - (K_ini + K_GP e + K_GI k T e), strictly decreasing."""
    p = AlphaParams(f_lim=60.0, k_ini=0.05, k_gp=0.004, k_gi=0.2)
    law = AlphaLaw(p, T)
    f = 100.0
    e = f - p.f_lim
    values = [law.step(f) for _ in range(20)]
    for k, a in enumerate(values, 1):
        assert a == pytest.approx(1.0 - (p.k_ini + p.k_gp * e + p.k_gi * k * T * e), rel=1e-12)
    assert all(b < a for a, b in itertools.pairwise(values))


def test_alpha_is_clamped_to_zero_and_one():
    assert _alpha(k_gp=1.0).step(1000.0) == 0.0
    unclamped = _alpha(k_gp=1.0, clamp=False).step(1000.0)
    assert unclamped == pytest.approx(1.0 - 1.0 * 940.0 - 0.0002 * T * 940.0)
    assert _alpha(k_ini=0.0, k_gp=0.0, k_gi=0.0).step(80.0) == 1.0


def test_integrator_reset_hold_and_continuous():
    """After F drops below F_lim: 'reset' restarts the integral, 'hold' keeps it, 'continuous' integrates e < 0."""
    p = dict(f_lim=60.0, k_gp=0.0, k_gi=1.0)
    above, below = 100.0, 20.0
    out = {}
    for mode in ("reset", "hold", "continuous"):
        law = _alpha(integrator=mode, **p)
        for _ in range(10):
            law.step(above)
        for _ in range(5):
            law.step(below)
        out[mode] = (law.integral, law.step(above))
    e_up, e_down = above - 60.0, below - 60.0
    assert out["reset"] == pytest.approx((0.0, 1.0 - T * e_up))
    assert out["hold"] == pytest.approx((10 * T * e_up, 1.0 - 11 * T * e_up))
    cont = 10 * T * e_up + 5 * T * e_down
    assert out["continuous"] == pytest.approx((cont, 1.0 - (cont + T * e_up)))


def test_impedance_discretization_against_a_hand_computation():
    """F_k = mu_H (M_c (f1_k - f1_{k-1}) / T + R_c f1_k + K_c T sum_{j<=k} f1_j), f1_{-1} = f1_0."""
    p = ImpedanceParams(mu_h=2.0, r_c=50.0, m_c=0.01, k_c=300.0)
    law = ImpedanceLaw(p, T)
    samples = [(0.5, 0.1, -0.2, 1.0), (0.4, 0.3, 0.0, 0.5), (0.0, -0.2, 0.6, 0.5), (-0.3, 0.0, 0.1, 0.0)]
    integral, last = 0.0, None
    for v_ref, v_b, v_t, alpha in samples:
        f1 = v_ref + (1.0 - alpha) * v_b - v_t
        integral += T * f1
        deriv = 0.0 if last is None else (f1 - last) / T
        last = f1
        expected = p.mu_h * (p.m_c * deriv + p.r_c * f1 + p.k_c * integral)
        assert law.step(v_ref, v_b, v_t, alpha) == pytest.approx(expected, rel=1e-12)
    law.reset()
    assert law.step(0.0, 0.0, 1.0, 1.0) == pytest.approx(p.mu_h * (-p.r_c - p.k_c * T))


def test_hop_reference_is_eq_26_27():
    ref = ReferenceParams(amplitude=0.2, frequency_hz=1.0)
    for t in (0.0, 0.1, 0.25, 0.4, 0.6, 0.9, 3.3):
        r = hop_reference(t, ref)
        s = math.sin(2 * math.pi * t + math.pi)
        on = s >= -1e-12
        assert r.z == pytest.approx(2 * 0.2 * max(s, 0.0) if on else 0.0, abs=1e-12)
        assert r.v == pytest.approx(4 * 0.2 * math.pi * math.cos(2 * math.pi * t + math.pi) if on else 0.0, abs=1e-9)
    assert hop_reference(0.0, ref).v == pytest.approx(-4 * math.pi * 0.2)  # touchdown speed 2.5 m/s


def test_drop_reference_falls_then_rests():
    sc = ScenarioParams(name="drop", drop_height=0.1, g=9.81)
    t_touch = math.sqrt(2 * 0.1 / 9.81)
    assert drop_reference(0.5 * t_touch, sc).z == pytest.approx(0.1 - 0.5 * 9.81 * (0.5 * t_touch) ** 2)
    assert drop_reference(1.01 * t_touch, sc).z == 0.0
    assert drop_reference(1.01 * t_touch, sc).v == 0.0
