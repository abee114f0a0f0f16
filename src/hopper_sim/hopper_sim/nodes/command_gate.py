"""What the plant accepts as a motor command (ROS-free): finite values only, fresh by their stamp.

Realtime watchdog: the force held over the period starting at t is the newest valid command if it
was computed from a sample no older than ``timeout`` (t - stamp <= timeout), else 0 N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

STAMP_RESOLUTION = 0.5e-9
"""Stamps are whole nanoseconds: an age of exactly ``timeout`` is not stale despite float rounding."""


@dataclass
class CommandGate:
    timeout: float
    """Seconds of robot time a command stays valid after the sample it was computed from."""
    refused: int = 0
    """Commands refused because they were NaN or infinite (they never reach the physics)."""
    force: float = 0.0
    stamp: float = -math.inf

    def offer(self, stamp: float, f_motor: float) -> bool:
        """Take a command; False (and counted) if it is not finite, False if older than the held one."""
        if not math.isfinite(f_motor):
            self.refused += 1
            return False
        if stamp < self.stamp:
            return False
        self.force, self.stamp = f_motor, stamp
        return True

    def stale(self, t: float) -> bool:
        """Whether the held command is too old to be applied over the period starting at ``t``."""
        return t - self.stamp > self.timeout + STAMP_RESOLUTION

    def force_at(self, t: float) -> float:
        """The motor force for the period starting at ``t`` (0 N when stale)."""
        return 0.0 if self.stale(t) else self.force
