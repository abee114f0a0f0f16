"""The hopper wire protocol, version 2 (docs/protocol.md): frames, CRC, encoder and streaming parser.

ROS-free and I/O-free: :func:`encode` turns a message into the bytes of one frame, and
:class:`FrameParser` turns any byte stream (serial chunks or UDP datagrams) back into frames,
resynchronising after garbage and counting every CRC error, sequence gap and malformed header in
:class:`LinkStats`. A frame whose CRC does not match is never returned, so it is never applied.

Frame (little-endian)::

    offset  size  field
    0       2     sync 0xA5 0x5A
    2       1     protocol version (2)
    3       1     message type (MsgType)
    4       1     payload length n (<= MAX_PAYLOAD)
    5       2     sequence number (per sender, +1 per frame, wraps at 65536)
    7       4     sender time stamp (µs, wraps at 2^32)
    11      n     payload
    11+n    2     CRC-16/CCITT-FALSE over bytes 2 .. 11+n-1 (poly 0x1021, init 0xFFFF)
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass, fields
from enum import IntEnum, IntFlag
from typing import NamedTuple

PROTOCOL_VERSION = 2
SYNC = b"\xa5\x5a"
HEADER = struct.Struct("<2sBBBHI")
HEADER_SIZE = HEADER.size  # 11
CRC_SIZE = 2
MAX_PAYLOAD = 64
OVERHEAD = HEADER_SIZE + CRC_SIZE


def counter_delta(new: int, old: int) -> int:
    """``new - old`` of a 32-bit counter that wraps (as a signed i32 on the wire)."""
    return (new - old + 2**31) % 2**32 - 2**31


def wrap_i32(value: int) -> int:
    """A running counter as the signed 32-bit integer the frame carries."""
    return (value + 2**31) % 2**32 - 2**31


def crc16_ccitt(data: bytes, init: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor); check 0x29B1."""
    return binascii.crc_hqx(data, init)


class MsgType(IntEnum):
    """Message types: 0x0_ device to host, 0x1_ host to device."""

    SENSORS = 0x01
    TRUE_STATE = 0x02
    PONG = 0x03
    COMMAND = 0x10
    ENABLE = 0x11
    SET_WATCHDOG = 0x12
    CLEAR_FAULT = 0x13
    SET_REPORT = 0x14
    PING = 0x15


class Status(IntFlag):
    """Status word of the device (``status`` of SENSORS / TRUE_STATE). Bits 8-15 are latched faults."""

    ENABLED = 1 << 0
    """The motor drive is enabled and holds the commanded force."""
    SATURATED = 1 << 1
    """The last set-point exceeded the drive's force limit and was clamped."""
    RELEASED = 1 << 2
    """(Emulator) the robot is released and its physics runs."""
    FAULT_WATCHDOG = 1 << 8
    """No valid COMMAND within the watchdog timeout while enabled: motor disabled."""
    FAULT_ESTOP = 1 << 9
    """Emergency stop pressed: motor disabled."""
    FAULT_DRIVE = 1 << 10
    """Drive fault (over-current, over-temperature, ...): motor disabled."""


FAULT_MASK = 0xFF00
"""Status bits that are faults: each disables the motor until CLEAR_FAULT."""

FAULT_NAMES = {Status.FAULT_WATCHDOG: "watchdog", Status.FAULT_ESTOP: "e-stop", Status.FAULT_DRIVE: "drive"}

REPORT_SENSORS, REPORT_TRUE_STATE = 0, 1
"""SET_REPORT modes: raw sensor counts (a real board), or true states (the emulator's 'ideal sensors')."""


def fault_text(status: int) -> str:
    """Comma-separated names of the fault bits set in ``status`` ('' if none)."""
    names = [name for bit, name in FAULT_NAMES.items() if status & bit]
    unknown = status & FAULT_MASK & ~sum(FAULT_NAMES)
    return ", ".join(names + ([f"0x{unknown:04x}"] if unknown else []))


