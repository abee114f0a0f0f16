"""The ``hopper_hw`` robot interface: the board behind a serial port or UDP, through docs/protocol.md.

Life cycle as :mod:`hopper_msgs.robot_interface` defines it; what each call does on the wire:

* ``configure``: open the link, send SET_REPORT (sensors or, for 'ideal sensors', true states),
  SET_WATCHDOG (``hardware.device_watchdog_timeout``) and ENABLE 0, wait for a sample that shows
  the motor disabled (the same on every reconnect).
* ``activate``: CLEAR_FAULT, then ENABLE 1; wait until the board reports the motor enabled.
* ``read(now)``: drain the link, run every new sample through the estimator (in order, so the IMU
  is integrated over lost frames too), return the newest state. Waits at most ``sample_wait`` for a
  sample newer than the last read's. Raises :class:`RobotInterfaceError` when no valid frame came
  for ``read_timeout`` or the port reports the device gone (link lost), and while active when the
  board reports a fault (it has disabled the motor itself).
* ``write(f)``: one COMMAND frame (the set-point in mN, 0 while not active); it feeds the board's watchdog.
* ``deactivate``: COMMAND 0 and ENABLE 0; never raises (with a dead link the board's watchdog stops the motor).
* ``close``: release the port.

After a link loss ``hardware.reconnect`` true reopens the link on a later read (every
``reconnect_period``); the motor stays disabled until ``activate``. False: every call raises until
``close`` and ``configure``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import ClassVar

from hopper_msgs.params import ParamGroup
from hopper_msgs.robot_interface import RobotInterface, RobotInterfaceError
from hopper_msgs.types import RobotState

from . import protocol as pr
from .estimator import Calibration, StateEstimator
from .params import HardwareParams
from .transport import LinkError, Transport, open_transport

_INT32 = 2**31 - 1
_RESEND = 0.05
"""Seconds between repeats of a handshake frame while waiting for the board's answer."""
_CLOCK_STEP = 1.0
"""Seconds: a caller's clock that moved by more than this against the monotonic clock was set (NTP step)."""


