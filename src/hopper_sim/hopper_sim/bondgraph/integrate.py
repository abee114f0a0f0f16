"""Integrating derived state equations: exactly per contact mode, or with a general ODE solver.

:class:`ExactIntegrator` is for equations that are affine in the states in every mode (all three of
the paper's graphs, Eq. 9-12): with the inputs held over a step (zero-order hold), each mode is
x' = A x + w with a closed form x(tau) = Phi(tau) x + Gamma(tau) w, Phi = e^{A tau} and
Gamma = int_0^tau e^{A s} ds, both read off one matrix exponential of [[A, I], [0, 0]] (scipy expm).
Mode switches (the swi terms, Eq. 7-8) are found on a grid inside every step and located with Brent's
method on the closed form to about 1e-16 s, so the result does not depend on the step but for rounding.

:func:`simulate` handles any derived equations (inputs that depend on time, non-affine values) with
scipy's solve_ivp in each mode and terminal events on the switch arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .equations import FUNCTIONS, StateEquations, mode, parse, rate, swi

GRID = 4
"""Points per step at which the mode is checked (the step end included)."""


def _numeric(eqs: StateEquations, values: dict[str, float]) -> dict[sp.Symbol, float]:
    missing = sorted(set(eqs.parameters) - set(values))
    if missing:
        raise ValueError(f"no value for parameter(s) {', '.join(missing)}")
    return {eqs.parameters[k]: float(values[k]) for k in eqs.parameters}


@dataclass(frozen=True)
class Switch:
    """swi(a, b) with a - b = G x + g0 (affine in the states): on while G x + g0 >= 0."""

    term: sp.Expr
    gain: np.ndarray
    offset: float


class ExactIntegrator:
    """Exact stepping of affine-per-mode equations; ``inputs`` are held constant over a step."""

    def __init__(self, eqs: StateEquations, values: dict[str, float], inputs: tuple[str, ...] = ()):
        self.eqs = eqs
        self.num = _numeric(eqs, values)
        self.inputs = tuple(eqs.inputs[n] for n in inputs)
        self.n = len(eqs.states)
        x = list(eqs.states)
        self.switches: list[Switch] = []
        for term in eqs.switches():
            g = sp.expand((term.args[0] - term.args[1]).xreplace(self.num))
            gain = np.array([float(sp.diff(g, s)) for s in x])
            rest = g - sum(sp.diff(g, s) * s for s in x)
            if rest.free_symbols:
                raise ValueError(f"switch {term} is not affine in the states alone")
            self.switches.append(Switch(term, gain, float(rest)))
        self._systems: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._phi: dict[tuple[tuple[int, ...], float], tuple[np.ndarray, np.ndarray]] = {}

    def mode_of(self, x: np.ndarray) -> tuple[int, ...]:
        return tuple(int(s.gain @ x + s.offset >= 0.0) for s in self.switches)

    def system(self, m: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, c) of mode ``m``: dx/dt = A x + B u + c."""
        if m not in self._systems:
            eq = mode(self.eqs, dict(zip([s.term for s in self.switches], m, strict=True)))
            rates = {rate(u): 0 for u in self.eqs.inputs.values()}
            rhs = sp.Matrix(eq.rhs).xreplace(self.num).xreplace(rates)
            x = sp.Matrix(self.eqs.states)
            a = rhs.jacobian(x)
            b = rhs.jacobian(sp.Matrix(self.inputs)) if self.inputs else sp.zeros(self.n, 0)
            c = rhs.xreplace({s: 0 for s in (*self.eqs.states, *self.inputs)})
            left = (a.free_symbols | b.free_symbols | c.free_symbols) - set(self.inputs)
            if left:
                raise ValueError(f"mode {m} is not affine: unresolved symbols {', '.join(map(str, left))}")
            self._systems[m] = (np.array(a, dtype=float), np.array(b, dtype=float).reshape(self.n, -1),
                                np.array(c, dtype=float).reshape(self.n))
        return self._systems[m]

    def transition(self, m: tuple[int, ...], tau: float) -> tuple[np.ndarray, np.ndarray]:
        """(Phi, Gamma) over ``tau`` in mode ``m`` from expm([[A, I], [0, 0]] tau)."""
        key = (m, tau)
        hit = self._phi.get(key)
        if hit is not None:
            return hit
        from scipy.linalg import expm

        a, _, _ = self.system(m)
        n = self.n
        big = np.zeros((2 * n, 2 * n))
        big[:n, :n] = a * tau
        big[:n, n:] = np.eye(n) * tau
        e = expm(big)
        out = (e[:n, :n], e[:n, n:])
        if len(self._phi) < 256:
            self._phi[key] = out
        return out

    def _drive(self, m: tuple[int, ...], u: np.ndarray) -> np.ndarray:
        _, b, c = self.system(m)
        return b @ u + c if b.shape[1] else c

    def propagate(self, m: tuple[int, ...], x: np.ndarray, u: np.ndarray, tau: float) -> np.ndarray:
        phi, gamma = self.transition(m, tau)
        return phi @ x + gamma @ self._drive(m, u)

    def step(self, x: np.ndarray, u, dt: float, m: tuple[int, ...] | None = None):
        """Advance ``dt`` with inputs ``u`` held; returns (x, mode, [(tau, x, mode) after each switch])."""
        from scipy.optimize import brentq

        u = np.atleast_1d(np.asarray(u, dtype=float))
        m = self.mode_of(x) if m is None else m
        t, events = 0.0, []
        for _ in range(64):
            left = dt - t
            grid = [left * k / GRID for k in range(1, GRID + 1)]
            lo, hit = 0.0, None
            for tau in grid:
                xt = self.propagate(m, x, u, tau)
                if self.mode_of(xt) != m:
                    hit = tau
                    break
                lo = tau
            if hit is None:
                return self.propagate(m, x, u, left), m, events
            x_hit = self.propagate(m, x, u, hit)
            roots = []
            for i, s in enumerate(self.switches):
                if int(s.gain @ x_hit + s.offset >= 0.0) == m[i]:
                    continue

                def g(tau, s=s, m=m, x=x):
                    return float(s.gain @ self.propagate(m, x, u, tau) + s.offset)

                g_lo, g_hi = g(lo), g(hit)
                same_side = g_lo == 0.0 or np.sign(g_lo) == np.sign(g_hi)
                root = lo if same_side else brentq(g, lo, hit, xtol=1e-16, rtol=1e-15)
                roots.append((root, i))
            root, i = min(roots)
            x = self.propagate(m, x, u, root)
            m = tuple(1 - v if j == i else v for j, v in enumerate(m))
            t += root
            events.append((t, x.copy(), m))
        raise RuntimeError("more than 64 mode switches in one step (chattering)")


