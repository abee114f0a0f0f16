"""Realtime loop statistics of the plant (ROS-free): command latency and missed control periods.

Latency of sample k: wall time from publishing state k to receiving the command stamped k (separate
processes), or from reading sample k to writing its command (the controller in the plant's loop).
Every applied period is counted by the age of its command (:meth:`LoopStats.applied`: 0 = computed
from the period's own sample, None = no valid command, 0 N). Two shares of missed control periods are
counted at each tick of separate processes:

* ``late``: the command of the sample published at the previous tick is not in yet (a loop with no
  command delay would have missed this period);
* ``missed``: not even the command of the sample before that is in, so the plant holds a command more
  than the one-sample delay of the real-time sampling model old (``timing.command_delay_samples`` = 1),
  or 0 N after the watchdog timeout.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

MAX_PENDING = 1000
"""Published samples awaiting their command that are remembered (older ones are dropped)."""


@dataclass
class LoopStats:
    published: dict[int, float] = field(default_factory=dict)
    """Stamp (ns) -> wall time the state was published, for samples not yet answered."""
    latencies: list[float] = field(default_factory=list)
    periods: int = 0
    late: int = 0
    missed: int = 0
    _previous: int | None = None
    ages: Counter = field(default_factory=Counter)
    """Applied periods by the age of their command in samples (0: computed from the period's own sample;
    None: no valid command, 0 N)."""

    def sample_published(self, stamp_ns: int, wall: float) -> None:
        self.published[stamp_ns] = wall
        if len(self.published) > MAX_PENDING:
            del self.published[min(self.published)]

    def command_received(self, stamp_ns: int, wall: float) -> None:
        sent = self.published.pop(stamp_ns, None)
        if sent is not None:
            self.latencies.append(wall - sent)

    def tick(self, last_stamp_ns: int) -> None:
        """A control period starts; the command of sample ``last_stamp_ns`` (published at the last tick)
        should be in, and that of the sample before it must be."""
        self.periods += 1
        if last_stamp_ns in self.published:
            self.late += 1
        if self._previous is not None and self._previous in self.published:
            self.missed += 1
        self._previous = last_stamp_ns

    def applied(self, age: int | None) -> None:
        """A period was applied with a command ``age`` samples old (None: none, 0 N)."""
        self.ages[age] += 1

    def share_within(self, samples: int) -> float | None:
        """Share of applied periods whose command is at most ``samples`` samples old."""
        n = sum(self.ages.values())
        if n == 0:
            return None
        return sum(k for age, k in self.ages.items() if age is not None and age <= samples) / n

    def latency_ms(self) -> tuple[float, float] | None:
        """Command latency p50, p99 (ms) so far, or None before the first answered sample."""
        if not self.latencies:
            return None
        p50, p99 = np.percentile(np.array(self.latencies[-5000:]) * 1e3, [50, 99])
        return float(p50), float(p99)

    def summary(self) -> str:
        if not self.latencies:
            return f"realtime loop: {self.periods} periods, no commands answered"
        p50, p99 = np.percentile(np.array(self.latencies) * 1e3, [50, 99])
        n = max(self.periods, 1)
        fresh, within = self.share_within(0), self.share_within(1)
        ages = "" if fresh is None else (
            f", commands from the period's own sample {100.0 * fresh:.2f} %, from it or the one before "
            f"{100.0 * within:.2f} %, none (0 N) {100.0 * self.ages[None] / sum(self.ages.values()):.2f} %"
        )
        return (
            f"realtime loop: {self.periods} periods, command latency p50 {p50:.3f} ms p99 {p99:.3f} ms, "
            f"late {self.late} ({100.0 * self.late / n:.2f} %), "
            f"missed beyond one sample {self.missed} ({100.0 * self.missed / n:.2f} %){ages}"
        )
