"""The two-mass hopper of Section 4 (Eq. 11-12), stepped with the motor force held per period."""

from __future__ import annotations

from dataclasses import dataclass

from hopper_msgs.types import RobotState

from .dynamics import UNILATERAL, PointMass, Stop
from .params import RobotParams

_FREE = 1 << 0
"""Mode bit of :meth:`PointMass.advance_period` for free motion (mode -1)."""
_TOE_CEILING = 1 << 2
"""Mode bit of the toe's upper limiter (its stop 1)."""


@dataclass(frozen=True)
class InitialState:
    """Heights (ground frame, m) and velocities (m/s) of toe and body at t = t0."""

    z_t: float
    v_t: float
    z_b: float
    v_b: float
    t0: float = 0.0


class HopperPlant:
    """Body and toe joined by the linear motor, on a spring-damper ground, with three limiters.

    Eq. 11: m_b z_b'' = -F_m - m_b g + F_bus + F_bls
    Eq. 12: m_t z_t'' =  F_m + F_env - m_t g + F_tus

    Literal reading of the paper: each limiter is a spring-damper fixed in the ground frame {A} at
    Z_bus, Z_bls (on the body) and Z_tus (on the toe), with the ground's K_g and R_g; the motor is the
    only coupling between the masses. Over one control period the motor force is held (zero-order
    hold), so both masses are stepped exactly (:mod:`hopper_sim.physics.dynamics`) in ``substeps`` slices;
    the slices only set how often the ground force peak and the limiter flags are sampled.
    """

    def __init__(self, robot: RobotParams, g: float, period: float, substeps: int, init: InitialState):
        uni = robot.contact_law == UNILATERAL
        k, r = robot.k_g, robot.r_g
        self.robot = robot
        self.g = g
        self._w_body = robot.m_b * g
        self._w_toe = robot.m_t * g
        self._max_force = robot.max_motor_force
        self.period = period
        self.substeps = substeps
        self._h = period / substeps
        self._t0 = init.t0
        self._steps = 0
        self.toe = PointMass(
            robot.m_t, [Stop(0.0, +1, k, r, uni), Stop(robot.z_tus, -1, k, r, uni)], init.z_t, init.v_t
        )
        self.body = PointMass(
            robot.m_b, [Stop(robot.z_bls, +1, k, r, uni), Stop(robot.z_bus, -1, k, r, uni)], init.z_b, init.v_b
        )
        self._ground = self.toe.stops[0]
        self.peak_force = self.ground_force()
        """Largest |ground force| seen during the last period (touchdown jumps included)."""
        self.limiter_hit = False
        """Whether any limiter was engaged at a sub-step of the last period."""
        self.applied_force = 0.0
        """Motor force held over the last period, after saturation at ``robot.max_motor_force`` (N)."""

    def ground_force(self) -> float:
        """F_env: ground reaction on the toe (N, + up), what the force sensor reads."""
        return self.toe.stop_force(0)

    def sample(self) -> RobotState:
        """The state at the current time, as the robot interface publishes it."""
        toe, body = self.toe, self.body
        z_t, v_t = toe.z, toe.v
        return RobotState(self._t0 + self._steps * self.period, body.z, body.v, z_t, v_t, self._ground.force(z_t, v_t))

    def step(self, f_motor: float) -> None:
        """Advance one control period with the motor force ``f_motor`` held (+ on the toe)."""
        h = self._h
        lim = self._max_force
        if f_motor > lim:
            f_motor = lim
        elif f_motor < -lim:
            f_motor = -lim
        self.applied_force = f_motor
        f_body = -f_motor - self._w_body
        f_toe = f_motor - self._w_toe
        _, body_modes = self.body.advance_period(f_body, h, self.substeps)
        peak, toe_modes = self.toe.advance_period(f_toe, h, self.substeps)
        self.peak_force = peak
        # A limiter is engaged at a sub-step end when the body is on either stop or the toe on its ceiling.
        self.limiter_hit = bool(body_modes & ~_FREE or toe_modes & _TOE_CEILING)
        self._steps += 1

    @property
    def t(self) -> float:
        """Simulated time t_k = t0 + k T (s), computed, never accumulated."""
        return self._t0 + self._steps * self.period

    def energy(self) -> float:
        """Mechanical energy of both masses and the indented springs (J)."""
        return self.body.energy(self.g) + self.toe.energy(self.g)
