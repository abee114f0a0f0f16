"""A recorded run as the offline core's types: its :class:`RunConfig` and a :class:`RunLog` of its samples."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..bag.gaps import Gaps, grid_gaps
from ..bag.reader import BagRun
from ..closed_loop import RunLog
from ..config import SCHEMA, RunConfig

SIMULATED_TIME_LIMIT_S = 1e6
"""Stamps below this are the plant's simulated time (it starts at 0); above, the system clock."""


def sample_gaps(run: BagRun, cfg: RunConfig) -> Gaps:
    """The complete samples of the bag on the grid k T: how many, and how many are missing (at the start
    too, when the run is in simulated time, which starts at 0). On the system clock the grid starts at the
    first sample (the stamps are device periods shifted by an arbitrary part of a period). A lockstep run
    whose bag says so has ``sim.duration`` of samples: the ones missing at its end count too."""
    t = run.signals["t"]
    if len(t) == 0:
        return grid_gaps([], True)
    simulated = bool(t[0] < SIMULATED_TIME_LIMIT_S)
    ks = np.rint((t if simulated else t - t[0]) / cfg.timing.period).astype(np.int64)
    lockstep = simulated and run.params.get("node.mode") == "lockstep" and "sim.duration" in run.params
    end_k = round(cfg.sim.duration * cfg.timing.control_rate_hz) - 1 if lockstep else None
    return grid_gaps(ks.tolist(), from_zero=simulated, end_k=end_k)


def run_config(params: dict[str, Any]) -> tuple[RunConfig, list[str]]:
    """The run's :class:`~hopper_sim.config.RunConfig` from the bag's parameters (unknown keys ignored:
    a bag from an older or newer version), and the keys that were missing (defaults used)."""
    known = set(SCHEMA.names())
    values = {k: v for k, v in params.items() if k in known}
    return RunConfig(**SCHEMA.build(values)), sorted(known - set(values))


def run_log(run: BagRun, cfg: RunConfig) -> RunLog:
    """A :class:`~hopper_sim.closed_loop.RunLog` of the bag's samples (for the figures).

    From the bag: every sampled signal; ``f_applied`` from ``plant/applied_force`` if recorded, else
    the command delayed by ``timing.command_delay_samples``. Not observable from samples (set from
    them): ``f_peak`` = |f_contact|, ``limiter`` = the sampled heights beyond the limiter heights.
    """
    s = run.signals
    n = len(s["t"])
    f_motor = s.get("f_motor", np.zeros(n))
    if "f_applied" in s:
        applied = s["f_applied"]
    else:
        d = cfg.timing.command_delay_samples
        applied = np.concatenate((np.zeros(d), f_motor[: n - d])) if d else f_motor.copy()
    r = cfg.robot
    limiter = (s["z_b"] <= r.z_bls) | (s["z_b"] >= r.z_bus) | (s["z_t"] >= r.z_tus)
    return RunLog(
        t=s["t"], z_b=s["z_b"], v_b=s["v_b"], z_t=s["z_t"], v_t=s["v_t"], f_contact=s["f_contact"],
        z_ref=s["z_ref"], v_ref=s.get("v_ref", np.gradient(s["z_ref"], s["t"])), f_motor=f_motor,
        alpha=s["alpha"], f_applied=applied, f_peak=np.abs(s["f_contact"]), limiter=limiter,
    )