class Sensors(NamedTuple):
    """Device to host, every period: raw counts; scales and offsets are the host's calibration."""

    encoder: int
    """Leg encoder counts (leg length = hardware.leg_offset + counts / hardware.counts_per_m)."""
    load_cell: int
    """Load-cell ADC counts (force = (counts - hardware.loadcell_bias) * hardware.loadcell_n_per_count)."""
    imu: int
    """Body IMU vertical specific force, counts (m/s^2 = counts * hardware.imu_scale; +g at rest)."""
    imu_dv: int
    """The IMU's running integral of that specific force (delta-velocity), counts of hardware.imu_dv_scale m/s,
    wrapping at 2^32 (:func:`counter_delta`): exact across lost frames, where ``imu`` (one period's mean) is not."""
    applied_mn: int
    """Motor force the drive held over the last period (mN, + on the toe)."""
    status: int
    ack: int
    """Sequence number of the last COMMAND the drive applied."""


class TrueState(NamedTuple):
    """Device to host (emulator only, SET_REPORT 1): the true states, for the 'ideal sensors' setting."""

    z_b: float
    v_b: float
    z_t: float
    v_t: float
    f_contact: float
    applied_mn: int
    status: int
    ack: int


class Pong(NamedTuple):
    token: int


class Command(NamedTuple):
    """Host to device, every period: the force set-point (mN, + on the toe); feeds the watchdog."""

    force_mn: int


class Enable(NamedTuple):
    on: int


class SetWatchdog(NamedTuple):
    timeout_us: int


class ClearFault(NamedTuple):
    pass


class SetReport(NamedTuple):
    mode: int


class Ping(NamedTuple):
    token: int


Message = Sensors | TrueState | Pong | Command | Enable | SetWatchdog | ClearFault | SetReport | Ping

PAYLOADS: dict[MsgType, tuple[type, struct.Struct]] = {
    MsgType.SENSORS: (Sensors, struct.Struct("<iiiiiHH")),
    MsgType.TRUE_STATE: (TrueState, struct.Struct("<fffffiHH")),
    MsgType.PONG: (Pong, struct.Struct("<I")),
    MsgType.COMMAND: (Command, struct.Struct("<i")),
    MsgType.ENABLE: (Enable, struct.Struct("<B")),
    MsgType.SET_WATCHDOG: (SetWatchdog, struct.Struct("<I")),
    MsgType.CLEAR_FAULT: (ClearFault, struct.Struct("<")),
    MsgType.SET_REPORT: (SetReport, struct.Struct("<B")),
    MsgType.PING: (Ping, struct.Struct("<I")),
}
TYPE_OF: dict[type, MsgType] = {cls: kind for kind, (cls, _) in PAYLOADS.items()}


class Frame(NamedTuple):
    """One decoded frame."""

    kind: MsgType
    seq: int
    time_us: int
    msg: Message


def encode(msg: Message, seq: int, time_us: int) -> bytes:
    """The bytes of one frame carrying ``msg`` (sequence and time stamp wrap to their field widths)."""
    kind = TYPE_OF[type(msg)]
    payload = PAYLOADS[kind][1].pack(*msg)
    head = HEADER.pack(SYNC, PROTOCOL_VERSION, kind, len(payload), seq & 0xFFFF, time_us & 0xFFFFFFFF)
    body = head + payload
    return body + crc16_ccitt(body[2:]).to_bytes(2, "little")


def decode(frame: bytes) -> Frame:
    """One complete frame (exactly its bytes) to a :class:`Frame`; ValueError if it is not valid."""
    parser = FrameParser()
    out = parser.feed(frame)
    if len(out) != 1 or parser.pending:
        raise ValueError(f"not one valid frame: {parser.stats}")
    return out[0]


