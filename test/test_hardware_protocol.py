"""hopper_hardware.protocol: CRC against known vectors, frame layout, round trips, the streaming parser."""

from __future__ import annotations

import random

import pytest

from hopper_hardware import protocol as pr
from hopper_hardware.params import HardwareParams
from hopper_msgs.params import ParamError


def crc16_bitwise(data: bytes, crc: int = 0xFFFF) -> int:
    """Reference CRC-16/CCITT-FALSE, bit by bit (independent of binascii)."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


@pytest.mark.parametrize(
    ("data", "crc"),
    [(b"123456789", 0x29B1), (b"", 0xFFFF), (b"A", 0xB915), (b"\x00", 0xE1F0), (bytes(range(256)), None)],
)
def test_crc16_ccitt_known_vectors(data, crc):
    assert crc16_bitwise(data) == pr.crc16_ccitt(data)
    if crc is not None:
        assert pr.crc16_ccitt(data) == crc


def test_frame_layout_byte_by_byte():
    frame = pr.encode(pr.Command(-1500), seq=0x0102, time_us=0x0A0B0C0D)
    assert frame[:11] == bytes([0xA5, 0x5A, 2, 0x10, 4, 0x02, 0x01, 0x0D, 0x0C, 0x0B, 0x0A])
    assert frame[11:15] == (-1500).to_bytes(4, "little", signed=True)
    assert int.from_bytes(frame[15:], "little") == crc16_bitwise(frame[2:15])
    assert len(pr.encode(pr.Sensors(0, 0, 0, 0, 0, 0, 0), 0, 0)) == 37


SAMPLES = [
    pr.Sensors(2**31 - 1, -(2**31), 12345, -(2**31), -678, 0xFFFF, 65535),
    pr.TrueState(0.5, -1.25, 0.0, -2.5, 60.0, 1000, int(pr.Status.ENABLED), 7),
    pr.Pong(0xDEADBEEF),
    pr.Command(-5_000_000),
    pr.Enable(1),
    pr.SetWatchdog(50_000),
    pr.ClearFault(),
    pr.SetReport(pr.REPORT_TRUE_STATE),
    pr.Ping(1),
]


@pytest.mark.parametrize("msg", SAMPLES, ids=lambda m: type(m).__name__)
def test_encode_decode_round_trip(msg):
    frame = pr.decode(pr.encode(msg, seq=65535 + 3, time_us=2**32 + 5))
    assert frame.seq == 2 and frame.time_us == 5
    assert type(frame.msg) is type(msg)
    for got, want in zip(frame.msg, msg, strict=True):
        assert got == pytest.approx(want, rel=1e-7)


def _stream(n: int, start: int = 1) -> list[bytes]:
    return [pr.encode(pr.Sensors(i, -i, 2 * i, 3 * i, 0, 0, i), start + i, 1000 * i) for i in range(n)]


def test_parser_takes_any_chunking():
    data = b"".join(_stream(20))
    parser = pr.FrameParser()
    frames = [f for b in data for f in parser.feed(bytes([b]))]
    assert [f.msg.encoder for f in frames] == list(range(20))
    assert parser.stats.crc_errors == parser.stats.bytes_skipped == parser.stats.seq_gaps == 0


def test_parser_resyncs_after_garbage():
    rng = random.Random(3)
    frames = _stream(10)
    junk = [bytes(rng.randrange(256) for _ in range(rng.randrange(1, 40))) + b"\xa5" for _ in frames]
    data = b"".join(j + f for j, f in zip(junk, frames, strict=True))
    parser = pr.FrameParser()
    got = [f.msg.encoder for f in parser.feed(data)]
    assert got == list(range(10))
    assert parser.stats.bytes_skipped >= sum(map(len, junk))


def test_every_single_bit_error_is_detected_and_never_applied():
    good = pr.encode(pr.Sensors(123456, 50000, 9810, 98100, 0, 1, 9), 5, 777)
    for bit in range(len(good) * 8):
        bad = bytearray(good)
        bad[bit // 8] ^= 1 << (bit % 8)
        parser = pr.FrameParser()
        after = pr.encode(pr.Sensors(1, 2, 3, 7, 4, 5, 6), 6, 778)
        frames = parser.feed(bytes(bad) + after)
        assert [f.msg for f in frames] == [pr.Sensors(1, 2, 3, 7, 4, 5, 6)], bit  # the good frame after it survives
        s = parser.stats
        assert s.crc_errors + s.version_errors + s.length_errors + (s.bytes_skipped > 0) >= 1, bit


def test_crc_errors_and_sequence_gaps_are_counted():
    frames = _stream(10)
    corrupted = bytearray(frames[3])
    corrupted[14] ^= 0x10
    data = b"".join([*frames[:3], bytes(corrupted), *frames[4:6], *frames[8:]])  # 3 corrupted, 6 and 7 lost
    parser = pr.FrameParser()
    got = [f.msg.encoder for f in parser.feed(data)]
    assert got == [0, 1, 2, 4, 5, 8, 9]
    assert parser.stats.crc_errors == 1
    assert parser.stats.seq_gaps == 2 and parser.stats.frames_lost == 3
    assert parser.stats.frames == 7


def test_sequence_wraps_without_a_gap_and_repeats_are_counted():
    parser = pr.FrameParser()
    data = b"".join(pr.encode(pr.Ping(0), s, 0) for s in (65534, 65535, 0, 1, 1))
    assert len(parser.feed(data)) == 5
    assert parser.stats.seq_gaps == 0 and parser.stats.out_of_order == 1


def test_other_versions_and_oversized_lengths_are_refused():
    frame = bytearray(pr.encode(pr.Ping(1), 1, 0))
    other = bytearray(frame)
    other[2] = 1  # a version-1 board (SENSORS without imu_dv): refused, never misread
    big = bytearray(frame)
    big[4] = pr.MAX_PAYLOAD + 1
    parser = pr.FrameParser()
    assert parser.feed(bytes(other) + bytes(big)) == []
    assert parser.stats.version_errors == 1 and parser.stats.length_errors == 1


def test_time_unwrapper_unrolls_the_32_bit_wrap():
    unwrap = pr.TimeUnwrapper()
    assert unwrap(2**32 - 1000) == pytest.approx((2**32 - 1000) * 1e-6)
    assert unwrap(500) == pytest.approx((2**32 + 500) * 1e-6)


def test_fault_text_names_the_faults():
    assert pr.fault_text(int(pr.Status.FAULT_WATCHDOG | pr.Status.ENABLED)) == "watchdog"
    assert pr.fault_text(0) == ""


def test_hysteresis_thresholds_are_checked():
    with pytest.raises(ParamError, match=r"hardware\.contact_off"):
        HardwareParams(contact_on=2.0, contact_off=3.0)


def test_the_delta_velocity_counter_wraps_without_a_jump():
    """imu_dv counts up for ever (9.81 m/s per second at rest): its difference across the 2^31 wrap is the
    true one, so the host's integral has no jump every 219 s."""
    before, after = 2**31 - 5000, 2**31 + 4810  # the counter, before and after one 9.81 mm/s period
    assert pr.counter_delta(pr.wrap_i32(after), pr.wrap_i32(before)) == 9810
    assert pr.wrap_i32(after) < 0 < pr.wrap_i32(before)
    assert pr.counter_delta(5, 10) == -5
