"""Body-compensation gain modulation, Eq. 25, discretized at the control period."""

from __future__ import annotations

from .params import AlphaParams


class AlphaLaw:
    """alpha = 1 - swi(F, F_lim) [K_ini + K_GP (F - F_lim) + K_GI integral (F - F_lim) dt]   (Eq. 25)

    swi(F, F_lim) = 1 for F >= F_lim. The integral is a rectangle sum over samples, updated before
    use (I_k = I_{k-1} + T e_k). What it does while F < F_lim is a parameter (the paper is silent):
    'reset' sets it to zero, 'hold' keeps it, 'continuous' keeps integrating (e may be negative).
    alpha is clamped to [0, 1] unless ``clamp`` is false.
    """

    def __init__(self, params: AlphaParams, period: float):
        self.params = params
        self.period = period
        self.integral = 0.0

    def reset(self) -> None:
        self.integral = 0.0

    def step(self, force: float) -> float:
        """alpha for the sample with measured contact force ``force`` (N)."""
        p = self.params
        err = force - p.f_lim
        on = force >= p.f_lim
        if on or p.integrator == "continuous":
            self.integral += self.period * err
        elif p.integrator == "reset":
            self.integral = 0.0
        if not on:
            return 1.0
        alpha = 1.0 - (p.k_ini + p.k_gp * err + p.k_gi * self.integral)
        if p.clamp:
            alpha = min(max(alpha, 0.0), 1.0)
        return alpha