@dataclass
class LinkStats:
    """What a :class:`FrameParser` saw (all counters only grow)."""

    frames: int = 0
    """Valid frames returned."""
    bytes_in: int = 0
    crc_errors: int = 0
    """Complete frames whose CRC did not match (dropped, never applied)."""
    bytes_skipped: int = 0
    """Bytes thrown away while searching for the sync bytes (garbage, broken frames)."""
    version_errors: int = 0
    length_errors: int = 0
    """Headers with a length above MAX_PAYLOAD, or a valid frame whose length does not fit its type."""
    unknown_types: int = 0
    seq_gaps: int = 0
    """Times the sequence number jumped forward (frames lost or dropped in between)."""
    frames_lost: int = 0
    """Sum of those jumps: frames sent but never received valid."""
    out_of_order: int = 0
    """Frames whose sequence number went backwards (a repeat, reordering or a restarted sender)."""

    def as_dict(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


class FrameParser:
    """Streaming decoder: :meth:`feed` any chunk of bytes, get the complete valid frames in order."""

    def __init__(self) -> None:
        self._buf = bytearray()
        self._last_seq: int | None = None
        self.stats = LinkStats()

    @property
    def pending(self) -> int:
        """Bytes buffered, waiting for the rest of a frame."""
        return len(self._buf)

    def reset_sequence(self) -> None:
        """Forget the last sequence number (the sender restarted: no gap is counted for its first frame)."""
        self._last_seq = None

    def feed(self, data: bytes) -> list[Frame]:
        buf = self._buf
        buf += data
        self.stats.bytes_in += len(data)
        out: list[Frame] = []
        while True:
            frame = self._next(buf)
            if frame is None:
                return out
            if frame is not False:
                out.append(frame)

    def _skip(self, buf: bytearray, n: int) -> None:
        del buf[:n]
        self.stats.bytes_skipped += n

    def _next(self, buf: bytearray) -> Frame | bool | None:
        """The next frame, False if bytes were dropped (call again), None if more bytes are needed."""
        start = buf.find(SYNC)
        if start < 0:
            keep = 1 if buf[-1:] == SYNC[:1] else 0
            if len(buf) > keep:
                self._skip(buf, len(buf) - keep)
            return None
        if start:
            self._skip(buf, start)
        if len(buf) < HEADER_SIZE:
            return None
        _, version, kind, length, seq, time_us = HEADER.unpack_from(buf)
        if version != PROTOCOL_VERSION:
            self.stats.version_errors += 1
            self._skip(buf, 1)
            return False
        if length > MAX_PAYLOAD:
            self.stats.length_errors += 1
            self._skip(buf, 1)
            return False
        end = HEADER_SIZE + length + CRC_SIZE
        if len(buf) < end:
            return None
        body = bytes(buf[: end - CRC_SIZE])
        if crc16_ccitt(body[2:]) != int.from_bytes(buf[end - CRC_SIZE : end], "little"):
            self.stats.crc_errors += 1
            self._skip(buf, 1)
            return False
        del buf[:end]
        return self._message(kind, length, seq, time_us, body[HEADER_SIZE:])

    def _message(self, kind: int, length: int, seq: int, time_us: int, payload: bytes) -> Frame | bool:
        try:
            mtype = MsgType(kind)
        except ValueError:
            self.stats.unknown_types += 1
            return False
        cls, layout = PAYLOADS[mtype]
        if length != layout.size:
            self.stats.length_errors += 1
            return False
        self._count_sequence(seq)
        self.stats.frames += 1
        return Frame(mtype, seq, time_us, cls(*layout.unpack(payload)))

    def _count_sequence(self, seq: int) -> None:
        last = self._last_seq
        self._last_seq = seq
        if last is None:
            return
        jump = (seq - last) & 0xFFFF
        if jump == 1:
            return
        if 1 < jump < 0x8000:
            self.stats.seq_gaps += 1
            self.stats.frames_lost += jump - 1
        else:
            self.stats.out_of_order += 1


class TimeUnwrapper:
    """32-bit µs time stamps to seconds on a monotonic axis (wraps every 71.6 min are unrolled)."""

    def __init__(self) -> None:
        self._last: int | None = None
        self._base = 0

    def __call__(self, time_us: int) -> float:
        if self._last is not None and time_us < self._last and self._last - time_us > 0x80000000:
            self._base += 1 << 32
        self._last = time_us
        return (self._base + time_us) * 1e-6
