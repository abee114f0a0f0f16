"""The emulated board: the hopper plant, its sensors as counts, a motor drive with watchdog and faults.

No I/O: :meth:`Device.handle` takes one decoded host frame, :meth:`Device.tick` runs one period and
returns the bytes of the sample frame; :mod:`.main` moves the bytes. The sensor models:

* leg encoder: counts = round((z_b - z_t) * counts_per_m) (quantised, no noise);
* load cell: counts = round(bias + (F_env + N(0, noise)) / n_per_count);
* IMU: the body's mean acceleration over the period (exact from the physics, as an averaging IMU
  reports it) plus g, bias and N(0, noise), in counts of imu_scale;
* drive: holds the set-point clamped to robot.max_motor_force (SATURATED) while enabled and without
  fault, else 0 N; the watchdog faults it when no valid COMMAND came within its timeout (wall clock).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hopper_hardware import protocol as pr

from ..closed_loop import make_plant
from ..config import RunConfig

TRUTH_FIELDS = ("t", "z_b", "v_b", "z_t", "v_t", "f_contact", "f_applied", "f_peak", "limiter", "status", "seq",
                "released", "t_dev", "t_sent")
"""Per sample frame: physics time (0 until released), the states, what the drive held, the frame's sequence
number, ``t_dev`` (the device time stamp the frame carries, s) and ``t_sent`` (the emulator's monotonic
clock when it built the frame, s: with the npz's ``clock_offset`` the frame's system-clock time)."""


@dataclass
class Counters:
    frames_sent: int = 0
    dropped: list[int] = field(default_factory=list)
    """Sequence numbers of sample frames the link lost."""
    corrupted: list[int] = field(default_factory=list)
    """Sequence numbers of sample frames the link corrupted (one bit flipped)."""
    commands: int = 0
    watchdog_trips: int = 0


class Device:
    """The board; ``now`` arguments are the emulator's wall clock (s, monotonic)."""

    def __init__(self, cfg: RunConfig, rng: np.random.Generator | None = None):
        self.cfg = cfg
        self.ep = cfg.emulator
        self.rng = rng or np.random.default_rng(self.ep.seed)
        self.plant = make_plant(cfg)
        self.period_us = int(round(cfg.timing.period * 1e6))
        self.time_us = 0
        self.seq = 0
        self.enabled = False
        self.faults = 0
        self.saturated = False
        self.released = self.ep.release == "at_start"
        self.setpoint = 0.0
        self.applied = 0.0
        self.ack = 0
        self.report = pr.REPORT_SENSORS
        self.watchdog_s = 0.05
        self.last_command = 0.0
        self.accel = 0.0
        self.delta_v = 0.0
        """The IMU's running integral of the specific force it reports (m/s), per period stepped."""
        self._stepped = False
        self.counters = Counters()
        self.truth: list[tuple] = []

    # -- host frames ------------------------------------------------------------------------------
    def handle(self, frame: pr.Frame, now: float) -> bytes | None:
        """Apply one valid host frame; the bytes of a direct answer (PONG), if any."""
        msg = frame.msg
        if frame.kind == pr.MsgType.COMMAND:
            self.counters.commands += 1
            self.setpoint = msg.force_mn * 1e-3
            self.ack = frame.seq
            self.last_command = now
        elif frame.kind == pr.MsgType.ENABLE:
            self._enable(bool(msg.on), now)
        elif frame.kind == pr.MsgType.SET_WATCHDOG:
            self.watchdog_s = msg.timeout_us * 1e-6
        elif frame.kind == pr.MsgType.CLEAR_FAULT:
            self.faults = 0
        elif frame.kind == pr.MsgType.SET_REPORT:
            self.report = msg.mode
        elif frame.kind == pr.MsgType.PING:
            return self._frame(pr.Pong(msg.token))
        return None

    def _enable(self, on: bool, now: float) -> None:
        if on and not self.faults:
            self.enabled = True
            self.last_command = now
            self.released = True
        elif not on:
            self.enabled = False

    def estop(self) -> None:
        """The emergency stop (SIGUSR1 of the emulator process): fault, motor off."""
        self.faults |= pr.Status.FAULT_ESTOP
        self.enabled = False

    def check_watchdog(self, now: float) -> None:
        if self.enabled and self.watchdog_s > 0 and now - self.last_command > self.watchdog_s:
            self.faults |= pr.Status.FAULT_WATCHDOG
            self.enabled = False
            self.counters.watchdog_trips += 1

    # -- one period -------------------------------------------------------------------------------
    def tick(self, now: float, step: bool = True) -> bytes:
        """Run one period (if ``step``) with the force the drive holds, and the frame of its sample."""
        self.check_watchdog(now)
        limit = self.cfg.robot.max_motor_force
        force = self.setpoint if self.enabled and not self.faults else 0.0
        self.saturated = abs(force) > limit
        force = max(-limit, min(limit, force))
        if step:
            self.time_us += self.period_us
            if self.released:
                v0 = self.plant.body.v
                self.plant.step(force)
                self.accel = (self.plant.body.v - v0) / self.plant.period
            self.applied = force
            self._stepped = True
        return self._sample_frame(now)

    def status(self) -> int:
        s = self.faults
        s |= pr.Status.ENABLED if self.enabled and not self.faults else 0
        s |= pr.Status.SATURATED if self.saturated else 0
        s |= pr.Status.RELEASED if self.released else 0
        return int(s)

    def _sample_frame(self, now: float) -> bytes:
        st = self.plant.sample()
        status = self.status()
        applied_mn = int(round(self.applied * 1000.0))
        t_phys = self.plant.t if self.released else 0.0
        self.truth.append((t_phys, st.z_b, st.v_b, st.z_t, st.v_t, st.f_contact, self.applied,
                           self.plant.peak_force, self.plant.limiter_hit, status, (self.seq + 1) & 0xFFFF,
                           self.released, self.time_us * 1e-6, now))
        if self.report == pr.REPORT_TRUE_STATE:
            msg = pr.TrueState(st.z_b, st.v_b, st.z_t, st.v_t, st.f_contact, applied_mn, status, self.ack)
        else:
            msg = pr.Sensors(*self._counts(st.z_b - st.z_t, st.f_contact), applied_mn, status, self.ack)
        return self._frame(msg)

    def _counts(self, leg: float, force: float) -> tuple[int, int, int, int]:
        """Encoder, load-cell, IMU and IMU delta-velocity counts (the last integrates the specific force
        reported for each period stepped since the previous frame, noise and bias included, as an IMU's
        delta-velocity output does)."""
        ep, rng = self.ep, self.rng
        enc = int(round(leg * ep.encoder_counts_per_m))
        noise_f, noise_a = rng.standard_normal(2)
        load = int(round(ep.loadcell_bias + (force + ep.loadcell_noise * noise_f) / ep.loadcell_n_per_count))
        specific = self.accel + self.cfg.scenario.g + ep.imu_bias + ep.imu_noise * noise_a
        if self._stepped:
            self.delta_v += specific * self.period_us * 1e-6
            self._stepped = False
        return enc, load, int(round(specific / ep.imu_scale)), pr.wrap_i32(int(round(self.delta_v / ep.imu_dv_scale)))

    def _frame(self, msg: pr.Message) -> bytes:
        self.seq = (self.seq + 1) & 0xFFFF
        self.counters.frames_sent += 1
        return pr.encode(msg, self.seq, self.time_us)

    def truth_arrays(self) -> dict[str, np.ndarray]:
        """The ground truth of every sample frame built (index = frame), for analysis only."""
        table = np.array(self.truth, dtype=float).reshape(-1, len(TRUTH_FIELDS))
        out = {name: table[:, i] for i, name in enumerate(TRUTH_FIELDS)}
        out["dropped"] = np.array(self.counters.dropped, dtype=np.int64)
        out["corrupted"] = np.array(self.counters.corrupted, dtype=np.int64)
        out["watchdog_trips"] = np.array(self.counters.watchdog_trips)
        return out