class HardwareRobot(RobotInterface):
    """The monopod hopper's motor-drive/sensor board (or the device emulator, the same on the wire)."""

    simulated_time: ClassVar[bool] = False
    parameter_groups: ClassVar[tuple[type[ParamGroup], ...]] = (HardwareParams,)

    def __init__(self) -> None:
        self.p = HardwareParams()
        self.link: Transport | None = None
        self.parser = pr.FrameParser()
        self.estimator = StateEstimator(self.p)
        self.active = False
        self.record_samples = False
        """True: keep (seq, device time) of every sample applied in :attr:`samples` (for tests)."""
        self.samples: list[tuple[int, float]] = []
        self.counters = {"missed_samples": 0, "stale_frames": 0, "link_losses": 0, "reconnects": 0}
        self._lost: str | None = None
        self._last_attempt = 0.0
        self._reset_link_state()

    def _reset_link_state(self) -> None:
        self.parser = pr.FrameParser()
        self.estimator = StateEstimator(self.p)
        self._unwrap = pr.TimeUnwrapper()
        self._t_dev: float | None = None
        self._dv: int | None = None
        """The IMU delta-velocity counter of the last sample applied (protocol v2)."""
        self._state: RobotState | None = None
        self._status = 0
        self._applied = 0.0
        self._ack = 0
        self._fresh = False
        self._offset = float("inf")
        self._clock_shift = float("-inf")
        self._stamped_of: tuple[RobotState, RobotState] | None = None
        self._last_valid = time.monotonic()
        self._seq = 0
        self._pongs: dict[int, float] = {}
        self._cal = Calibration.from_params(self.p)
        self._want = pr.MsgType.TRUE_STATE if self.p.sensors == "ideal" else pr.MsgType.SENSORS
        self._kinds: set[pr.MsgType] = set()

    # -- life cycle -------------------------------------------------------------------------------
    def configure(self, params: Mapping[str, ParamGroup]) -> None:
        group = params.get(HardwareParams.PREFIX, HardwareParams())
        if not isinstance(group, HardwareParams):
            raise RobotInterfaceError("hopper_hw: params['hardware'] is not a HardwareParams")
        self.close()
        self.p = group
        self._lost = None
        self._connect(self.p.connect_timeout)

    def activate(self) -> None:
        self._ensure_link()
        self._send(pr.ClearFault())
        self._send(pr.Enable(1))
        ok = self._wait(lambda: self._status & pr.Status.ENABLED and not self._status & pr.FAULT_MASK,
                        self.p.connect_timeout, resend=(pr.Enable(1),))
        if not ok:
            faults = pr.fault_text(self._status)
            why = f"it reports a fault: {faults}" if faults else "no enabled status within the connect timeout"
            raise RobotInterfaceError(f"{self._name()}: the board did not enable the motor ({why})")
        self.active = True

    def deactivate(self) -> None:
        self.active = False
        if self.link is None:
            return
        try:
            self._send(pr.Command(0))
            self._send(pr.Enable(0))
        except RobotInterfaceError:
            pass  # the link is gone: the board's watchdog disables the motor

    def close(self) -> None:
        self.active = False
        self.deactivate()
        if self.link is not None:
            self.link.close()
            self.link = None

    # -- every period -----------------------------------------------------------------------------
    def read(self, now: float) -> RobotState:
        self._ensure_link()
        call = time.monotonic()
        got = self._fresh
        deadline = call + self.p.sample_wait
        while True:
            wait = 0.0 if got else max(deadline - time.monotonic(), 0.0)
            data = self._read_link(wait)
            if data:
                got = self._ingest(data, time.monotonic()) or got
            elif got or time.monotonic() >= deadline:
                break
        if time.monotonic() - self._last_valid > self.p.read_timeout:
            self._lose(f"no valid frame for {self.p.read_timeout * 1000:.0f} ms")
        if not got:
            self.counters["missed_samples"] += 1
        self._fresh = False
        if self.active and self._status & pr.FAULT_MASK:
            self.active = False
            raise RobotInterfaceError(
                f"{self._name()}: the board reports a fault ({pr.fault_text(self._status)}) and has disabled"
                " the motor; activate clears it"
            )
        return self._stamped(now, call)

    def write(self, f_motor: float) -> None:
        self._ensure_link()
        mn = int(round(f_motor * 1000.0)) if self.active else 0
        self._send(pr.Command(max(-_INT32, min(_INT32, mn))))

    @property
    def applied_force(self) -> float | None:
        return self._applied

    # -- diagnostics ------------------------------------------------------------------------------
    @property
    def status(self) -> int:
        """The board's last status word (protocol.Status bits)."""
        return self._status

    @property
    def stats(self) -> dict[str, int]:
        """Link counters (protocol.LinkStats) and the driver's own."""
        return self.parser.stats.as_dict() | self.counters

    def ping(self, timeout: float = 0.1) -> float | None:
        """Round trip host -> board -> host of one PING (s), None if no PONG within ``timeout``."""
        self._ensure_link()
        token = (self._seq * 2654435761) & 0xFFFFFFFF
        sent = time.perf_counter()
        self._send(pr.Ping(token))
        end = time.monotonic() + timeout
        while token not in self._pongs and time.monotonic() < end:
            data = self._read_link(max(end - time.monotonic(), 0.0))
            if data:
                self._ingest(data, time.monotonic())
        got = self._pongs.pop(token, None)
        return None if got is None else got - sent

    # -- internals --------------------------------------------------------------------------------
    def _name(self) -> str:
        return self.link.name if self.link is not None else f"hopper_hw ({self.p.transport})"

    def _connect(self, timeout: float) -> None:
        try:
            self.link = open_transport(self.p)
        except LinkError as exc:
            raise RobotInterfaceError(str(exc)) from None
        self._reset_link_state()
        hello = (pr.SetReport(int(self._want == pr.MsgType.TRUE_STATE)),
                 pr.SetWatchdog(int(round(self.p.device_watchdog_timeout * 1e6))), pr.Enable(0))
        for msg in hello:
            self._send(msg)
        disabled = lambda: self._state is not None and not self._status & pr.Status.ENABLED  # noqa: E731
        if not self._wait(disabled, timeout, resend=hello):
            name = self._name()
            self.link.close()
            self.link = None
            if self.p.sensors == "ideal" and pr.MsgType.SENSORS in self._kinds:
                raise RobotInterfaceError(f"{name}: the board reports no true states (hardware.sensors 'ideal'"
                                          " works with the device emulator only)")
            raise RobotInterfaceError(f"{name}: no valid frame from the board within {timeout:g} s"
                                      " (check hardware.transport, port/baud or address/udp_port)")

    def _wait(self, done, timeout: float, resend: tuple = ()) -> bool:
        end = time.monotonic() + timeout
        next_resend = time.monotonic() + _RESEND
        while not done():
            now = time.monotonic()
            if now >= end:
                return False
            if resend and now >= next_resend:
                for msg in resend:
                    self._send(msg)
                next_resend = now + _RESEND
            data = self._read_link(min(end, next_resend) - now)
            if data:
                self._ingest(data, time.monotonic())
        return True

    def _ensure_link(self) -> None:
        if self._lost is None and self.link is not None:
            return
        if self._lost is None:
            raise RobotInterfaceError("hopper_hw: not configured")
        if not self.p.reconnect:
            raise RobotInterfaceError(f"{self._lost}; hardware.reconnect is false: clean up and configure again")
        now = time.monotonic()
        if now - self._last_attempt < self.p.reconnect_period:
            raise RobotInterfaceError(f"{self._lost}; reconnecting")
        self._last_attempt = now
        try:
            self._connect(min(self.p.connect_timeout, self.p.reconnect_period))
        except RobotInterfaceError as exc:
            raise RobotInterfaceError(f"{self._lost}; reconnect failed: {exc}") from None
        self._lost = None
        self.counters["reconnects"] += 1

    def _lose(self, why: str) -> None:
        name = self._name()
        self.active = False
        if self.link is not None:
            self.link.close()
            self.link = None
        self._lost = f"link lost: {name}: {why}"
        self._last_attempt = time.monotonic()
        self.counters["link_losses"] += 1
        raise RobotInterfaceError(self._lost)

    def _read_link(self, timeout: float) -> bytes:
        try:
            return self.link.read(timeout)
        except LinkError as exc:
            self._lose(str(exc).removeprefix(f"{self._name()}: "))
        return b""

    def _send(self, msg: pr.Message) -> None:
        if self.link is None:
            raise RobotInterfaceError(self._lost or "hopper_hw: not configured")
        self._seq = (self._seq + 1) & 0xFFFF
        try:
            self.link.write(pr.encode(msg, self._seq, int(time.monotonic() * 1e6)))
        except LinkError as exc:
            self._lose(str(exc).removeprefix(f"{self._name()}: "))

    def _ingest(self, data: bytes, rx: float) -> bool:
        """Feed bytes to the parser and apply every valid frame; True if a new sample arrived."""
        new = False
        for frame in self.parser.feed(data):
            self._last_valid = rx
            if frame.kind == pr.MsgType.PONG:
                self._pongs[frame.msg.token] = time.perf_counter()
                continue
            if frame.kind not in (pr.MsgType.SENSORS, pr.MsgType.TRUE_STATE):
                continue
            self._kinds.add(frame.kind)
            t_dev = self._unwrap(frame.time_us)
            if frame.kind != self._want or (self._t_dev is not None and t_dev < self._t_dev):
                self.counters["stale_frames"] += 1
                continue
            self._apply(frame, t_dev, rx)
            new = True
        self._fresh = self._fresh or new
        return new

    def _apply(self, frame: pr.Frame, t_dev: float, rx: float) -> None:
        msg = frame.msg
        dt = None if self._t_dev is None else t_dev - self._t_dev
        self._t_dev = t_dev
        self._status, self._applied, self._ack = msg.status, msg.applied_mn * 1e-3, msg.ack
        self._offset = min(self._offset, rx - t_dev)
        if self.record_samples:
            self.samples.append((frame.seq, t_dev))
        if frame.kind == pr.MsgType.TRUE_STATE:
            self._state = RobotState(t_dev, msg.z_b, msg.v_b, msg.z_t, msg.v_t, msg.f_contact)
            return
        cal = self._cal
        dv = None if self._dv is None or not dt else cal.delta_v(pr.counter_delta(msg.imu_dv, self._dv), dt)
        self._dv = msg.imu_dv
        self._state = self.estimator.update(t_dev, cal.leg(msg.encoder), cal.force(msg.load_cell),
                                            cal.specific_force(msg.imu), dv)

    def _stamped(self, now: float, call: float) -> RobotState:
        """The newest state, stamped: device time + the smallest (monotonic receive time - device time) seen
        + (caller's clock - monotonic clock). The last term is taken as the largest ``now - call`` seen (the
        read starts after ``now`` was taken, so a smaller one only measures that delay); a change of more
        than a second (the caller's clock was set) restarts it. A sample is stamped once: read again (no
        newer one came) it keeps its stamp, so the controller does not take it for a new sample."""
        st = self._state
        if st is None:
            raise RobotInterfaceError(f"{self._name()}: no sample yet")
        if self.p.stamp == "device":
            return st
        if self._stamped_of is not None and self._stamped_of[0] is st:
            return self._stamped_of[1]
        shift = now - call
        if shift > self._clock_shift or shift < self._clock_shift - _CLOCK_STEP:
            self._clock_shift = shift
        stamped = st._replace(t=st.t + self._offset + self._clock_shift)
        self._stamped_of = (st, stamped)
        return stamped
