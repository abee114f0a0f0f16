"""Eq. 24 against the frequency response of the implemented discrete closed loop.

The closed loop is the shipped code: :class:`ImpedanceLaw` at 1 kHz (alpha held, f_ref = 0) driving two
free :class:`PointMass` objects (no stops, no gravity) with its zero-order-held motor force; a
sinusoidal ground force F sin(w t) acts on the toe (held piecewise constant over 1/10 of a period
sample, midpoint values). After the transient, the sampled toe velocity is fitted with
a sin(w t) + b cos(w t) + c; Y = a + j b is compared with Y_rob(j w; alpha) of Eq. 24.

Tolerance: the sampled loop lags the continuous C(s) by about w T (ZOH plus backward differences),
1.8 degrees at 10 Hz, and changes |Y| by under 1 % up to 10 Hz (measured). The test uses 0.5-10 Hz
(at most 1 % of the 1 kHz rate) with 1.5 % on |Y| and 3 degrees on the phase. Y_rob for alpha = 1 and
0.5 differ by a factor 1.8 to 230 over that band, so a wrong alpha path fails.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hopper_controller.admittance import y_rob
from hopper_controller.impedance import ImpedanceLaw
from hopper_controller.params import ImpedanceParams
from hopper_sim.physics.dynamics import PointMass
from hopper_sim.physics.params import RobotParams

T = 1e-3
FORCE_SLICES = 10
IMP = ImpedanceParams()
ROBOT = RobotParams()


def measured_admittance(freq: float, alpha: float) -> complex:
    """Toe velocity per unit ground force of the implemented loop at ``freq`` Hz (least-squares fit)."""
    w = 2.0 * math.pi * freq
    law = ImpedanceLaw(IMP, T)
    toe = PointMass(ROBOT.m_t, [], 0.0, 0.0)
    body = PointMass(ROBOT.m_b, [], 1.0, 0.0)
    per_cycle = int(round(1.0 / (freq * T)))
    settle = max(int(round(1.0 / T)), 3 * per_cycle)
    n = settle + 4 * per_cycle
    h = T / FORCE_SLICES
    t_s, v_s = [], []
    for k in range(n):
        t = k * T
        if k >= settle:
            t_s.append(t)
            v_s.append(toe.v)
        f_m = law.step(0.0, body.v, toe.v, alpha)
        body.advance(-f_m, T)
        for j in range(FORCE_SLICES):
            toe.advance(f_m + math.sin(w * (t + (j + 0.5) * h)), h)
    ts, vs = np.array(t_s), np.array(v_s)
    basis = np.column_stack([np.sin(w * ts), np.cos(w * ts), np.ones_like(ts)])
    (a, b, _), *_ = np.linalg.lstsq(basis, vs, rcond=None)
    return complex(a, b)


@pytest.mark.parametrize("alpha", [1.0, 0.5])
@pytest.mark.parametrize("freq", [0.5, 2.0, 5.0, 10.0])
def test_discrete_closed_loop_matches_eq_24(alpha, freq):
    measured = measured_admittance(freq, alpha)
    expected = complex(y_rob(1j * 2.0 * math.pi * freq, alpha, ROBOT.m_b, ROBOT.m_t, IMP))
    assert abs(measured) == pytest.approx(abs(expected), rel=0.015)
    phase_err = math.degrees(np.angle(measured / expected))
    assert abs(phase_err) < 3.0


def test_alpha_changes_the_admittance():
    """Sanity of the comparison: Eq. 24 for alpha 1 and 0.5 is far apart where the test looks."""
    for freq in (0.5, 2.0, 5.0, 10.0):
        s = 1j * 2.0 * math.pi * freq
        ratio = abs(y_rob(s, 0.5, ROBOT.m_b, ROBOT.m_t, IMP)) / abs(y_rob(s, 1.0, ROBOT.m_b, ROBOT.m_t, IMP))
        assert ratio > 1.5
