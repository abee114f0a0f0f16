"""Ball bouncing on a spring-damper ground, Section 3 (Eq. 1-10), and its closed-form answers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import UNILATERAL, PointMass, Stop
from .params import BallParams


@dataclass(frozen=True)
class BallRun:
    """Time series of a ball simulation: height y_B (m), velocity V_B (m/s), ground force F (N)."""

    t: np.ndarray
    y: np.ndarray
    v: np.ndarray
    f: np.ndarray
    f_peak: np.ndarray
    """Largest |F| within each sample interval (catches the touchdown jump b*|V_B|)."""


def simulate_ball(ball: BallParams, g: float, duration: float, dt: float = 1e-4) -> BallRun:
    """Drop the ball from ``ball.h`` at rest; Eq. 5 with the ground force of Eq. 6-8 (form of Eq. 10).

    The ground is a Kelvin-Voigt spring-damper on the ball's indentation y_r = y_B (ground at rest),
    switched on for y_r <= 0 (Eq. 7-8). Steps are exact (:mod:`hopper_sim.physics.dynamics`); ``dt`` only sets
    the output sampling.
    """
    mass = PointMass(ball.m, [Stop(0.0, +1, ball.k, ball.b, ball.contact_law == UNILATERAL)], ball.h, 0.0)
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    y, v, f, fp = (np.empty(n) for _ in range(4))
    weight = -ball.m * g
    for i in range(n):
        y[i], v[i] = mass.z, mass.v
        f[i] = mass.stop_force(0)
        fp[i] = mass.advance(weight, dt) if i + 1 < n else abs(f[i])
    return BallRun(t, y, v, f, fp)


@dataclass(frozen=True)
class Bounce:
    """One ground contact: duration (s), peak force (N) and the height of the following apex (m)."""

    contact_s: float
    peak_force_n: float
    apex_m: float


def bounces(run: BallRun) -> list[Bounce]:
    """Split a ball run into contacts; a bounce whose apex lies beyond the run is dropped."""
    contact = run.y <= 0.0
    edges = np.flatnonzero(np.diff(contact.astype(np.int8)))
    starts = [i + 1 for i in edges if contact[i + 1]]
    ends = [i + 1 for i in edges if not contact[i + 1]]
    out = []
    for s in starts:
        e = next((e for e in ends if e > s), None)
        if e is None:
            break
        nxt = next((x for x in starts if x > e), None)
        flight = slice(e, nxt if nxt is not None else len(run.y))
        fly_y = run.y[flight]
        if nxt is None and np.argmax(fly_y) >= len(fly_y) - 1:
            break
        # Contact duration from the interpolated zero crossings of y.
        t_in = _crossing(run, s - 1)
        t_out = _crossing(run, e - 1)
        out.append(Bounce(t_out - t_in, float(run.f_peak[s - 1 : e].max()), float(fly_y.max())))
    return out


def _crossing(run: BallRun, i: int) -> float:
    y0, y1 = run.y[i], run.y[i + 1]
    return float(run.t[i] + (run.t[i + 1] - run.t[i]) * y0 / (y0 - y1))


@dataclass(frozen=True)
class ContactClosedForm:
    """Closed-form answers for one contact of Eq. 10 entered at speed ``v_in`` (m/s, > 0)."""

    zeta: float
    omega_d: float
    restitution: float
    duration: float
    peak_force: float


def contact_closed_form(ball: BallParams, g: float, v_in: float) -> ContactClosedForm:
    """Solve m y'' + b y' + k y = -m g, y(0)=0, y'(0)=-v_in, in closed form (gravity kept).

    y(t) = -mg/k + e^{-zeta w t} (A cos wd t + B sin wd t). The contact ends at the first root of
    y(t) = 0 after t = 0 (paper law: the damper may pull); the exit speed over ``v_in`` is the exact
    coefficient of restitution. Without gravity it reduces to e = exp(-zeta pi / sqrt(1 - zeta^2)) and
    duration pi / wd. The peak force max(-k y - b y') is found on a fine grid of the closed form.
    """
    from scipy.optimize import brentq

    m, k, b = ball.m, ball.k, ball.b
    wn = math.sqrt(k / m)
    zeta = b / (2.0 * math.sqrt(k * m))
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    y_eq = -m * g / k
    amp_a = -y_eq
    amp_b = (-v_in + zeta * wn * amp_a) / wd

    def y(t: float) -> float:
        return y_eq + math.exp(-zeta * wn * t) * (amp_a * math.cos(wd * t) + amp_b * math.sin(wd * t))

    def ydot(t: float) -> float:
        e = math.exp(-zeta * wn * t)
        c, s = math.cos(wd * t), math.sin(wd * t)
        return e * ((-zeta * wn * amp_a + wd * amp_b) * c + (-zeta * wn * amp_b - wd * amp_a) * s)

    half = math.pi / wd
    t_end = brentq(y, 0.5 * half, 1.5 * half, xtol=1e-15)
    grid = np.linspace(0.0, t_end, 20001)
    forces = [-k * y(t) - b * ydot(t) for t in grid]
    return ContactClosedForm(zeta, wd, ydot(t_end) / v_in, t_end, float(max(forces)))
