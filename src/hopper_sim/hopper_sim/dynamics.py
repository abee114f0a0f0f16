"""Exact piecewise-linear dynamics of a point mass against spring-damper stops (ROS-free).

Every contact of the paper, ball-ground (Eq. 5-10), toe-ground and the three limiters (Eq. 11-12),
is a linear spring-damper that acts only while it is indented (the ``swi`` switch of Eq. 7-8). With
the external force held constant over a step (gravity plus the zero-order-held motor force), each
mass is then a linear system in every contact mode, and its motion has a closed form:

* free:    m z'' = f                          (a parabola, Eq. 9)
* contact: m z'' = f - K (z - p) - R z'       (a damped oscillator about z = p + f/K, Eq. 10)

:meth:`PointMass.advance` steps with these closed forms and locates every mode switch (touchdown,
lift-off, and for the unilateral law the instant the force would turn negative) by bisection on the
closed form, so the only approximation is the 1e-12 s event tolerance: the result does not depend on
the step size (the tests show it), and stiff contacts such as the ball's k = 1e6 N/m need no tiny steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

PAPER = "paper"
"""Contact law of the paper: force K*delta + R*delta' while indented; the damper may pull."""
UNILATERAL = "unilateral"
"""Contact law that never pulls: force max(0, K*delta + R*delta')."""

EVENT_TOL = 1e-12


@dataclass(frozen=True)
class Stop:
    """A spring-damper stop at height ``p``: a floor (``side=+1``, acts while z <= p) or a ceiling (-1)."""

    p: float
    side: int
    k: float
    r: float
    unilateral: bool = False

    def force(self, z: float, v: float) -> float:
        """Force of the stop on the mass (N, + up); zero when not indented."""
        delta = self.side * (self.p - z)
        if delta < 0.0:
            return 0.0
        f = self.k * (self.p - z) - self.r * v
        if self.unilateral and self.side * f < 0.0:
            return 0.0
        return f


def oscillator_transition(k: float, r: float, m: float, tau: float) -> tuple[float, float, float, float]:
    """State transition e^{A tau} of x'' = -(k/m) x - (r/m) x' as (a11, a12, a21, a22).

    With a = r/(2m), w0^2 = k/m and A = -a I + N, N^2 = (a^2 - w0^2) I, the matrix exponential is
    e^{-a tau} (C I + S N) with C = cos(wd tau), S = sin(wd tau)/wd (under-damped; cosh/sinh above).
    """
    a = r / (2.0 * m)
    w0sq = k / m
    disc = a * a - w0sq
    if disc < 0.0:
        wd = math.sqrt(-disc)
        c, s = math.cos(wd * tau), math.sin(wd * tau) / wd
    elif disc > 0.0:
        q = math.sqrt(disc)
        c, s = math.cosh(q * tau), math.sinh(q * tau) / q
    else:
        c, s = 1.0, tau
    e = math.exp(-a * tau)
    return e * (c + a * s), e * s, -e * w0sq * s, e * (c - a * s)


class PointMass:
    """One vertical mass (body, toe or ball) with its stops, advanced exactly between mode switches."""

    def __init__(self, m: float, stops: list[Stop], z: float, v: float):
        """``stops[0]`` is the watched stop whose peak force :meth:`advance` reports."""
        self.m = m
        self.stops = stops
        self.z = z
        self.v = v
        self._cache: dict[tuple[int, float], tuple[float, float, float, float]] = {}

    def mode(self) -> int:
        """Index of the stop in contact (-1 if free), from the current state."""
        z, v = self.z, self.v
        for i, s in enumerate(self.stops):
            if s.side * (s.p - z) < 0.0:
                continue
            if s.unilateral and s.side * (s.k * (s.p - z) - s.r * v) < 0.0:
                continue  # the unilateral law would pull: the mass moves freely
            return i
        return -1

    def _transition(self, mode: int, tau: float) -> tuple[float, float, float, float]:
        key = (mode, tau)
        phi = self._cache.get(key)
        if phi is None:
            s = self.stops[mode]
            phi = oscillator_transition(s.k, s.r, self.m, tau)
            if len(self._cache) < 64:
                self._cache[key] = phi
        return phi

    def _propagate(self, mode: int, f: float, tau: float) -> tuple[float, float]:
        """State after ``tau`` seconds in ``mode`` under constant external force ``f`` (closed form)."""
        if mode < 0:
            acc = f / self.m
            return self.z + self.v * tau + 0.5 * acc * tau * tau, self.v + acc * tau
        s = self.stops[mode]
        z_eq = s.p + f / s.k
        a11, a12, a21, a22 = self._transition(mode, tau)
        x = self.z - z_eq
        return z_eq + a11 * x + a12 * self.v, a21 * x + a22 * self.v

    def advance(self, f: float, dt: float) -> float:
        """Advance by ``dt`` under constant external force ``f``; return the peak |force| of ``stops[0]``.

        The force is sampled at the end of the step and just after every mode switch (where the
        damper's jump R*|v| occurs), so impact peaks at touchdown are never missed.
        """
        mode = self.mode()
        left = dt
        peak = 0.0
        for _ in range(16):
            z, v = self._propagate(mode, f, left)
            old_z, old_v = self.z, self.v
            self.z, self.v = z, v
            new_mode = self.mode()
            if new_mode == mode:
                return max(peak, self.watched_force_abs())
            self.z, self.v = old_z, old_v
            t_switch = self._locate_switch(mode, f, left)
            self.z, self.v = self._propagate(mode, f, t_switch)
            left -= t_switch
            mode = self.mode()
            peak = max(peak, self.watched_force_abs())
            if left <= 0.0:
                return peak
        # Chattering at a stop (many switches in one step): finish in the last mode.
        self.z, self.v = self._propagate(mode, f, left)
        return max(peak, self.watched_force_abs())

    def _locate_switch(self, mode: int, f: float, span: float) -> float:
        """Smallest time in (0, span] after which the mode differs from ``mode`` (bisection)."""
        z0, v0 = self.z, self.v
        lo, hi = 0.0, span
        while hi - lo > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            self.z, self.v = self._propagate(mode, f, mid)
            if self.mode() == mode:
                lo = mid
            else:
                hi = mid
            self.z, self.v = z0, v0
        return hi

    def stop_force(self, index: int) -> float:
        return self.stops[index].force(self.z, self.v)

    def watched_force_abs(self) -> float:
        return abs(self.stops[0].force(self.z, self.v)) if self.stops else 0.0

    def energy(self, g: float) -> float:
        """Kinetic plus gravitational energy plus the energy stored in indented springs (J)."""
        e = 0.5 * self.m * self.v * self.v + self.m * g * self.z
        for s in self.stops:
            delta = s.side * (s.p - self.z)
            if delta > 0.0:
                e += 0.5 * s.k * delta * delta
        return e
