"""The device emulator's ground truth (its ``emulator.truth`` npz) as samples for a bag (ROS-free).

One sample per device period after the release, stamped as the hopper_hw driver stamps the state it
estimates from that period's frame; the stamps and what goes into the bag: :mod:`hopper_sim.bag.truth`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hopper_hardware.protocol import Status

from ..bag.truth import SIGNALS


@dataclass
class TruthSamples:
    """The truth of the released robot, one entry per device period, on the host's stamps."""

    signals: dict[str, np.ndarray]
    """``t`` (stamp, s) and :data:`SIGNALS`."""
    summary: dict
    """What goes into ``custom_data`` :data:`TRUTH_KEY`."""


def load_truth(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of an ``emulator.truth`` npz."""
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def stamp_offset(truth: Mapping[str, np.ndarray]) -> float:
    """Seconds to add to device time to get the driver's host stamp (module docstring)."""
    return float(np.min(truth["t_sent"] - truth["t_dev"]) + float(truth["clock_offset"]))


def truth_samples(truth: Mapping[str, np.ndarray], stamp: str = "host") -> TruthSamples:
    """The released robot's truth, first frame of each device period, stamped as ``hardware.stamp`` says."""
    missing = [k for k in ("t_dev", "t_sent", "clock_offset", "released", "status", "limiter", "f_peak", *SIGNALS)
               if k not in truth]
    if missing:
        raise ValueError(f"not a truth file of this emulator version (no {', '.join(missing)})")
    released = np.flatnonzero(np.asarray(truth["released"]) > 0)
    t_dev = np.asarray(truth["t_dev"])[released]
    _, first = np.unique(t_dev, return_index=True)
    idx = released[np.sort(first)]
    offset = stamp_offset(truth) if stamp == "host" else 0.0
    on = idx[(np.asarray(truth["status"])[idx].astype(np.int64) & int(Status.ENABLED)) > 0]  # the motor enabled
    signals = {"t": np.asarray(truth["t_dev"])[idx] + offset}
    signals |= {name: np.asarray(truth[name])[idx].astype(float) for name in SIGNALS}
    summary = {
        "source": "device emulator (hopper_sim.emulator), emulator.truth",
        "samples": int(len(idx)),
        "stamp": stamp,
        "stamp_offset_s": offset,
        "limiter_hit_enabled": bool(np.any(np.asarray(truth["limiter"])[on] > 0)),
        "peak_force_enabled_n": float(np.max(truth["f_peak"][on])) if len(on) else None,
        "limiter_hit": bool(np.any(np.asarray(truth["limiter"])[idx] > 0)),
        "frames_built": int(len(truth["t_dev"])),
        "frames_dropped": int(np.size(truth.get("dropped", []))),
        "frames_corrupted": int(np.size(truth.get("corrupted", []))),
        "watchdog_trips": int(truth.get("watchdog_trips", 0)),
        "clock_overruns": int(truth.get("overruns", 0)),
    }
    return TruthSamples(signals, summary)


def summary_json(samples: TruthSamples) -> str:
    return json.dumps(samples.summary)
