"""Batched engine: many runs of the offline closed loop stepped at once as numpy arrays.

:func:`simulate_batch` computes, for a list of configurations, exactly what
:func:`hopper_sim.closed_loop.simulate` computes for each one (the reference core), but steps all of
them together: one numpy operation per line of the controller, the reference and the plant, over an
array with one element per run (the plant's body and toe side by side, 2 elements per run). The
arithmetic is that of the reference core, operation for operation (IEEE +, -, *, / and comparisons are
the same in numpy and Python), so the results are the same to the last bit in practice; a test checks
them to 1e-9 for every controller mode and both contact laws.

What is not vectorized, and why it stays exact:

* a sub-step in which a mass changes contact mode (touchdown, lift-off, a limiter, the unilateral
  law's release) is handed to the reference :meth:`hopper_sim.physics.dynamics.PointMass.advance` for that run
  (event location by bisection); these are a few sub-steps per landing;
* the periodic-hopping reference (Eq. 26-27, sin and cos) is computed with the reference function
  :func:`hopper_controller.reference.hop_reference`, once per distinct reference in the batch;
  the drop reference is plain arithmetic and vectorized;
* the contact transition matrices are computed per run with the reference
  :func:`hopper_sim.physics.dynamics.oscillator_transition` (math.exp, cos, sin).

Runs of one batch must share the number of control samples and ``sim.substeps``
(:func:`batch_key`); everything else (masses, gains, rates, delays, modes, laws) may differ per run.
The scenario must be ``hop`` or ``drop`` (:data:`SCENARIOS`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hopper_controller.reference import hop_reference

from ..closed_loop import RunLog, initial_state
from ..config import RunConfig
from ..physics.dynamics import EVENT_TOL, UNILATERAL, oscillator_transition

SCENARIOS = ("hop", "drop")
"""Scenarios the batched engine covers (the ball has its own loop, :mod:`hopper_sim.physics.ball`)."""

_FLIGHT, _LIMIT, _HOLD = 0, 1, 2
_PAPER, _FIXED, _FORCE_LIMIT = 0, 1, 2
_MODES = {"paper": _PAPER, "alpha_fixed": _FIXED, "force_limit": _FORCE_LIMIT}


def n_samples(cfg: RunConfig, duration: float | None = None) -> int:
    """Control samples of a run, as :func:`hopper_sim.closed_loop.simulate` counts them."""
    duration = cfg.sim.duration if duration is None else duration
    return int(round(duration * cfg.timing.control_rate_hz))


def batch_key(cfg: RunConfig, duration: float | None = None) -> tuple[int, int]:
    """Runs with the same key can share a batch: (control samples, sub-steps)."""
    return n_samples(cfg, duration), cfg.sim.substeps


def supported(cfg: RunConfig) -> bool:
    """Whether the batched engine covers this configuration."""
    return cfg.scenario.name in SCENARIOS


def _col(cfgs: Sequence[RunConfig], get) -> np.ndarray:
    return np.array([get(c) for c in cfgs], dtype=float)


class _Stops:
    """Data of the two stops of a set of masses (element-wise arrays): floor p0 (stop 0), ceiling p1."""

    def __init__(self, m, k, r, p0, p1, uni):
        self.m, self.k, self.r, self.p0, self.p1, self.uni = m, k, r, p0, p1, uni
        self.any_uni = bool(uni.any())

    def mode_of(self, z: np.ndarray, v: np.ndarray) -> np.ndarray:
        """PointMass._mode_of per element: 0 on the floor, 1 on the ceiling, -1 free."""
        d0 = self.p0 - z
        d1 = self.p1 - z
        on0 = d0 >= 0.0
        on1 = -d1 >= 0.0
        if self.any_uni:
            on0 &= ~(self.uni & ((self.k * d0 - self.r * v) < 0.0))
            on1 &= ~(self.uni & (-(self.k * d1 - self.r * v) < 0.0))
        return np.where(on0, 0, np.where(on1, 1, -1))

    def floor_force_abs(self, z: np.ndarray, v: np.ndarray) -> np.ndarray:
        """|force of stop 0| per element (dynamics._force_abs, PointMass.watched_force_abs)."""
        d0 = self.p0 - z
        f = self.k * d0 - self.r * v
        ok = d0 >= 0.0
        if self.any_uni:
            ok &= ~(self.uni & (f < 0.0))
        return np.where(ok, np.abs(f), 0.0)


def _advance_one(m, p0, p1, k, r, uni, z, v, f, dt):
    """:meth:`hopper_sim.physics.dynamics.PointMass.advance` for one mass with a floor at ``p0`` and a ceiling at
    ``p1`` (both K = k, R = r), with the same arithmetic in local variables (a sub-step with a mode
    switch: the switches are located by bisection to EVENT_TOL). Returns z, v and the peak |floor force|.
    """

    def mode_of(z, v):
        if not p0 - z < 0.0 and not (uni and k * (p0 - z) - r * v < 0.0):
            return 0
        if not -(p1 - z) < 0.0 and not (uni and -(k * (p1 - z) - r * v) < 0.0):
            return 1
        return -1

    def floor_abs(z, v):
        if p0 - z < 0.0:
            return 0.0
        fz = k * (p0 - z) - r * v
        if uni and fz < 0.0:
            return 0.0
        return abs(fz)

    acc = f / m
    a = r / (2.0 * m)
    w0sq = k / m
    disc = a * a - w0sq
    wd = math.sqrt(-disc) if disc < 0.0 else 0.0

    def propagate(mode, tau, z, v):
        if mode < 0:
            return z + v * tau + 0.5 * acc * tau * tau, v + acc * tau
        z_eq = (p0 if mode == 0 else p1) + f / k
        if disc < 0.0:  # oscillator_transition, under-damped branch, inlined
            c, s = math.cos(wd * tau), math.sin(wd * tau) / wd
            e = math.exp(-a * tau)
            a11, a12, a21, a22 = e * (c + a * s), e * s, -e * w0sq * s, e * (c - a * s)
        else:
            a11, a12, a21, a22 = oscillator_transition(k, r, m, tau)
        x = z - z_eq
        return z_eq + a11 * x + a12 * v, a21 * x + a22 * v

    mode = mode_of(z, v)
    left = dt
    peak = 0.0
    for _ in range(16):
        z1, v1 = propagate(mode, left, z, v)
        if mode_of(z1, v1) == mode:
            return z1, v1, max(peak, floor_abs(z1, v1))
        lo, hi = 0.0, left
        while hi - lo > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            zm, vm = propagate(mode, mid, z, v)
            if mode_of(zm, vm) == mode:
                lo = mid
            else:
                hi = mid
        z, v = propagate(mode, hi, z, v)
        left -= hi
        mode = mode_of(z, v)
        peak = max(peak, floor_abs(z, v))
        if left <= 0.0:
            return z, v, peak
    z, v = propagate(mode, left, z, v)  # chattering at a stop (many switches in one step): finish
    return z, v, max(peak, floor_abs(z, v))


def _mode_one(p0, p1, k, r, uni, z, v) -> int:
    """PointMass._mode_of of one mass (floor p0, ceiling p1)."""
    if not p0 - z < 0.0 and not (uni and k * (p0 - z) - r * v < 0.0):
        return 0
    if not -(p1 - z) < 0.0 and not (uni and -(k * (p1 - z) - r * v) < 0.0):
        return 1
    return -1


class _Masses:
    """Body (elements 0..N-1) and toe (N..2N-1) of every run: state, stops and transition matrices."""

    def __init__(self, cfgs: Sequence[RunConfig]):
        n = len(cfgs)
        inits = [initial_state(c) for c in cfgs]
        r = [c.robot for c in cfgs]
        self.n = n
        self.z = np.array([i.z_b for i in inits] + [i.z_t for i in inits], dtype=float)
        self.v = np.array([i.v_b for i in inits] + [i.v_t for i in inits], dtype=float)
        self.stops = _Stops(
            m=np.array([x.m_b for x in r] + [x.m_t for x in r], dtype=float),
            k=np.array([x.k_g for x in r] * 2, dtype=float),
            r=np.array([x.r_g for x in r] * 2, dtype=float),
            p0=np.array([x.z_bls for x in r] + [0.0] * n, dtype=float),
            p1=np.array([x.z_bus for x in r] + [x.z_tus for x in r], dtype=float),
            uni=np.array([x.contact_law == UNILATERAL for x in r] * 2, dtype=bool),
        )
        st = self.stops
        self.h = np.array([c.timing.period / c.sim.substeps for c in cfgs] * 2, dtype=float)
        # The transition over one sub-step, per mass, exactly as PointMass._transition computes it
        # (both stops of a mass have the same K_g, R_g).
        phi = [oscillator_transition(k, rr, m, h) for k, rr, m, h in zip(st.k, st.r, st.m, self.h, strict=True)]
        self.a11, self.a12, self.a21, self.a22 = (np.array(col, dtype=float) for col in zip(*phi, strict=True))
        self.mode = st.mode_of(self.z, self.v)
        self.scalars = tuple(x.tolist() for x in (st.m, st.k, st.r, st.p0, st.p1, st.uni))
        """Per-element stop data as Python floats, for the sub-steps with a mode switch."""
        self.events = 0
        """Sub-steps with a mode switch (located by bisection, PointMass.advance)."""

    def advance_period(self, f: np.ndarray, substeps: int) -> tuple[np.ndarray, np.ndarray]:
        """PointMass.advance_period for every element: peak |floor force| and the mode bit mask."""
        st = self.stops
        z, v, h, mode = self.z, self.v, self.h, self.mode
        size = z.shape[0]
        peak = np.zeros(size)
        seen = np.zeros(size, dtype=np.int64)
        acc = f / st.m
        free_dz = 0.5 * acc * h * h
        free_dv = acc * h
        zeq0 = st.p0 + f / st.k
        zeq1 = st.p1 + f / st.k
        a11, a12, a21, a22 = self.a11, self.a12, self.a21, self.a22
        m, k, rr, p0, p1, uni = self.scalars
        for _ in range(substeps):
            z1 = z + v * h + free_dz
            v1 = v + free_dv
            on = mode >= 0
            any_on = bool(on.any())
            if any_on:
                zeq = np.where(mode == 0, zeq0, zeq1)
                x = z - zeq
                z1 = np.where(on, zeq + a11 * x + a12 * v, z1)
                v1 = np.where(on, a21 * x + a22 * v, v1)
            new_mode = st.mode_of(z1, v1)
            kept = new_mode == mode
            all_kept = bool(kept.all())
            if all_kept:
                z, v = z1, v1
            else:
                z = np.where(kept, z1, z)
                v = np.where(kept, v1, v)
            if any_on:
                peak = np.maximum(peak, np.where(kept & on, st.floor_force_abs(z, v), 0.0))
            bits = np.left_shift(1, mode + 1)
            if all_kept:
                seen |= bits
                continue
            seen |= np.where(kept, bits, 0)
            idx = np.flatnonzero(~kept)
            self.events += idx.size
            for i in idx.tolist():
                zi, vi, pk = _advance_one(
                    m[i], p0[i], p1[i], k[i], rr[i], uni[i], z[i].item(), v[i].item(), f[i].item(), h[i].item()
                )
                z[i], v[i] = zi, vi
                if pk > peak[i]:
                    peak[i] = pk
                new_mode[i] = mode_i = _mode_one(p0[i], p1[i], k[i], rr[i], uni[i], zi, vi)
                seen[i] |= 1 << (mode_i + 1)
            mode = new_mode
        self.z, self.v, self.mode = z, v, mode
        return peak, seen


def _references(cfgs: Sequence[RunConfig], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Toe reference (z, v) per sample (rows) and run (columns), as the reference core computes it."""
    z_ref = np.zeros((n, len(cfgs)))
    v_ref = np.zeros((n, len(cfgs)))
    k = np.arange(n, dtype=float)
    hop_cache: dict[tuple[float, float, float], tuple[np.ndarray, np.ndarray]] = {}
    for j, c in enumerate(cfgs):
        period = c.timing.period
        t = 0.0 + k * period
        if c.scenario.name == "drop":
            h, g = c.scenario.drop_height, c.scenario.g
            t_touch = math.sqrt(2.0 * h / g) if g > 0.0 else math.inf
            falling = t < t_touch
            z_ref[:, j] = np.where(falling, h - 0.5 * g * t * t, 0.0)
            v_ref[:, j] = np.where(falling, -g * t, 0.0)
            continue
        key = (period, c.reference.amplitude, c.reference.frequency_hz)
        if key not in hop_cache:
            refs = [hop_reference(0.0 + i * period, c.reference) for i in range(n)]
            hop_cache[key] = (np.array([r.z for r in refs]), np.array([r.v for r in refs]))
        z_ref[:, j], v_ref[:, j] = hop_cache[key]
    return z_ref, v_ref


