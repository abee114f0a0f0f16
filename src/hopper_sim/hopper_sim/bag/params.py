"""Parameters of the recorder node (group ``bag`` of ``config/hopper.yaml``)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import ClassVar

from hopper_msgs.params import ParamError, ParamGroup, param

STORAGES = ("mcap", "sqlite3")


@dataclass(frozen=True)
class BagParams(ParamGroup):
    """What the recorder writes, where, and how often it makes the written part crash-safe."""

    PREFIX: ClassVar[str] = "bag"
    storage: str = param("mcap", "rosbag2 storage plugin: 'mcap' (default) or 'sqlite3'", choices=STORAGES)
    topics: str = param(
        "", "Comma-separated contract topics to record (relative names, e.g. 'toe/force'); empty: all"
    )
    topics_regex: str = param("", "Record only topics whose resolved name matches this regex; empty: no filter")
    flush_period: float = param(
        0.5, "Seconds between flushes to disk (what survives a SIGKILL, see hopper bag repair)", min=0.01, max=1.0
    )
    output: str = param("", "Bag directory to create; empty: bags/hopper_<UTC timestamp>")
    truth: str = param(
        "", "Ground truth of the device emulator (its emulator.truth npz), added to the bag when it closes as the"
        " truth/* topics (analysis only: no node publishes or reads them); empty: none."
        " hopper launch --emulate --record sets it"
    )

    def check(self) -> None:
        try:
            re.compile(self.topics_regex)
        except re.error as exc:
            raise ParamError(f"parameter 'bag.topics_regex': not a valid regex: {exc}") from None

    def topic_list(self) -> list[str]:
        return [t.strip() for t in self.topics.split(",") if t.strip()]
