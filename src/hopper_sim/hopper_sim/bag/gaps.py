"""Missing samples of a run (ROS-free): every stamped sample of a run lies on the grid k T.

The recorder counts, per topic, which grid samples it received (:class:`GridCoverage`); the analysis
counts the samples a bag's signals have (:func:`grid_gaps`). A run in the plant's simulated time starts
at k = 0, so samples missing at the start are counted too (a recorder that matched late); on the
system clock (a hardware robot) only the samples between the first and the last received are. Samples
missing at the end of one topic while others of the same publisher go on (a reader that was still waiting
for repairs when the writer went) are counted as ``missing_end`` against the run's last sample.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Gaps:
    received: int
    first_k: int | None
    last_k: int | None
    missing_start: int
    """Grid samples before the first one received (from k = 0; 0 when the start is unknown)."""
    missing_inside: int
    """Grid samples between the first and the last received that are missing."""
    off_grid: int = 0
    """Stamps that are not on the grid (a realtime reference streams on its own clock)."""
    missing_end: int = 0
    """Grid samples after the last one received, up to the run's last sample (as the caller knows it)."""

    @property
    def missing(self) -> int:
        return self.missing_start + self.missing_inside + self.missing_end

    def as_dict(self) -> dict:
        return {
            "received": self.received,
            "first_k": self.first_k,
            "last_k": self.last_k,
            "missing_start": self.missing_start,
            "missing_inside": self.missing_inside,
            "off_grid": self.off_grid,
            "missing_end": self.missing_end,
        }

    def describe(self, period: float) -> str:
        if self.received == 0:
            return "nothing received"
        parts = []
        if self.missing_start:
            parts.append(f"{self.missing_start} missing at the start (first sample t = {self.first_k * period:.3f} s)")
        if self.missing_inside:
            parts.append(f"{self.missing_inside} missing inside")
        if self.missing_end:
            parts.append(f"{self.missing_end} missing at the end (last sample t = {self.last_k * period:.3f} s)")
        return ", ".join(parts) or "complete"


def grid_gaps(ks: Iterable[int], from_zero: bool, off_grid: int = 0, end_k: int | None = None) -> Gaps:
    """Gaps of a set of grid indices (duplicates count once); ``end_k``: the run's last sample, if known."""
    distinct = set(ks)
    if not distinct:
        return Gaps(0, None, None, 0, 0, off_grid)
    first, last = min(distinct), max(distinct)
    start = first if from_zero and first > 0 else 0
    end = end_k - last if end_k is not None and end_k > last else 0
    return Gaps(len(distinct), first, last, start, (last - first + 1) - len(distinct), off_grid, end)


MAX_JUMP_SAMPLES = 10_000_000
"""A stamp more samples than this ahead of the newest (hours at 1 kHz) is off the grid: a stamp of another
clock (the system clock's 1.8e18 ns in a run on simulated time) must not grow the bitmap to its index."""


@dataclass
class GridCoverage:
    """Grid samples received on one topic (a bitmap: one byte per sample, grown as needed).

    ``from_zero``: the grid starts at stamp 0 (the plant's simulated time); otherwise at the first
    sample received (the system clock of a hardware robot)."""

    period_ns: int
    from_zero: bool = True
    seen: bytearray = field(default_factory=bytearray)
    received: int = 0
    off_grid: int = 0
    origin: int | None = None
    tolerance_ns: int = 1
    newest: int | None = None
    """Index (from ``origin``) of the latest sample received."""

    def add(self, stamp_ns: int) -> None:
        k, rest = divmod(stamp_ns, self.period_ns)
        if rest > self.period_ns - self.tolerance_ns:
            k, rest = k + 1, rest - self.period_ns
        if abs(rest) > self.tolerance_ns:
            self.off_grid += 1
            return
        if self.origin is None:
            self.origin = 0 if self.from_zero else k
        k -= self.origin
        if k < 0 or k > (self.newest or 0) + MAX_JUMP_SAMPLES:  # before the grid, or another clock's stamp
            self.off_grid += 1
            return
        if k >= len(self.seen):
            self.seen.extend(bytes(max(k + 1 - len(self.seen), len(self.seen))))
        if not self.seen[k]:
            self.seen[k] = 1
            self.received += 1
            if self.newest is None or k > self.newest:
                self.newest = k

    def last_k(self) -> int | None:
        """Grid index (from stamp 0) of the latest sample received (None before any)."""
        return None if self.newest is None else self.newest + (self.origin or 0)

    def gaps(self, end_k: int | None = None) -> Gaps:
        """``end_k``: the run's last grid index from stamp 0 (samples after this topic's last count as missing)."""
        ks = [k for k, hit in enumerate(self.seen) if hit]
        end = None if end_k is None else end_k - (self.origin or 0)
        return grid_gaps(ks, self.from_zero, self.off_grid, end)
