"""Exact piecewise-linear point-mass dynamics (hopper_sim.physics.dynamics) against independent computations."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from scipy.linalg import expm

from hopper_sim.physics.dynamics import PointMass, Stop, oscillator_transition


@pytest.mark.parametrize(("k", "r"), [(1e4, 40.0), (1e4, 2000.0), (1e4, 2.0 * math.sqrt(1e4 * 1.3)), (1e6, 60.0)])
def test_oscillator_transition_is_the_matrix_exponential(k, r):
    """Under-, over- and critically damped e^{A tau} vs scipy's expm of [[0, 1], [-k/m, -r/m]]."""
    m, tau = 1.3, 2.5e-4
    a11, a12, a21, a22 = oscillator_transition(k, r, m, tau)
    ref = expm(np.array([[0.0, 1.0], [-k / m, -r / m]]) * tau)
    assert np.allclose([[a11, a12], [a21, a22]], ref, rtol=1e-9, atol=1e-12)


def test_touchdown_is_located_on_the_parabola():
    """A mass falling from 0.1 m: the first contact sample starts at t = sqrt(2 h / g) (event location)."""
    g, h, m, k, r = 9.81, 0.1, 1.0, 1e4, 40.0
    mass = PointMass(m, [Stop(0.0, +1, k, r)], h, 0.0)
    t_touch = math.sqrt(2.0 * h / g)
    dt = 1e-3
    steps = int(t_touch / dt)
    for _ in range(steps):
        mass.advance(-m * g, dt)
    assert mass.mode() == -1
    # Step exactly to the touchdown instant: the state is (0, -g t) of the free parabola.
    mass.advance(-m * g, t_touch - steps * dt)
    assert mass.z == pytest.approx(0.0, abs=1e-12)
    assert mass.v == pytest.approx(-g * t_touch, rel=1e-12)
    # The first contact step reports the damper's jump R |v| as the peak force.
    peak = mass.advance(-m * g, 1e-9)
    assert peak == pytest.approx(r * g * t_touch, rel=1e-4)


def test_unilateral_stop_never_pulls_and_paper_stop_does():
    """A heavily damped lift-off: the paper law's damper pulls (F < 0), the unilateral law never does."""
    forces = {}
    for uni in (False, True):
        mass = PointMass(1.0, [Stop(0.0, +1, 1e4, 150.0, uni)], 0.0, -2.0)
        seen = []
        for _ in range(2000):
            mass.advance(0.0, 5e-5)
            seen.append(mass.stop_force(0))
        forces[uni] = seen
    assert min(forces[False]) < -1.0
    assert min(forces[True]) >= 0.0
    assert max(forces[True]) > 100.0


def test_advance_period_is_bit_identical_to_repeated_advance():
    """The fast path of advance_period gives exactly the states, peaks and modes of n advance calls."""
    rng = random.Random(7)
    for _ in range(300):
        uni = rng.random() < 0.5
        stops = [Stop(0.0, +1, 1e4, 40.0, uni), Stop(1.3, -1, 1e4, 40.0, uni)]
        z, v = rng.uniform(-0.01, 1.31), rng.uniform(-3.0, 3.0)
        f, h, n = rng.uniform(-300.0, 300.0), 2.5e-4, rng.choice((1, 4, 8))
        a, b = PointMass(1.0, stops, z, v), PointMass(1.0, stops, z, v)
        peak_a, modes = a.advance_period(f, h, n)
        peak_b, seen = 0.0, 0
        for _ in range(n):
            peak_b = max(peak_b, b.advance(f, h))
            seen |= 1 << (b.mode() + 1)
        assert (a.z, a.v, peak_a, modes) == (b.z, b.v, peak_b, seen)


def test_result_does_not_depend_on_the_step_size():
    """Exact steps: one contact stepped at 1e-4 s and at 1e-6 s ends in the same state (1e-9)."""
    end = []
    for dt in (1e-4, 1e-6):
        mass = PointMass(1.0, [Stop(0.0, +1, 1e4, 40.0)], 0.05, -1.0)
        for _ in range(int(round(0.2 / dt))):
            mass.advance(-9.81, dt)
        end.append((mass.z, mass.v))
    assert end[0] == pytest.approx(end[1], abs=1e-9)
