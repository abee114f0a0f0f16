"""Offline closed loop: plant + reference + controller in one process, the nodes' sampling model.

Per control period k (the order the lockstep nodes follow over DDS):
plant sample at t_k -> reference at t_k -> controller -> command queued ``command_delay_samples``
periods -> plant holds the due command over [t_k, t_k+1) with its sub-steps.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, fields
from functools import partial

import numpy as np

from hopper_controller.controller import HopperController
from hopper_controller.reference import drop_reference, hop_reference, toe_reference
from hopper_msgs.params import ParamError
from hopper_msgs.types import ToeReference

from .config import RunConfig
from .physics.plant import HopperPlant, InitialState


def initial_state(cfg: RunConfig) -> InitialState:
    """Hop: toe on the Eq. 26 reference at t = 0 (the paper's initialisation); drop: at rest at the
    drop height. The body starts L_b above the toe, moving with it (the robot lands as one piece)."""
    if cfg.scenario.name == "drop":
        z_t, v_t = cfg.scenario.drop_height, 0.0
    else:
        ref = toe_reference(0.0, cfg.scenario, cfg.reference)
        z_t, v_t = ref.z, ref.v
    return InitialState(z_t=z_t, v_t=v_t, z_b=z_t + cfg.robot.l_b, v_b=v_t)


def make_plant(cfg: RunConfig) -> HopperPlant:
    return HopperPlant(cfg.robot, cfg.scenario.g, cfg.timing.period, cfg.sim.substeps, initial_state(cfg))


@dataclass
class RunLog:
    """Per-sample time series of a closed-loop run (index k is time t_k)."""

    t: np.ndarray
    z_b: np.ndarray
    v_b: np.ndarray
    z_t: np.ndarray
    v_t: np.ndarray
    f_contact: np.ndarray
    """Force sensor reading at t_k (N)."""
    z_ref: np.ndarray
    v_ref: np.ndarray
    f_motor: np.ndarray
    """Motor force commanded from sample k (N)."""
    alpha: np.ndarray
    f_applied: np.ndarray
    """Motor force the plant held over [t_k, t_k+1): the command of sample k - delay, saturated."""
    f_peak: np.ndarray
    """Largest |ground force| inside [t_k, t_k+1), touchdown jumps included (N)."""
    limiter: np.ndarray
    """Whether a limiter was engaged inside [t_k, t_k+1)."""

    def save(self, path: str) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in fields(self)})

    @classmethod
    def load(cls, path: str) -> RunLog:
        with np.load(path) as data:
            return cls(**{f.name: data[f.name] for f in fields(cls)})


SIGNALS = (
    "t",
    "z_b",
    "v_b",
    "z_t",
    "v_t",
    "f_contact",
    "z_ref",
    "v_ref",
    "f_motor",
    "alpha",
    "f_applied",
    "f_peak",
    "limiter",
)


def _reference_of(cfg: RunConfig) -> Callable[[float], ToeReference]:
    """:func:`toe_reference` of the run's scenario as a function of time (dispatched once)."""
    if cfg.scenario.name == "drop":
        return partial(drop_reference, scenario=cfg.scenario)
    return partial(hop_reference, ref=cfg.reference)


MAX_SAMPLES = 2_000_000
"""Longest run kept in memory (13 float columns, about 0.8 GB while it is built): 2000 s at 1 kHz."""


def sample_count(duration: float, rate_hz: float) -> int:
    """Control samples of a run; a run with none, or too many to hold in memory, is a :class:`ParamError`."""
    n = int(round(duration * rate_hz))
    if n < 1:
        raise ParamError(
            f"parameter 'sim.duration': {duration:g} s at timing.control_rate_hz {rate_hz:g} Hz gives no control sample"
        )
    if n > MAX_SAMPLES:
        raise ParamError(
            f"parameter 'sim.duration': {duration:g} s at {rate_hz:g} Hz is {n} samples; at most {MAX_SAMPLES} fit"
            " in memory (shorten the run or lower the rate)"
        )
    return n


def simulate(cfg: RunConfig, duration: float | None = None) -> RunLog:
    """Run the closed loop for ``duration`` (default ``sim.duration``) seconds of simulated time."""
    duration = cfg.sim.duration if duration is None else duration
    n = sample_count(duration, cfg.timing.control_rate_hz)
    plant = make_plant(cfg)
    ctrl = HopperController(cfg.controller_config())
    delay = cfg.timing.command_delay_samples
    queue = deque([0.0] * delay)
    flat: list[float] = []
    record = flat.extend
    sample, plant_step, ctrl_step = plant.sample, plant.step, ctrl.step
    reference = _reference_of(cfg)
    for _ in range(n):
        st = sample()
        ref = reference(st.t)
        out = ctrl_step(st, ref)
        if delay:
            queue.append(out.f_motor)
            applied = queue.popleft()
        else:
            applied = out.f_motor
        plant_step(applied)
        record(
            (
                st.t,
                st.z_b,
                st.v_b,
                st.z_t,
                st.v_t,
                st.f_contact,
                ref.z,
                ref.v,
                out.f_motor,
                out.alpha,
                plant.applied_force,
                plant.peak_force,
                plant.limiter_hit,
            )
        )
    table = np.fromiter(flat, dtype=float, count=len(flat)).reshape(n, len(SIGNALS))
    cols = {name: table[:, i].copy() for i, name in enumerate(SIGNALS)}
    cols["limiter"] = cols["limiter"].astype(bool)
    return RunLog(**cols)
