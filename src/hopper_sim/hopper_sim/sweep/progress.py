"""Progress of a study: a tqdm bar on a terminal, a few plain lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Runs done, rate and time left. On a terminal (stderr) a tqdm bar; otherwise at most three plain
    lines (at 25, 50 and 75 %), so logs of batch jobs stay short. ``enabled=False``: silent."""

    def __init__(self, total: int, initial: int = 0, enabled: bool = True, stream: TextIO | None = None):
        self.total, self.done = total, initial
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and total > initial
        self._bar = None
        self._start = time.monotonic()
        self._initial = initial
        self._next_mark = 0.25
        if self.enabled and _is_tty(self.stream):
            try:
                from tqdm import tqdm
            except ImportError:  # an installation without tqdm: the plain lines
                return
            self._bar = tqdm(total=total, initial=initial, unit="run", file=self.stream, dynamic_ncols=True,
                             smoothing=0.1, desc="sweep")

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(n)
            return
        while self.total and self.done / self.total >= self._next_mark and self._next_mark < 1.0:
            self._line()
            self._next_mark += 0.25

    def _line(self) -> None:
        elapsed = time.monotonic() - self._start
        new = self.done - self._initial
        rate = new / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        print(f"sweep: {self.done}/{self.total} runs ({100 * self.done / self.total:.0f} %), {rate:.0f} runs/s, "
              f"{left:.0f} s left", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _is_tty(stream: TextIO) -> bool:
    try:
        return stream.isatty() and sys.stdout.isatty()
    except (AttributeError, ValueError):
        return False
