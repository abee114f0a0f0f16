"""State estimator: from leg encoder, load cell and body IMU to the RobotState the controller needs.

What the board measures is the leg length l = z_b - z_t (encoder), the ground reaction under the toe
F (load cell) and the body's vertical specific force (IMU, +g at rest). Per sample, with dt from the
device's time stamps (so a lost frame only makes one step longer):

* **Contact** from the load cell with hysteresis: on above ``contact_on``, off below ``contact_off``.
  In flight the reported ``f_contact`` is 0 (a toe in the air carries no load; the load cell's noise
  is not handed on), in stance the calibrated reading.
* **Body, always**: z_b, v_b propagated with the IMU acceleration a = s_imu - g, the mean over the step:
  from the board's delta-velocity when it reports one (protocol v2: exact across lost frames), else from
  the last period's mean (exact for an averaging IMU as long as no frame is lost).
* **Touchdown** (the first stance sample): the toe touched somewhere in the last period, so the ground
  model's indentation and the leg kinematics of that period are not this sample's: the flight
  prediction (toe one leg length below the body) starts the stance.
* **Stance**: the toe is on the ground. ``ground_model: compliant``: its indentation d from the load
  cell through the ground's spring-damper, d' = (F - K d)/R (integrated exactly per step, d = 0 at
  touchdown), z_t = -d, v_t = -d'; ``rigid``: z_t = v_t = 0. The body is one leg length above it,
  z_b = z_t + l (reset every sample), and its velocity is pulled to the leg kinematics v_t + l'
  (raw encoder difference) with time constant ``velocity_blend_tau``: the IMU carries the fast part
  (no lag at touchdown), the encoder removes the drift. Both sides of the blend are means over the
  step (the kinematics are half a step old; the IMU velocity at the step's end would bias it by a dt/2).
* **Flight**: body from the IMU (integrated from the last stance sample: reset at lift-off), toe one
  leg length below it, z_t = z_b - l, v_t = v_b - l'_f with l'_f the leg rate low-passed with
  ``leg_rate_tau``.

Latency: contact and positions have none beyond the sample; v_b in stance has none at high
frequencies (IMU) and the blend's first-order lag only on the drift; l'_f (toe velocity in flight)
lags by ``leg_rate_tau`` (1 ms by default) plus half a sample of the difference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hopper_msgs.types import RobotState

from .params import HardwareParams


@dataclass(frozen=True)
class Calibration:
    """Counts to SI units (hardware.counts_per_m, leg_offset, loadcell_*, imu_*)."""

    counts_per_m: float
    leg_offset: float
    n_per_count: float
    loadcell_bias: float
    imu_scale: float
    imu_bias: float
    imu_dv_scale: float = 1e-6

    @classmethod
    def from_params(cls, p: HardwareParams) -> Calibration:
        return cls(p.counts_per_m, p.leg_offset, p.loadcell_n_per_count, p.loadcell_bias, p.imu_scale, p.imu_bias,
                   p.imu_dv_scale)

    def leg(self, counts: int) -> float:
        """Leg length l = z_b - z_t (m)."""
        return self.leg_offset + counts / self.counts_per_m

    def force(self, counts: int) -> float:
        """Load-cell force (N, + pushing the toe up)."""
        return (counts - self.loadcell_bias) * self.n_per_count

    def specific_force(self, counts: int) -> float:
        """IMU vertical specific force (m/s^2, +g at rest)."""
        return counts * self.imu_scale - self.imu_bias

    def delta_v(self, counts: int, dt: float) -> float:
        """The specific force integrated over ``dt`` s (m/s) from a delta-velocity count difference."""
        return counts * self.imu_dv_scale - self.imu_bias * dt


class StateEstimator:
    """One :meth:`update` per device sample (in order); see the module docstring."""

    def __init__(self, p: HardwareParams):
        self.p = p
        self.reset()

    def reset(self) -> None:
        self.contact = False
        self.t: float | None = None
        self.z_b = self.v_b = self.z_t = self.v_t = 0.0
        self.leg = self.leg_rate = 0.0
        self.indent = 0.0
        self.v_mean = 0.0
        self.touchdowns = self.liftoffs = 0

    def update(
        self, t: float, leg: float, force: float, specific_force: float, delta_v: float | None = None
    ) -> RobotState:
        """The state at device time ``t`` from one sample (leg length m, load-cell N, IMU m/s^2).

        ``delta_v``: the IMU's integral of the specific force (m/s) since the previous sample given here, if
        the board reports one (protocol v2: exact across lost frames, where the mean of the last period,
        ``specific_force``, is not: a frame lost in the push-off impulse left 0.39 m/s for the flight)."""
        p = self.p
        if self.t is None:
            return self._start(t, leg, force)
        dt = t - self.t
        if dt <= 0.0:
            return self.state(force)
        self.t = t
        was = self.contact
        self.contact = force > p.contact_off if was else force > p.contact_on
        raw_rate = (leg - self.leg) / dt
        self.leg_rate += (1.0 - math.exp(-dt / p.leg_rate_tau) if p.leg_rate_tau > 0 else 1.0) * (
            raw_rate - self.leg_rate
        )
        self.leg = leg
        a = (specific_force if delta_v is None else delta_v / dt) - p.gravity  # the mean over the step
        self.z_b += self.v_b * dt + 0.5 * a * dt * dt
        self.v_mean = self.v_b + 0.5 * a * dt  # the body's mean velocity over the step
        self.v_b += a * dt
        if self.contact and not was:
            self._touchdown(leg)
        elif self.contact:
            self._stance(dt, force, raw_rate)
        else:
            if was:
                self.liftoffs += 1
            self.z_t = self.z_b - leg
            self.v_t = self.v_b - self.leg_rate
        return self.state(force)

    def state(self, force: float) -> RobotState:
        f = force if self.contact else 0.0
        return RobotState(self.t or 0.0, self.z_b, self.v_b, self.z_t, self.v_t, f)

    def _start(self, t: float, leg: float, force: float) -> RobotState:
        p = self.p
        self.t = t
        self.leg = leg
        self.contact = force > p.contact_on
        if self.contact and p.ground_model == "compliant":
            self.indent = max(force, 0.0) / p.ground_k
        self.z_t = -self.indent if self.contact else p.initial_toe_height
        self.z_b = self.z_t + leg
        self.v_b = self.v_t = p.initial_velocity
        return self.state(force)

    def _touchdown(self, leg: float) -> None:
        """The first stance sample: the toe touched somewhere in the last period, so the ground model's
        indentation over a whole period (a 100 N damper force at 2.5 m/s reads as 2.3 mm) and the kinematic
        velocity of a period partly in flight are not this sample's. The flight prediction is (the toe one
        leg length below the IMU-integrated body): its depth below 0 starts the indentation, no blend."""
        self.touchdowns += 1
        z_t = self.z_b - leg
        self.indent = max(0.0, -z_t) if self.p.ground_model == "compliant" else 0.0
        self.z_t, self.v_t = -self.indent, self.v_b - self.leg_rate
        self.z_b = self.z_t + leg

    def _stance(self, dt: float, force: float, raw_rate: float) -> None:
        p = self.p
        if p.ground_model == "compliant":
            settle = force / p.ground_k
            new = settle + (self.indent - settle) * math.exp(-dt * p.ground_k / p.ground_r)
            self.v_t = -(new - self.indent) / dt
            self.indent = new
            self.z_t = -new
        else:
            self.z_t = self.v_t = 0.0
        self.z_b = self.z_t + self.leg
        blend = 1.0 - math.exp(-dt / p.velocity_blend_tau)
        # The leg kinematics v_t + raw_rate are the means over the step (half a step old): compared with the
        # IMU's mean over the same step they have no bias. Compared with v_b at the step's end (as before)
        # they pulled v_b back by a dt / 2 while the body accelerates: -0.015 m/s at the paper's push-off.
        self.v_b += blend * (self.v_t + raw_rate - self.v_mean)
