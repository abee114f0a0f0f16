"""Stability pre-flight of the sampled impedance loop (ROS-free): rate, command delay and gains.

In flight the motor force acts between toe and body and the impedance law (Eq. 15-19) controls the
flow f1 = f_ref + (1 - alpha) v_b - v_t. With F on the toe and -F on the body,
df1/dt = -(1/m_t + (1 - alpha)/m_b) F: a single mass m_eff(alpha) = 1 / (1/m_t + (1 - alpha)/m_b)
under the discretized law of :class:`~hopper_controller.impedance.ImpedanceLaw` (backward-difference
derivative, backward-Euler integral), the force held over one period (zero-order hold) and applied
``delay`` periods after its sample. Per period the loop is the linear map x_{k+1} = A x_k with

    x_k = [f1_k, f1_{k-1}, I_{k-1}, F_{k-1}, ..., F_{k-delay}],

and it is stable when the spectral radius of A is below 1. Gravity and the reference are inputs and do
not change A; the ground contact (stance) is not modelled: the flight loop is the one that loses
stability when the rate drops or the delay grows. The alphas a mode can reach are checked: 1 and 0
for ``paper`` (Eq. 25 may lower alpha to 0) and ``force_limit`` (flight at 1, hold at 0), the fixed
value for ``alpha_fixed``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import ControllerParams, ImpedanceParams

RATE_GRID_HZ = np.unique(np.round(np.geomspace(20.0, 100_000.0, 400)))
"""Rates searched for the minimum stable rate."""


def effective_mass(m_t: float, m_b: float, alpha: float) -> float:
    """m_eff(alpha) = 1 / (1/m_t + (1 - alpha)/m_b): the mass the law's flow f1 sees."""
    return 1.0 / (1.0 / m_t + (1.0 - alpha) / m_b)


def loop_matrix(p: ImpedanceParams, mass: float, period: float, delay: int) -> np.ndarray:
    """A of the module docstring."""
    n = 3 + delay
    force = np.zeros(n)  # F_k as a function of the state (Eq. 16 discretized)
    force[0] = p.mu_h * (p.m_c / period + p.r_c + p.k_c * period)
    force[1] = -p.mu_h * p.m_c / period
    force[2] = p.mu_h * p.k_c
    held = force if delay == 0 else np.eye(n)[2 + delay]  # the force applied over this period
    a = np.zeros((n, n))
    a[0] = np.eye(n)[0] - period / mass * held
    a[1, 0] = 1.0
    a[2, 0], a[2, 2] = period, 1.0
    if delay:
        a[3] = force
        for i in range(1, delay):
            a[3 + i, 2 + i] = 1.0
    return a


def spectral_radius(p: ImpedanceParams, mass: float, rate_hz: float, delay: int) -> float:
    return float(max(abs(np.linalg.eigvals(loop_matrix(p, mass, 1.0 / rate_hz, delay)))))


def mode_alphas(controller: ControllerParams) -> tuple[float, ...]:
    """The alphas the mode's flight loop can run with."""
    return (controller.alpha_fixed,) if controller.mode == "alpha_fixed" else (1.0, 0.0)


@dataclass(frozen=True)
class Preflight:
    rate_hz: float
    delay: int
    radius: float
    """Largest spectral radius over the mode's alphas (< 1: stable)."""
    worst_alpha: float
    minimum_rate_hz: float | None
    """Smallest rate of :data:`RATE_GRID_HZ` at which the loop is stable for this delay (None: none)."""

    @property
    def stable(self) -> bool:
        return self.radius < 1.0

    def describe(self) -> str:
        state = "stable" if self.stable else "UNSTABLE"
        text = (
            f"sampled control loop {state} at {self.rate_hz:g} Hz with {self.delay} sample(s) of command delay"
            f" (spectral radius {self.radius:.3f} at alpha {self.worst_alpha:g}, flight)"
        )
        if not self.stable:
            least = f"{self.minimum_rate_hz:g} Hz" if self.minimum_rate_hz else "none up to 100 kHz"
            text += f"; minimum stable rate for this delay and these gains: {least}"
        return text


def preflight(
    impedance: ImpedanceParams, controller: ControllerParams, m_t: float, m_b: float, rate_hz: float, delay: int
) -> Preflight:
    """Check the loop at ``rate_hz`` and ``delay`` for every alpha the mode can reach."""
    alphas = mode_alphas(controller)
    masses = [effective_mass(m_t, m_b, a) for a in alphas]
    radii = [spectral_radius(impedance, m, rate_hz, delay) for m in masses]
    worst = int(np.argmax(radii))
    minimum = next(
        (float(r) for r in RATE_GRID_HZ if all(spectral_radius(impedance, m, r, delay) < 1.0 for m in masses)), None
    )
    return Preflight(rate_hz, delay, radii[worst], alphas[worst], minimum)
