"""The report's runs of the offline core: paper defaults, drops, and a controller replayed over a log."""

from __future__ import annotations

import math

import numpy as np

from hopper_controller.controller import HopperController
from hopper_msgs.types import RobotState, ToeReference

from ..closed_loop import RunLog, simulate
from ..config import DEFAULT_PARAMS_FILE, RunConfig, load_config


def base_config() -> RunConfig:
    """The paper defaults of ``config/hopper.yaml`` (the report never reads a user's file)."""

    return load_config(DEFAULT_PARAMS_FILE if DEFAULT_PARAMS_FILE.exists() else None)


def run(cfg: RunConfig, **values: object) -> tuple[RunConfig, RunLog]:
    """``cfg`` with dotted parameters changed (``run(cfg, **{"alpha.f_lim": 80})``), simulated."""
    cfg = cfg.with_values(values)
    return cfg, simulate(cfg)


def drop_values(cfg: RunConfig, h: float, mode: str, delay: int = 0, rate: float = 1000.0, **values: object):
    """The parameters of :func:`drop` (dotted names)."""
    duration = math.sqrt(2.0 * h / cfg.scenario.g) + 0.8
    return {
        "scenario.name": "drop",
        "scenario.drop_height": h,
        "controller.mode": mode,
        "timing.command_delay_samples": delay,
        "timing.control_rate_hz": rate,
        "sim.duration": duration,
        **values,
    }


def drop(cfg: RunConfig, h: float, mode: str, delay: int = 0, rate: float = 1000.0, **values: object):
    """A drop from toe height ``h``, long enough for the landing to end (touchdown + 0.8 s)."""
    return run(cfg, **drop_values(cfg, h, mode, delay, rate, **values))


def replay_states(log: RunLog, cfg: RunConfig) -> tuple[list, np.ndarray]:
    """Step a fresh controller through the logged samples: the mode's internal state per sample, and
    the motor force it computes (equal to ``log.f_motor``: the controller is a function of its inputs)."""
    ctrl = HopperController(cfg.controller_config())
    states, f_motor = [], np.empty(len(log.t))
    for k in range(len(log.t)):
        st = RobotState(log.t[k], log.z_b[k], log.v_b[k], log.z_t[k], log.v_t[k], log.f_contact[k])
        f_motor[k] = ctrl.step(st, ToeReference(log.t[k], log.z_ref[k], log.v_ref[k])).f_motor
        states.append(ctrl.last_state)
    return states, f_motor
