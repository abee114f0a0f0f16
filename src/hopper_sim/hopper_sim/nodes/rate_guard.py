"""Whether the realtime loop still controls the robot at a rate the control law is stable at (ROS-free).

A loop that falls behind a robot with its own clock (a real board; the emulator's free clock) answers
fewer of its samples: the motor holds each command longer, which is control at a lower rate. At the
paper's gains a lower rate is unstable (``hopper_controller.stability``: with one sample of delay the
minimum stable rate is 737 Hz, at 1 kHz two samples of delay are already unstable), and the watchdog does
not see it: every command is fresh enough. :class:`RateGuard` counts the distinct commands applied per
second of robot time over a sliding window and reports when that falls below ``min_share`` of the
configured control rate. Periods without a valid command (the watchdog's 0 N) restart the window: they
are the watchdog's, and a restarted controller may take over.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

EPS = 1e-9
"""Robot times are sums of periods: a window boundary within this is on it."""
DEFAULT_MIN_SHARE = 0.75
"""At the paper's 1 kHz: 750 Hz, just above the pre-flight's 737 Hz minimum with one sample of delay."""


@dataclass
class RateGuard:
    rate_hz: float
    """The configured control rate."""
    min_share: float = DEFAULT_MIN_SHARE
    window: float = 0.1
    """Seconds of robot time the rate is measured over."""
    changes: deque = field(default_factory=deque)
    """Robot times at which a new command began to be applied, within the window."""
    since: float | None = None
    """Robot time from which the window is being filled (None: no valid command yet)."""
    last_stamp: float | None = None
    low: int = 0
    """Windows (counted per period) that were below the minimum."""

    @property
    def min_rate_hz(self) -> float:
        return self.min_share * self.rate_hz

    def observe(self, t: float, command_stamp: float | None) -> float | None:
        """The period starting at robot time ``t`` applies the command of sample ``command_stamp`` (None: no
        valid command, 0 N). Returns the measured rate (Hz) if a full window is below the minimum, else None."""
        if command_stamp is None:
            self.changes.clear()
            self.since = self.last_stamp = None
            return None
        if self.since is None:
            self.since = t
        if command_stamp != self.last_stamp:
            self.changes.append(t)
            self.last_stamp = command_stamp
        while self.changes and self.changes[0] <= t - self.window + EPS:
            self.changes.popleft()
        if t - self.since < self.window - EPS:
            return None
        rate = len(self.changes) / self.window
        if rate < self.min_rate_hz:
            self.low += 1
            return rate
        return None
