"""The discrete-time controller of one robot: mode selection around the impedance law.

One :meth:`HopperController.step` per control sample, from the measured :class:`RobotState` and the
:class:`ToeReference` of the same sample, to the motor force and alpha. The offline loop and the
``impedance_controller`` node both call exactly this.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from hopper_msgs.params import TimingParams
from hopper_msgs.types import ControlOutput, RobotState, ToeReference

from .alpha import AlphaLaw
from .force_limit import FLIGHT, ForceLimiter, ForceLimitState
from .impedance import ImpedanceLaw
from .params import AlphaParams, ControllerParams, ForceLimitParams, ImpedanceParams


@dataclass(frozen=True)
class ControllerConfig:
    """Every parameter group the controller reads."""

    timing: TimingParams
    controller: ControllerParams
    impedance: ImpedanceParams
    alpha: AlphaParams
    force_limit: ForceLimitParams = ForceLimitParams()


class HopperController:
    """Impedance law (Eq. 15-19) with alpha from the selected mode.

    * ``paper``: alpha from Eq. 25 (:class:`AlphaLaw`), the literal law of the paper.
    * ``alpha_fixed``: alpha = ``controller.alpha_fixed`` (1: no force control).
    * ``force_limit``: the force-limiting mode (:mod:`.force_limit`): an admittance loop shifts the
      reference flow the same impedance law tracks; F_lim is ``alpha.f_lim``.

    ``last_state`` is the force-limiting mode's :class:`ForceLimitState` of the last sample (None in
    the other modes), for figures and diagnostics.
    """

    def __init__(self, config: ControllerConfig):
        self.config = config
        period = config.timing.period
        self.impedance = ImpedanceLaw(config.impedance, period)
        self.alpha_law = AlphaLaw(config.alpha, period)
        self.force_limiter = ForceLimiter(config.force_limit, period)
        self.last_state: ForceLimitState | None = None

    def reset(self) -> None:
        self.impedance.reset()
        self.alpha_law.reset()
        self.force_limiter.reset()
        self.last_state = None

    def update(self, **groups: object) -> None:
        """Swap parameter groups at run time (keeps the controller's internal state)."""
        self.config = replace(self.config, **groups)
        self.impedance.params = self.config.impedance
        self.alpha_law.params = self.config.alpha
        self.force_limiter.params = self.config.force_limit

    def step(self, state: RobotState, ref: ToeReference) -> ControlOutput:
        mode = self.config.controller.mode
        f_ref = ref.v
        if mode == "alpha_fixed":
            alpha = self.config.controller.alpha_fixed
        elif mode == "force_limit":
            was = self.force_limiter.phase
            self.last_state = self.force_limiter.step(state, ref, self.config.alpha.f_lim)
            f_ref, alpha = self.last_state.f_ref, self.last_state.alpha
            if was != FLIGHT and self.last_state.phase == FLIGHT:
                # Bumpless re-arm: the yield of the landing moved the toe off the scenario reference;
                # restart the integral as the toe position error, as if it had tracked it all along.
                self.impedance.rebase(ref.z - state.z_t)
        else:
            alpha = self.alpha_law.step(state.f_contact)
        f_motor = self.impedance.step(f_ref, state.v_b, state.v_t, alpha)
        return ControlOutput(state.t, f_motor, alpha)