class _Controller:
    """HopperController.step for every run (all three modes, masked)."""

    def __init__(self, cfgs: Sequence[RunConfig]):
        self.T = _col(cfgs, lambda c: c.timing.period)
        mode = np.array([_MODES[c.controller.mode] for c in cfgs])
        self.paper, self.fixed, self.fl = mode == _PAPER, mode == _FIXED, mode == _FORCE_LIMIT
        self.any_paper, self.any_fl = bool(self.paper.any()), bool(self.fl.any())
        self.alpha_fixed = _col(cfgs, lambda c: c.controller.alpha_fixed)
        self.mu_h = _col(cfgs, lambda c: c.impedance.mu_h)
        self.r_c = _col(cfgs, lambda c: c.impedance.r_c)
        self.m_c = _col(cfgs, lambda c: c.impedance.m_c)
        self.k_c = _col(cfgs, lambda c: c.impedance.k_c)
        self.f_lim = _col(cfgs, lambda c: c.alpha.f_lim)
        self.k_ini = _col(cfgs, lambda c: c.alpha.k_ini)
        self.k_gp = _col(cfgs, lambda c: c.alpha.k_gp)
        self.k_gi = _col(cfgs, lambda c: c.alpha.k_gi)
        self.continuous = np.array([c.alpha.integrator == "continuous" for c in cfgs])
        self.reset = np.array([c.alpha.integrator == "reset" for c in cfgs])
        self.clamp = np.array([c.alpha.clamp for c in cfgs])
        self.k_f = _col(cfgs, lambda c: c.force_limit.admittance_gain)
        self.k_i = _col(cfgs, lambda c: c.force_limit.admittance_integral_gain)
        self.beta = _col(cfgs, lambda c: c.force_limit.yield_ratio)
        self.contact_n = _col(cfgs, lambda c: c.force_limit.contact_force_n)
        n = len(cfgs)
        self.imp_integral = np.zeros(n)
        self.imp_last: np.ndarray | None = None
        self.alpha_integral = np.zeros(n)
        self.phase = np.full(n, _FLIGHT)
        self.fl_integral = np.zeros(n)

    def step(self, v_b, v_t, z_t, f, z_ref, v_ref) -> tuple[np.ndarray, np.ndarray]:
        """Motor force and alpha of one sample."""
        T = self.T
        err = f - self.f_lim
        alpha = np.where(self.fixed, self.alpha_fixed, 1.0)
        f_ref = v_ref
        if self.any_fl:
            f_ref, alpha = self._force_limit(v_b, v_t, z_t, f, z_ref, v_ref, err, alpha)
        if self.any_paper:
            alpha = self._alpha_law(f, err, alpha)
        f1 = f_ref + (1.0 - alpha) * v_b - v_t
        last = f1 if self.imp_last is None else self.imp_last
        self.imp_last = f1
        self.imp_integral = self.imp_integral + T * f1
        f_motor = self.mu_h * (self.m_c * (f1 - last) / T + self.r_c * f1 + self.k_c * self.imp_integral)
        return f_motor, alpha

    def _alpha_law(self, f, err, alpha):
        """AlphaLaw.step (Eq. 25) where the mode is 'paper'."""
        on = f >= self.f_lim
        integ = self.alpha_integral
        integ = np.where(self.paper & (on | self.continuous), integ + self.T * err, integ)
        integ = np.where(self.paper & ~on & ~self.continuous & self.reset, 0.0, integ)
        self.alpha_integral = integ
        a = 1.0 - (self.k_ini + self.k_gp * err + self.k_gi * integ)
        a = np.where(self.clamp, np.minimum(np.maximum(a, 0.0), 1.0), a)
        return np.where(self.paper, np.where(on, a, 1.0), alpha)

    def _force_limit(self, v_b, v_t, z_t, f, z_ref, v_ref, err, alpha):
        """ForceLimiter.step and the controller's bumpless re-arm where the mode is 'force_limit'."""
        fl, was = self.fl, self.phase
        to_limit = fl & (was == _FLIGHT) & (f > self.contact_n) & (v_b < 0.0)
        to_hold = fl & (was == _LIMIT) & (v_b >= 0.0)
        to_flight = fl & (was != _FLIGHT) & (z_ref > 0.0) & ~to_hold
        phase = np.where(to_limit, _LIMIT, np.where(to_hold, _HOLD, np.where(to_flight, _FLIGHT, was)))
        self.phase = phase
        integ = np.where(to_limit, 0.0, self.fl_integral)
        limit = fl & (phase == _LIMIT)
        integ = np.where(limit, integ + self.T * err, integ)
        self.fl_integral = integ
        f_ref = np.where(limit, self.beta * v_t + self.k_f * err + self.k_i * integ, v_ref)
        alpha = np.where(fl, np.where(phase == _HOLD, 0.0, 1.0), alpha)
        rearm = fl & (was != _FLIGHT) & (phase == _FLIGHT)
        if rearm.any():
            self.imp_integral = np.where(rearm, z_ref - z_t, self.imp_integral)
        return f_ref, alpha


