"""What the plant accepts as a motor command (ROS-free): from the run's controller, for the right sample.

Whatever arrives over DDS is untrusted; the node that touches the motor decides what is applied. A
command is refused, and counted by its :class:`Refusal` reason, unless:

* its force is finite (``nan``);
* it comes from the run's command source (``foreign``): a publisher of the controller's node; of
  several such publishers (a restarted controller, a second controller) the one locked on, until it
  has been silent for ``timeout``;
* it answers the sample it is for. Lockstep: exactly the awaited sample (``future`` after it,
  ``stale`` before it; a second answer to the sample just applied is a ``duplicate``). Realtime: a
  sample already published (``future`` otherwise: a command stamped ahead of the plant's clock never
  takes over the motor) and no older than ``timeout`` (``stale``), newer than the held one
  (``out_of_order``; the same stamp again: ``duplicate``).

Realtime watchdog: the force held over the period starting at t is the held command if its sample is
no older than ``timeout`` (t - stamp <= timeout), else 0 N.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from enum import StrEnum

STAMP_RESOLUTION = 0.5e-9
"""Stamps are whole nanoseconds: an age of exactly ``timeout`` is not stale despite float rounding."""


class Refusal(StrEnum):
    NAN = "nan"
    FOREIGN = "foreign"
    FUTURE = "future"
    STALE = "stale"
    OUT_OF_ORDER = "out_of_order"
    DUPLICATE = "duplicate"


QUIET = frozenset({Refusal.DUPLICATE})
"""Refusals that are expected in normal operation (a re-sent lockstep sample answered twice): counted, not warned."""


@dataclass
class CommandGate:
    timeout: float
    """Seconds of robot time a command stays valid after the sample it was computed from."""
    refused: Counter = field(default_factory=Counter)
    """Refused commands by :class:`Refusal` reason (they never reach the motor)."""
    force: float = 0.0
    stamp: float = -math.inf
    source: Hashable | None = None
    """The publisher whose commands are applied (locked on its first accepted command)."""

    @property
    def refused_total(self) -> int:
        return sum(self.refused.values())

    def _source_ok(self, source: Hashable, controller: bool, may_switch: bool) -> bool:
        """``controller``: the publisher belongs to the run's controller node. The lock moves to another
        controller publisher only when ``may_switch``: the locked one has gone silent (it died)."""
        if not controller:
            return False
        return self.source is None or source == self.source or may_switch

    def _refuse(self, reason: Refusal) -> Refusal:
        self.refused[reason] += 1
        return reason

    def offer_realtime(
        self, stamp: float, f_motor: float, newest_sample: float, source: Hashable = None, controller: bool = True
    ) -> Refusal | None:
        """Take a realtime command for the sample stamped ``stamp``; ``newest_sample`` is the stamp of the
        newest state the plant has published. None if accepted, else the (counted) reason."""
        if not math.isfinite(f_motor):
            return self._refuse(Refusal.NAN)
        if not self._source_ok(source, controller, self.stale(newest_sample)):
            return self._refuse(Refusal.FOREIGN)
        if stamp > newest_sample + STAMP_RESOLUTION:
            return self._refuse(Refusal.FUTURE)
        if newest_sample - stamp > self.timeout + STAMP_RESOLUTION:
            return self._refuse(Refusal.STALE)
        if abs(stamp - self.stamp) <= STAMP_RESOLUTION and source == self.source:
            return self._refuse(Refusal.DUPLICATE)
        if stamp < self.stamp:
            return self._refuse(Refusal.OUT_OF_ORDER)
        self.force, self.stamp, self.source = f_motor, stamp, source
        return None

    def offer_lockstep(
        self,
        stamp_ns: int,
        f_motor: float,
        awaited_ns: int,
        source: Hashable = None,
        controller: bool = True,
        source_silent: bool = False,
    ) -> Refusal | None:
        """Take the lockstep command for the awaited sample; None if accepted, else the (counted) reason.

        ``source_silent``: the locked source has not answered for a while (the plant re-sent the sample),
        so a restarted controller may take over."""
        if not math.isfinite(f_motor):
            return self._refuse(Refusal.NAN)
        t = awaited_ns * 1e-9
        if not self._source_ok(source, controller, source_silent):
            return self._refuse(Refusal.FOREIGN)
        if stamp_ns > awaited_ns:
            return self._refuse(Refusal.FUTURE)
        if stamp_ns < awaited_ns:
            last = round(self.stamp * 1e9) if math.isfinite(self.stamp) else None
            return self._refuse(Refusal.DUPLICATE if stamp_ns == last else Refusal.STALE)
        self.force, self.stamp, self.source = f_motor, t, source
        return None

    def stale(self, t: float) -> bool:
        """Whether the held command is too old to be applied over the period starting at ``t``."""
        return t - self.stamp > self.timeout + STAMP_RESOLUTION

    def age(self, t: float, period: float) -> int | None:
        """Samples between ``t`` and the sample the held command was computed from (0: this one), None if
        the command is stale (the motor gets 0 N)."""
        return None if self.stale(t) else max(0, round((t - self.stamp) / period))

    def force_at(self, t: float) -> float:
        """The motor force for the period starting at ``t`` (0 N when stale)."""
        return 0.0 if self.stale(t) else self.force

    def summary(self) -> str:
        if not self.refused:
            return "no motor command refused"
        parts = ", ".join(f"{reason} {n}" for reason, n in sorted(self.refused.items()))
        return f"motor commands refused: {self.refused_total} ({parts})"


@dataclass
class Throttle:
    """At most one event per ``period`` seconds per key (warnings per refusal reason)."""

    period: float
    last: dict = field(default_factory=dict)

    def __call__(self, key: Hashable, now: float) -> bool:
        if now - self.last.get(key, -math.inf) < self.period:
            return False
        self.last[key] = now
        return True


@dataclass
class FloodMeter:
    """Counts arriving commands; ``on_flood(rate)`` when, over ``window`` seconds, more than ``factor`` times
    the control rate arrived (an impostor or a runaway publisher: each costs the plant a callback)."""

    rate_hz: float
    on_flood: Callable[[float], None]
    window: float = 1.0
    factor: float = 3.0
    n: int = 0
    start: float | None = None

    def count(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        if self.start is None:
            self.start = now
        self.n += 1
        elapsed = now - self.start
        if elapsed >= self.window:
            rate = self.n / elapsed
            if rate > self.factor * self.rate_hz:
                self.on_flood(rate)
            self.n, self.start = 0, now