# --- general simulation (solve_ivp per mode) ---------------------------------------------------


@dataclass(frozen=True)
class Trajectory:
    t: np.ndarray
    x: np.ndarray
    """States, one row per sample."""
    outputs: dict[str, np.ndarray]
    switches: int
    """Mode switches during the run."""


def input_functions(eqs: StateEquations, values: dict[str, float],
                    overrides: dict[str, str] | None = None) -> dict[sp.Symbol, sp.Expr]:
    """Each input and its rate as an expression in ``t`` (the graph's defaults, or ``overrides``)."""
    t = sp.Symbol("t")
    num = _numeric(eqs, values)
    names = {**FUNCTIONS, **eqs.parameters, "t": t}
    out: dict[sp.Symbol, sp.Expr] = {}
    for name, sym in eqs.inputs.items():
        text = (overrides or {}).get(name, eqs.graph.inputs[name])
        expr = parse(text, names).xreplace(num)
        out[sym] = expr
        out[rate(sym)] = sp.diff(expr, t)  # swi is piecewise constant: its derivative is taken as 0
    return out


def simulate(eqs: StateEquations, values: dict[str, float], x0: list[float], duration: float, dt: float,
             overrides: dict[str, str] | None = None, rtol: float = 1e-10, atol: float = 1e-12) -> Trajectory:
    """Integrate ``eqs`` over ``duration`` with samples every ``dt`` (solve_ivp, DOP853, per mode)."""
    from scipy.integrate import solve_ivp

    t = sp.Symbol("t")
    num = _numeric(eqs, values)
    ins = input_functions(eqs, values, overrides)
    full = [sp.sympify(r).xreplace(num).xreplace(ins) for r in eqs.rhs]
    outs = {k: sp.sympify(v).xreplace(num).xreplace(ins) for k, v in eqs.outputs.items()}
    terms = sorted(set().union(*(e.atoms(swi) for e in (*full, *outs.values()))), key=str)
    args = [t, *eqs.states]
    gfun = [sp.lambdify(args, term.args[0] - term.args[1], "numpy") for term in terms]

    def funcs(m: tuple[int, ...]) -> tuple[Callable, dict[str, Callable]]:
        table = dict(zip(terms, m, strict=True))
        f = sp.lambdify(args, [e.xreplace(table) for e in full], "numpy")
        o = {k: sp.lambdify(args, v.xreplace(table), "numpy") for k, v in outs.items()}
        return f, o

    cache: dict[tuple[int, ...], tuple[Callable, dict[str, Callable]]] = {}
    n_samples = int(round(duration / dt)) + 1
    t_all = np.arange(n_samples) * dt
    x = np.asarray(x0, dtype=float)
    t0, k = 0.0, 0
    m = tuple(int(g(0.0, *x) >= 0.0) for g in gfun)
    rows, out_rows, switches = [], [], 0
    while k < n_samples:
        if m not in cache:
            cache[m] = funcs(m)
        f, o = cache[m]
        events = []
        for i, g in enumerate(gfun):
            def ev(tt, xx, g=g):
                return g(tt, *xx)

            ev.terminal = True
            ev.direction = -1.0 if m[i] else 1.0
            events.append(ev)
        t_eval = t_all[k:]
        sol = solve_ivp(lambda tt, xx, f=f: f(tt, *xx), (t0, t_all[-1]), x, method="DOP853", t_eval=t_eval,
                        events=events or None, rtol=rtol, atol=atol, max_step=max(dt, 1e-6) * 10)
        if not sol.success:
            raise RuntimeError(f"integration failed at t = {sol.t[-1] if sol.t.size else t0:g}: {sol.message}")
        ts = np.asarray(sol.t, dtype=float)  # a list when no sample lies before the first event
        ys = np.asarray(sol.y, dtype=float).reshape(len(x), ts.size)
        for j in range(ts.size):
            xs = ys[:, j]
            rows.append(xs)
            out_rows.append({name: float(fn(ts[j], *xs)) for name, fn in o.items()})
        k += ts.size
        if sol.status != 1:
            break
        fired = [i for i, te in enumerate(sol.t_events) if te.size]
        i = fired[0]
        t0 = float(sol.t_events[i][0])
        x = sol.y_events[i][0]
        m = tuple(1 - v if j == i else v for j, v in enumerate(m))
        switches += 1
        k = int(np.searchsorted(t_all, t0, side="right"))
        rows, out_rows = rows[:k], out_rows[:k]
    xs = np.array(rows)
    outputs = {name: np.array([r[name] for r in out_rows]) for name in outs}
    return Trajectory(t_all[: len(rows)], xs, outputs, switches)
