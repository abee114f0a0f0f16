"""The drop landing: closed forms, and the force-limiting check on the sampled signals (ROS-free).

Closed forms (robot of mass M = m_b + m_t released at rest from toe height h):

* touchdown speed v_td = sqrt(2 g h); ground force at the touchdown instant R_g v_td (the spring is
  not yet indented, Eq. 12 with the paper's contact law): the floor no motor command can lower;
* momentum balance with the ground force held at F_lim after touchdown: the robot stops after
  t_s = M v_td / (F_lim - M g); the toe is stopped at once, so the body carries M v_td and moves
  s = M^2 v_td^2 / (2 m_b (F_lim - M g)) (the stroke needed); the stroke available is L_b - Z_bls.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from ..closed_loop import RunLog
from ..config import RunConfig
from .metrics import CONTACT_TOL_M, controlled_window, run_metrics

BAND = 0.10
"""The force-limiting target: F_lim +/- 10 % from touchdown + 10 ms until the body stops."""
REST_TOL = 1e-3
"""|v_b|, |v_t| (m/s) below which the robot counts as at rest at the end of a drop run."""


def limits(cfg: RunConfig) -> tuple[float, float, float]:
    r = cfg.robot
    return r.z_bls, r.z_bus, r.z_tus


@dataclass(frozen=True)
class DropPrediction:
    """Closed forms of the module docstring for one drop."""

    v_td: float
    floor_n: float
    stroke_needed_m: float
    stroke_available_m: float
    stop_time_s: float

    @property
    def feasible(self) -> bool:
        """Enough stroke for F_lim (and F_lim above the weight); the floor is reported separately."""
        return self.stroke_needed_m < self.stroke_available_m


def predict_drop(cfg: RunConfig, h: float, f_lim: float) -> DropPrediction:
    r, g = cfg.robot, cfg.scenario.g
    m = r.m_b + r.m_t
    v = math.sqrt(2.0 * g * h)
    net = f_lim - m * g
    stroke = m * m * v * v / (2.0 * r.m_b * net) if net > 0.0 else math.inf
    t_s = m * v / net if net > 0.0 else math.inf
    return DropPrediction(v, r.r_g * v, stroke, r.l_b - r.z_bls, t_s)


@dataclass(frozen=True)
class LandingCheck:
    """The first landing of a drop run, measured on the sampled signals (what a user's sensors give)."""

    touchdown_s: float
    touchdown_peak_n: float
    """Largest ground force inside the first 10 ms (in-period peak: touchdown jump included)."""
    window_min_n: float | None
    window_max_n: float | None
    """Min / max sampled ground force from touchdown + 10 ms until the body stops (None: no window)."""
    body_stopped_after_s: float | None
    stroke_used_m: float
    limiter_hit: bool
    at_rest: bool
    """At the end: |v_b|, |v_t| < REST_TOL, toe on the ground, force = weight within 1 N, no limiter."""

    def in_band(self, f_lim: float) -> bool:
        if self.window_min_n is None or self.window_max_n is None:
            return False
        return (1 - BAND) * f_lim <= self.window_min_n and self.window_max_n <= (1 + BAND) * f_lim

    def target_met(self, f_lim: float) -> bool:
        return self.in_band(f_lim) and not self.limiter_hit and self.at_rest


def landing_window(log: RunLog) -> tuple[int, int, int] | None:
    """(touchdown, window start, body-stop) sample indices, as metrics.py defines them."""
    contact = np.flatnonzero(log.z_t <= CONTACT_TOL_M)
    if contact.size == 0:
        return None
    td = int(contact[0])
    start, stop = controlled_window(log.v_b, td, len(log.t), float(log.t[1] - log.t[0]))
    return td, start, stop


def check_landing(log: RunLog, cfg: RunConfig) -> LandingCheck:
    win = landing_window(log)
    if win is None:
        raise ValueError("the run has no touchdown")
    td, start, stop = win
    window = log.f_contact[start:stop]
    r, g = cfg.robot, cfg.scenario.g
    weight = (r.m_b + r.m_t) * g
    rest = (
        abs(log.v_b[-1]) < REST_TOL
        and abs(log.v_t[-1]) < REST_TOL
        and log.z_t[-1] <= 0.0
        and abs(log.f_contact[-1] - weight) < 1.0
    )
    hit = bool(run_metrics(vars(log), "drop", limits(cfg)).limiter_hit or log.limiter.any())
    return LandingCheck(
        touchdown_s=float(log.t[td]),
        touchdown_peak_n=float(log.f_peak[td:start].max()),
        window_min_n=float(window.min()) if window.size else None,
        window_max_n=float(window.max()) if window.size else None,
        body_stopped_after_s=float(log.t[stop] - log.t[td]) if stop < len(log.t) else None,
        stroke_used_m=float(log.z_b[td] - log.z_b[td:].min()),
        limiter_hit=hit,
        at_rest=bool(rest and not hit),
    )


CHECK_COLUMNS = tuple(f"check.{f.name}" for f in fields(LandingCheck))
"""Study columns of :func:`landing_check_columns`."""


def landing_check_columns(log: RunLog, cfg: RunConfig) -> dict:
    """:func:`check_landing` as study columns (``extra`` of :func:`hopper_sim.sweep.run_study`)."""
    return {f"check.{k}": v for k, v in asdict(check_landing(log, cfg)).items()}


def force_limit_extra(log: RunLog, cfg: RunConfig) -> dict:
    """Drop metrics beyond metrics.py (``Metrics.extra`` keys): the window minimum and the shortfall."""
    c = check_landing(log, cfg)
    f_lim = cfg.alpha.f_lim
    p = predict_drop(cfg, cfg.scenario.drop_height, f_lim)
    return {
        "landing_force_min_N": c.window_min_n,
        "touchdown_peak_N": c.touchdown_peak_n,
        "touchdown_floor_N": p.floor_n,
        "floor_above_f_lim": p.floor_n > f_lim,
        "stroke_needed_m": p.stroke_needed_m,
        "stroke_available_m": p.stroke_available_m,
        "in_band": c.in_band(f_lim),
        "at_rest": c.at_rest,
        "target_met": c.target_met(f_lim),
    }