class BatchStats:
    """What one :func:`simulate_batch` call did (for the benchmark and the profile)."""

    def __init__(self, runs: int = 0, samples: int = 0, events: int = 0):
        self.runs, self.samples, self.events = runs, samples, events


def simulate_batch(
    cfgs: Sequence[RunConfig], duration: float | None = None, stats: BatchStats | None = None
) -> list[RunLog]:
    """:func:`hopper_sim.closed_loop.simulate` of every configuration, stepped together.

    All configurations must have the same :func:`batch_key` and a scenario in :data:`SCENARIOS`.
    """
    if not cfgs:
        return []
    keys = {batch_key(c, duration) for c in cfgs}
    if len(keys) != 1:
        raise ValueError(f"simulate_batch: runs differ in (samples, substeps): {sorted(keys)}")
    bad = sorted({c.scenario.name for c in cfgs if not supported(c)})
    if bad:
        raise ValueError(f"simulate_batch: scenario {', '.join(bad)} is not covered by the batched engine")
    (n, substeps), = keys
    runs = len(cfgs)
    masses = _Masses(cfgs)
    ctrl = _Controller(cfgs)
    z_ref, v_ref = _references(cfgs, n)
    period = ctrl.T
    delay = np.array([c.timing.command_delay_samples for c in cfgs])
    any_delay = bool(delay.any())
    lim = _col(cfgs, lambda c: c.robot.max_motor_force)
    w_body = _col(cfgs, lambda c: c.robot.m_b * c.scenario.g)
    w_toe = _col(cfgs, lambda c: c.robot.m_t * c.scenario.g)
    toe_k, toe_r = masses.stops.k[runs:], masses.stops.r[runs:]
    toe_uni = masses.stops.uni[runs:]
    cols = np.arange(runs)
    out = {name: np.empty((n, runs)) for name in ("t", "z_b", "v_b", "z_t", "v_t", "f_contact", "f_motor",
                                                   "alpha", "f_applied", "f_peak")}
    limiter = np.empty((n, runs), dtype=bool)
    for k in range(n):
        z_b, v_b = masses.z[:runs], masses.v[:runs]
        z_t, v_t = masses.z[runs:], masses.v[runs:]
        d = 0.0 - z_t
        f = toe_k * d - toe_r * v_t
        f_ok = d >= 0.0
        if masses.stops.any_uni:
            f_ok &= ~(toe_uni & (f < 0.0))
        f = np.where(f_ok, f, 0.0)
        f_motor, alpha = ctrl.step(v_b, v_t, z_t, f, z_ref[k], v_ref[k])
        out["t"][k] = 0.0 + k * period
        out["z_b"][k], out["v_b"][k], out["z_t"][k], out["v_t"][k] = z_b, v_b, z_t, v_t
        out["f_contact"][k], out["f_motor"][k], out["alpha"][k] = f, f_motor, alpha
        if any_delay:
            due = k - delay
            applied = np.where(due >= 0, out["f_motor"][np.maximum(due, 0), cols], 0.0)
        else:
            applied = f_motor
        applied = np.where(applied > lim, lim, np.where(applied < -lim, -lim, applied))
        peak, seen = masses.advance_period(np.concatenate((-applied - w_body, applied - w_toe)), substeps)
        out["f_applied"][k] = applied
        out["f_peak"][k] = peak[runs:]
        limiter[k] = ((seen[:runs] & ~1) != 0) | ((seen[runs:] & 4) != 0)
    if stats is not None:
        stats.runs += runs
        stats.samples += runs * n
        stats.events += masses.events
    rows = {name: np.ascontiguousarray(a.T) for name, a in out.items()}
    rows["z_ref"], rows["v_ref"] = np.ascontiguousarray(z_ref.T), np.ascontiguousarray(v_ref.T)
    rows["limiter"] = np.ascontiguousarray(limiter.T)
    return [RunLog(**{name: a[j] for name, a in rows.items()}) for j in range(runs)]
