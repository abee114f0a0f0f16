"""A deadline-driven periodic loop, run by the spin loop of :func:`hopper_msgs.ros.runtime.run_node`.

An rclpy wall timer at 1 kHz in a Python executor fires late and in bursts (the executor rebuilds its
wait set for every callback); the node's own loop keeps its period better: the spin loop waits for
DDS work only until the next deadline, then calls the loop's callback. A call that comes so late that
the next deadline has passed too does not make the loop burst to catch up (periods of no length, for
a real robot): the deadlines it missed are skipped and counted, and the grid of deadlines is kept.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class PacedLoop:
    """``callback`` every ``period`` wall seconds (monotonic clock), while started."""

    def __init__(self, period: float, callback: Callable[[], None], clock: Callable[[], float] = time.monotonic):
        self.period = period
        self.callback = callback
        self.clock = clock
        self.deadline: float | None = None
        self.skipped = 0
        """Deadlines skipped because the loop fell more than one period behind."""

    @property
    def running(self) -> bool:
        return self.deadline is not None

    def start(self) -> None:
        self.deadline = self.clock() + self.period

    def stop(self) -> None:
        self.deadline = None

    def wait(self, now: float) -> float | None:
        """Seconds until the next deadline (0 if due), None when stopped."""
        return None if self.deadline is None else max(0.0, self.deadline - now)

    def run_due(self, now: float) -> bool:
        """Call the callback if its deadline has come; True if it ran."""
        if self.deadline is None or now < self.deadline:
            return False
        self.deadline += self.period
        if self.deadline <= now:  # the next deadline has passed too: skip to the first one still ahead
            missed = int((now - self.deadline) // self.period) + 1
            self.skipped += missed
            self.deadline += missed * self.period
        self.callback()
        return True
