"""Force-limiting mode: an admittance loop that lets the toe reference yield while landing.

Section 5 promises a landing force held at F_lim; the literal Eq. 25 law cannot deliver it (see
docs/reproduction.md). This mode keeps the paper's impedance law (Eq. 15-19) as the inner loop and
changes only what it is asked to track, per sample, in three phases:

* ``flight``: alpha = 1 and the toe reference of the scenario, f_ref = y' (Eq. 26-27 or the drop):
  the toe follows its trajectory, exactly as ``alpha_fixed`` with alpha = 1.
* ``limit`` (from the first sample whose force-sensor reading exceeds ``contact_force_n`` while the
  body still falls): alpha = 1 and the reference flow yields to the measured toe motion and to the
  force error e = F - F_lim (the admittance loop),

      f_ref = beta v_t + k_f e + k_i integral e dt,

  so the flow the impedance law sees is f1 = k_f e + k_i int e - (1 - beta) v_t: a force PI loop
  with toe damping mu_H R_c (1 - beta) that damps the toe-ground mode. In steady state the motor
  pushes the toe into the ground with F_lim - m_t g and the body up with the same force, which brakes
  the body at (F_lim - m_t g) / m_b - g. The gains (config/hopper.yaml) were tuned for 1 kHz with 0 and
  1 sample command delay over drops of 0.05-0.08 m and F_lim of 45-80 N.
* ``hold`` (the body has stopped, v_b >= 0): alpha = 0, f_ref = y': the impedance law now holds the
  leg length (f1 = f_ref + v_b - v_t), the robot stands on its leg.

The mode returns to ``flight`` when the scenario's toe reference leaves the ground (y > 0), so it
re-arms for every landing. It uses the force sensor, the body and toe velocities and the toe
reference, i.e. exactly what the ``impedance_controller`` node receives.
"""

from __future__ import annotations

from dataclasses import dataclass

from hopper_msgs.types import RobotState, ToeReference

from .params import ForceLimitParams

FLIGHT, LIMIT, HOLD = "flight", "limit", "hold"
PHASES = (FLIGHT, LIMIT, HOLD)


@dataclass(frozen=True, slots=True)
class ForceLimitState:
    """What the mode decided at one sample (exposed as ``HopperController.last_state``)."""

    phase: str
    f_ref: float
    """Reference flow handed to the impedance law (m/s)."""
    alpha: float
    force_error_integral: float
    """integral of (F - F_lim) dt over the current ``limit`` phase (N s)."""


class ForceLimiter:
    """Phase logic and admittance loop of the force-limiting mode (one :meth:`step` per sample)."""

    def __init__(self, params: ForceLimitParams, period: float):
        self.params = params
        self.period = period
        self.reset()

    def reset(self) -> None:
        self.phase = FLIGHT
        self.integral = 0.0

    def _next_phase(self, state: RobotState, ref: ToeReference) -> str:
        if self.phase == FLIGHT and state.f_contact > self.params.contact_force_n and state.v_b < 0.0:
            self.integral = 0.0
            return LIMIT
        if self.phase == LIMIT and state.v_b >= 0.0:
            return HOLD
        if self.phase != FLIGHT and ref.z > 0.0:
            return FLIGHT
        return self.phase

    def step(self, state: RobotState, ref: ToeReference, f_lim: float) -> ForceLimitState:
        """Phase, reference flow and alpha for the sample ``state`` with the toe reference ``ref``."""
        self.phase = self._next_phase(state, ref)
        if self.phase == LIMIT:
            p = self.params
            err = state.f_contact - f_lim
            self.integral += self.period * err
            f_ref = p.yield_ratio * state.v_t + p.admittance_gain * err + p.admittance_integral_gain * self.integral
            return ForceLimitState(LIMIT, f_ref, 1.0, self.integral)
        alpha = 0.0 if self.phase == HOLD else 1.0
        return ForceLimitState(self.phase, ref.v, alpha, self.integral)
