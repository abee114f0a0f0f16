"""Impedance controller, Eq. 15-19 with the reference flow, discretized at the control period."""

from __future__ import annotations

from .params import ImpedanceParams


class ImpedanceLaw:
    """F_m = mu_H (M_c df1/dt + R_c f1 + K_c integral f1 dt),  f1 = f_ref + (1 - alpha) v_b - v_t.

    Eq. 18 gives f1 = (1 - alpha) F_17 - F_14 (body and toe flows); the reference flow f_ref enters the
    same 0-junction (Fig. 8). Discretization at period T, per sample k:

    * integral:   I_k = I_{k-1} + T f1_k           (backward Euler, I_{-1} = 0)
    * derivative: D_k = (f1_k - f1_{k-1}) / T      (backward difference, f1_{-1} = f1_0: no kick)
    """

    def __init__(self, params: ImpedanceParams, period: float):
        self.params = params
        self.period = period
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self._last: float | None = None

    def rebase(self, position_error: float) -> None:
        """Restart the integral at a toe position error (m): with the toe started on its reference,
        integral f1 dt is the position error, so this is the state an undisturbed tracker would have."""
        self.integral = position_error

    def step(self, v_ref: float, v_b: float, v_t: float, alpha: float) -> float:
        """Motor force F_m (N, + on the toe) for one sample."""
        p = self.params
        dt = self.period
        f1 = v_ref + (1.0 - alpha) * v_b - v_t
        last = self._last
        if last is None:
            last = f1
        self._last = f1
        integral = self.integral + dt * f1
        self.integral = integral
        return p.mu_h * (p.m_c * (f1 - last) / dt + p.r_c * f1 + p.k_c * integral)
