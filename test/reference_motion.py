"""An independent reference for one point mass against one spring-damper stop (tests only).

Nothing here uses hopper_sim.physics: each contact mode is the affine system x' = A x of the state
x = (z, v, 1), propagated with scipy's matrix exponential, and every mode switch is found by bracketing
on a fine grid and refining with Brent's method on the switching function itself:

* paper law: the stop acts while the indentation delta = side (p - z) >= 0;
* unilateral law: it acts while delta >= 0 and the force F = K (p - z) - R v does not pull
  (side F >= 0), i.e. while min(delta, side F) >= 0; the mass leaves when that reaches 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

GRID = 1e-5
"""Bracketing step (s): far below every contact duration used in the tests (>= 5 ms)."""


@dataclass(frozen=True)
class RefStop:
    p: float
    side: int
    k: float
    r: float
    unilateral: bool = False

    def force(self, z: float, v: float) -> float:
        """K (p - z) - R v: the stop's force on the mass while it acts (N, + up)."""
        return self.k * (self.p - z) - self.r * v

    def engaged(self, z: float, v: float) -> bool:
        """The stop acts: indented (delta >= 0) and, for the unilateral law, not pulling."""
        if self.side * (self.p - z) < 0.0:
            return False
        return not (self.unilateral and self.side * self.force(z, v) < 0.0)


def system(m: float, stop: RefStop, f: float, contact: bool) -> np.ndarray:
    """A of x' = A x, x = (z, v, 1), under the constant external force f (N)."""
    if contact:
        return np.array([[0.0, 1.0, 0.0], [-stop.k / m, -stop.r / m, (f + stop.k * stop.p) / m], [0.0, 0.0, 0.0]])
    return np.array([[0.0, 1.0, 0.0], [0.0, 0.0, f / m], [0.0, 0.0, 0.0]])


def _switching(stop: RefStop, x: np.ndarray) -> float:
    """>= 0 exactly while the stop acts (the contact mode holds), < 0 while the mass is free."""
    z, v = x[0], x[1]
    delta = stop.side * (stop.p - z)
    if stop.unilateral:
        return min(delta, stop.side * stop.force(z, v))
    return delta


def path(m: float, stop: RefStop, f: float, z0: float, v0: float, times: list[float]) -> tuple[list, list[float]]:
    """States (z, v) at ``times`` (increasing, >= 0) and the switch instants, from (z0, v0) at t = 0."""
    x = np.array([z0, v0, 1.0])
    t = 0.0
    contact = stop.engaged(z0, v0)
    switches: list[float] = []
    out = []
    pending = list(times)
    while pending:
        a = system(m, stop, f, contact)
        step = expm(a * GRID)
        t_next, x_next = t, x
        # march on the grid until the mode breaks or the next requested time is passed
        while True:
            x_try = step @ x_next
            holds = (_switching(stop, x_try) >= 0.0) == contact
            if not holds:
                break
            t_next, x_next = t_next + GRID, x_try
            if pending and t_next >= pending[0]:
                while pending and pending[0] <= t_next:
                    out.append(tuple((expm(a * (pending.pop(0) - t)) @ x)[:2]))
                if not pending:
                    return out, switches
        # refine the switch inside (t_next, t_next + GRID] on the exact solution from (t, x)
        def g(tau: float, a=a, x=x) -> float:
            return _switching(stop, expm(a * tau) @ x)

        lo = t_next - t
        tau = brentq(g, lo, lo + GRID, xtol=1e-15, rtol=1e-15)
        while pending and pending[0] <= t + tau:
            out.append(tuple((expm(a * (pending.pop(0) - t)) @ x)[:2]))
        x = expm(a * tau) @ x
        t += tau
        switches.append(t)
        contact = not contact
    return out, switches
