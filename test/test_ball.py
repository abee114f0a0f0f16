"""Ball on the spring-damper ground (Section 3, Eq. 1-10) against closed forms.

Two closed forms are used, and each test says which:

* gravity kept in contact (``hopper_sim.physics.ball.contact_closed_form``): the exact solution of
  m y'' + b y' + k y = -m g from y = 0, y' = -v_in; the simulation must match it tightly;
* no gravity: e = exp(-zeta pi / sqrt(1 - zeta^2)), contact duration pi / omega_d, which the ball with
  gravity matches only to the size of the static deflection m g / k against the indentation
  v_in / omega_n (0.03 % on e, 0.15 % on the duration here): checked at 0.5 %.
"""

from __future__ import annotations

import math

import pytest

from hopper_sim.physics.ball import bounces, contact_closed_form, simulate_ball
from hopper_sim.physics.dynamics import PointMass, Stop
from hopper_sim.physics.params import BallParams

G = 9.81
BALL = BallParams()  # m = 1 kg, k = 1e6 N/m, b = 60 N s/m, h = 1 m (Section 3)


@pytest.fixture(scope="module")
def run_fine():
    return simulate_ball(BALL, G, 2.0, dt=1e-5)


@pytest.fixture(scope="module")
def bounce_list(run_fine):
    out = bounces(run_fine)
    assert len(out) >= 2
    return out


def _entry_speeds(bs):
    """Touchdown speed of each bounce: sqrt(2 g h) of the apex before it (free flight is exact)."""
    heights = [BALL.h] + [b.apex_m for b in bs]
    return [math.sqrt(2.0 * G * h) for h in heights[:-1]], heights


def test_restitution_and_height_ratio_match_closed_form_with_gravity(bounce_list):
    """Exit speed over entry speed (from the apex heights) vs the gravity-kept closed form, 1e-6."""
    speeds, heights = _entry_speeds(bounce_list)
    for i, (v_in, b) in enumerate(zip(speeds, bounce_list, strict=True)):
        cf = contact_closed_form(BALL, G, v_in)
        e_sim = math.sqrt(b.apex_m / heights[i])
        assert e_sim == pytest.approx(cf.restitution, rel=1e-6)
        assert b.apex_m / heights[i] == pytest.approx(cf.restitution**2, rel=1e-6)  # bounce-height ratio


def test_contact_duration_and_first_peak_force_match_closed_form_with_gravity(bounce_list):
    """Duration (zero crossings of y) and peak force vs the gravity-kept closed form, 0.1 % (spec: 1 %)."""
    speeds, _ = _entry_speeds(bounce_list)
    for v_in, b in zip(speeds, bounce_list, strict=True):
        cf = contact_closed_form(BALL, G, v_in)
        assert b.contact_s == pytest.approx(cf.duration, rel=1e-3)
        assert b.peak_force_n == pytest.approx(cf.peak_force, rel=1e-3)


def test_no_gravity_formulas_hold_for_the_ball_at_half_a_percent(bounce_list):
    """e = exp(-zeta pi / sqrt(1 - zeta^2)) and pi / omega_d (no-gravity closed form), 0.5 %."""
    zeta = BALL.b / (2.0 * math.sqrt(BALL.k * BALL.m))
    omega_d = math.sqrt(BALL.k / BALL.m) * math.sqrt(1.0 - zeta * zeta)
    e0 = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
    first = bounce_list[0]
    assert math.sqrt(first.apex_m / BALL.h) == pytest.approx(e0, rel=5e-3)
    assert first.contact_s == pytest.approx(math.pi / omega_d, rel=5e-3)


def test_contact_without_gravity_is_exact():
    """Without gravity the exact integrator reproduces the no-gravity closed form to 1e-9."""
    v_in = 4.0
    mass = PointMass(BALL.m, [Stop(0.0, +1, BALL.k, BALL.b)], 0.0, -v_in)
    zeta = BALL.b / (2.0 * math.sqrt(BALL.k * BALL.m))
    omega_d = math.sqrt(BALL.k / BALL.m) * math.sqrt(1.0 - zeta * zeta)
    t, dt = 0.0, 1e-5
    while mass.mode() == 0 or t == 0.0:
        mass.advance(0.0, dt)
        t += dt
    # The ball left the ground inside the last step: step back to the lift-off with the free flight.
    t_out = t - mass.z / mass.v
    assert mass.v / v_in == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta)), rel=1e-9)
    assert t_out == pytest.approx(math.pi / omega_d, rel=1e-9)


def test_halving_the_step_changes_peaks_and_heights_by_less_than_0_1_percent():
    """The ball's only step parameter is the output step dt (steps are exact): halve it."""
    coarse = bounces(simulate_ball(BALL, G, 2.0, dt=1e-4))
    fine = bounces(simulate_ball(BALL, G, 2.0, dt=5e-5))
    assert len(coarse) == len(fine) >= 2
    for a, b in zip(coarse, fine, strict=True):
        assert a.peak_force_n == pytest.approx(b.peak_force_n, rel=1e-3)
        assert a.apex_m == pytest.approx(b.apex_m, rel=1e-3)


def test_free_fall_of_the_ball_is_the_parabola(run_fine):
    """Before touchdown y = h - g t^2 / 2 and V = -g t (Eq. 9), up to the rounding of 4.5e4 exact steps."""
    t_touch = math.sqrt(2.0 * BALL.h / G)
    before = run_fine.t < 0.99 * t_touch
    assert before.sum() > 1000
    t = run_fine.t[before]
    assert max(abs(run_fine.y[before] - (BALL.h - 0.5 * G * t * t))) < 1e-10
    assert max(abs(run_fine.v[before] + G * t)) < 1e-10
    assert max(abs(run_fine.f[before])) == 0.0
