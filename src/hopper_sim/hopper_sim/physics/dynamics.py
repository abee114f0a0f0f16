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
:meth:`PointMass.advance_period` takes the sub-steps of one control period at once with fast paths
whose arithmetic is that of :meth:`PointMass.advance`, so results are bit-identical (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

PAPER = "paper"
"""Contact law of the paper: force K*delta + R*delta' while indented; the damper may pull."""
UNILATERAL = "unilateral"
"""Contact law that never pulls: force max(0, K*delta + R*delta')."""

EVENT_TOL = 1e-12
FREE_MARGIN = 1e-9
"""Clearance (m) from every stop under which :meth:`PointMass.advance_period` skips the per-step mode
checks; far above the rounding of the parabola, so the shortcut never hides a contact."""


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


def _force_abs(stop: tuple[int, float, int, float, float, bool], z: float, v: float) -> float:
    """|Stop.force| from a stop's data tuple (index, p, side, k, r, unilateral), same arithmetic."""
    _, p, side, k, r, uni = stop
    if side * (p - z) < 0.0:
        return 0.0
    f = k * (p - z) - r * v
    if uni and side * f < 0.0:
        return 0.0
    return abs(f)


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
        self._stop_data = tuple((i, s.p, s.side, s.k, s.r, s.unilateral) for i, s in enumerate(stops))
        floors = [s.p for s in stops if s.side > 0]
        ceilings = [s.p for s in stops if s.side < 0]
        self._floor_top = (max(floors) if floors else -math.inf) + FREE_MARGIN
        """Free flight is certain while z stays above every floor ..."""
        self._ceiling_bottom = (min(ceilings) if ceilings else math.inf) - FREE_MARGIN
        """... and below every ceiling (whatever the contact law)."""
        self._phi0_h = math.nan
        self._phi0 = (1.0, 0.0, 0.0, 1.0)

    def mode(self) -> int:
        """Index of the stop in contact (-1 if free), from the current state."""
        return self._mode_of(self.z, self.v)

    def _mode_of(self, z: float, v: float) -> int:
        for i, p, side, k, r, uni in self._stop_data:
            if side * (p - z) < 0.0:
                continue
            if uni and side * (k * (p - z) - r * v) < 0.0:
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

    def advance_period(self, f: float, h: float, n: int) -> tuple[float, int]:
        """``n`` consecutive :meth:`advance` steps of ``h`` under constant ``f``, with the same results.

        Returns the peak |force| of ``stops[0]`` over the steps and a bit mask of the modes seen at the
        step ends (bit ``mode + 1``). Fast paths with the very same arithmetic (bit-identical results):
        a free flight whose parabola stays clear of every stop over the whole span skips the mode
        checks; otherwise :meth:`_stepwise`."""
        z, v = self.z, self.v
        floor_top, ceiling_bottom = self._floor_top, self._ceiling_bottom
        if floor_top < z < ceiling_bottom:  # clear of every stop: free whatever the contact law
            acc = f / self.m
            span = n * h
            if floor_top < z + v * span + 0.5 * acc * span * span < ceiling_bottom and (
                acc == 0.0 or not 0.0 < -v / acc < span or floor_top < z - 0.5 * v * v / acc < ceiling_bottom
            ):  # the whole parabola (ends and vertex) stays clear: no mode check needed
                step = 0.5 * acc * h * h
                dv = acc * h
                for _ in range(n):  # the same arithmetic as n calls of _propagate: bit-identical
                    z, v = z + v * h + step, v + dv
                self.z, self.v = z, v
                return 0.0, 1
        return self._stepwise(f, h, n)

    def _stepwise(self, f: float, h: float, n: int) -> tuple[float, int]:
        """:meth:`advance_period` step by step: a step that keeps its mode is the inline closed form
        (the arithmetic of :meth:`_propagate`), a step with a mode switch is :meth:`advance`."""
        z, v = self.z, self.v
        mode = self._mode_of(z, v)
        peak = 0.0
        seen = 0
        _, p0, side0, k0, r0, uni0 = self._stop_data[0] if self._stop_data else (0, 0.0, 1, 1.0, 0.0, False)
        z_eq0 = p0 + f / k0
        phi0 = self._phi0 if h == self._phi0_h or not self._stop_data else self._cache_phi0(h)
        for _ in range(n):
            if mode == 0:  # on the watched stop (the ground): _mode_of inlined, stop 0 is checked first
                a11, a12, a21, a22 = phi0
                x = z - z_eq0
                z1, v1 = z_eq0 + a11 * x + a12 * v, a21 * x + a22 * v
                if side0 * (p0 - z1) >= 0.0:
                    force = k0 * (p0 - z1) - r0 * v1
                    if not (uni0 and side0 * force < 0.0):
                        z, v = z1, v1
                        force = abs(force)
                        if force > peak:
                            peak = force
                        seen |= 2
                        continue
            elif mode < 0:
                acc = f / self.m
                z1, v1 = z + v * h + 0.5 * acc * h * h, v + acc * h
                if self._mode_of(z1, v1) < 0:
                    z, v = z1, v1
                    seen |= 1
                    continue
            else:
                self.z, self.v = z, v
                z1, v1 = self._propagate(mode, f, h)
                if self._mode_of(z1, v1) == mode:
                    z, v = z1, v1
                    peak = max(peak, _force_abs(self._stop_data[0], z, v))
                    seen |= 1 << (mode + 1)
                    continue
            self.z, self.v = z, v
            peak = max(peak, self.advance(f, h))
            z, v = self.z, self.v
            mode = self._mode_of(z, v)
            seen |= 1 << (mode + 1)
        self.z, self.v = z, v
        return peak, seen

    def _cache_phi0(self, h: float) -> tuple[float, float, float, float]:
        """The transition of stop 0 over ``h``, kept for the next periods (h rarely changes)."""
        self._phi0_h = h
        self._phi0 = self._transition(0, h)
        return self._phi0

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
