"""What the player publishes and when (ROS-free): bag-time schedule and lockstep samples.

* Timed: message i is due ``(t_i - t_start) / rate`` wall seconds after the start, with ``t_start``
  the first bag time at or after ``start_offset`` (as ``ros2 bag play``).
* Lockstep: messages are grouped into samples by their ``header.stamp``; the player publishes
  one sample, then waits for the reply of that stamp
  (e.g. the controller's command), so a replay into a controller is exact whatever the DDS timing.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from .reader import BagMessage


def header_stamp_ns(msgtype: str, data: bytes) -> int | None:
    """``header.stamp`` of a CDR message whose first field is a ``std_msgs/Header`` (else None).

    The stamp (int32 sec, uint32 nanosec) follows the 4-byte encapsulation header; byte order from
    the encapsulation id (CDR_LE = 1).
    """
    if not msgtype.endswith("Stamped") or len(data) < 12:
        return None
    order = "<" if data[1] & 1 else ">"
    sec, nsec = struct.unpack_from(order + "iI", data, 4)
    return sec * 1_000_000_000 + nsec


@dataclass
class Sample:
    stamp_ns: int
    messages: list[BagMessage]
    """One message per topic, in bag order."""


def samples(messages: Iterable[BagMessage]) -> list[Sample]:
    """Stamped messages grouped by ``header.stamp``, in stamp order.

    Grouping is by stamp, not by bag order, since the recorder may receive the topics of one sample
    in any order. A topic's repeated stamp (a lockstep plant re-sending a sample) is kept once;
    unstamped messages (alpha, counters, /clock) are left out (``--clock`` makes its own /clock).
    """
    by_stamp: dict[int, dict[str, BagMessage]] = {}
    for m in messages:
        stamp = header_stamp_ns(m.msgtype, m.data)
        if stamp is not None:
            by_stamp.setdefault(stamp, {}).setdefault(m.topic, m)
    return [Sample(s, list(by_stamp[s].values())) for s in sorted(by_stamp)]


def schedule(
    messages: Iterable[BagMessage], rate: float = 1.0, start_offset: float = 0.0
) -> Iterator[tuple[float, BagMessage]]:
    """``(wall seconds after start, message)`` for the timed mode."""
    t0: int | None = None
    first: int | None = None
    for m in messages:
        if first is None:
            first = m.timestamp_ns
        if m.timestamp_ns < first + int(start_offset * 1e9):
            continue
        if t0 is None:
            t0 = m.timestamp_ns
        yield (m.timestamp_ns - t0) * 1e-9 / rate, m
