"""Metrics of a run, from the sampled signals only (so a bag and the offline core give the same).

Phases follow Table 2: touchdown (toe reaches the ground, z_t <= ``CONTACT_TOL_M``), bottom (body stops
falling), lift-off (toe leaves the ground). Contacts separated by less than ``MIN_FLIGHT_S`` count as one
landing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field

import numpy as np

MIN_FLIGHT_S = 0.02
CONTACT_TOL_M = 1e-9
"""The toe counts as on the ground at z_t <= this (m): the hop starts the toe on the Eq. 26 reference,
whose sin(pi) rounds to 1.2e-16, so z_t(0) = 5e-17 m with v_t = -2.5 m/s; that sample is touchdown."""
CONTROL_DELAY_S = 0.010
"""The controlled part of a landing starts this long after touchdown (the impact transient before it
is set by the ground damper and the touchdown speed, not by the controller)."""


@dataclass
class Landing:
    """One landing: indices are samples of the run."""

    touchdown_s: float
    liftoff_s: float | None
    peak_n: float
    """Largest sampled ground force during the contact."""
    controlled_max_n: float | None
    """Largest ground force from touchdown + 10 ms until the body stops falling (or lift-off)."""
    body_stopped_s: float | None


@dataclass
class Metrics:
    landings: list[Landing]
    alpha_min: float
    toe_rms_m: float
    toe_rms_flight_m: float
    hop_apex_m: list[float]
    body_apex_m: list[float]
    limiter_hit: bool
    extra: dict = field(default_factory=dict)

    def to_json(self, params: Mapping[str, object]) -> dict:
        """The ``--metrics-json`` document."""
        doc = {
            "landing_peaks_N": [lg.peak_n for lg in self.landings],
            "landing_controlled_max_N": [lg.controlled_max_n for lg in self.landings],
            "touchdowns_s": [lg.touchdown_s for lg in self.landings],
            "alpha_min": self.alpha_min,
            "toe_rms_m": self.toe_rms_m,
            "toe_rms_flight_m": self.toe_rms_flight_m,
            "hop_apex_m": self.hop_apex_m,
            "body_apex_m": self.body_apex_m,
            "limiter_hit": self.limiter_hit,
            "landings": [asdict(lg) for lg in self.landings],
        }
        doc.update(self.extra)
        doc["params"] = dict(params)
        return doc


def _episodes(mask: np.ndarray, min_gap: int) -> list[tuple[int, int]]:
    """(start, stop) index pairs of runs of True, merging gaps shorter than ``min_gap`` samples."""
    idx = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    runs = list(zip(idx[::2], idx[1::2], strict=True))
    merged: list[tuple[int, int]] = []
    for s, e in runs:
        if merged and s - merged[-1][1] < min_gap:
            merged[-1] = (merged[-1][0], e)
        else:
            merged.append((s, e))
    return merged


def controlled_window(v_b: np.ndarray, touchdown: int, end: int, dt: float) -> tuple[int, int]:
    """(start, stop) sample indices of the controlled part of a landing: from touchdown +
    ``CONTROL_DELAY_S`` to the first sample where the body no longer falls (v_b >= 0), or ``end``."""
    start = touchdown + int(round(CONTROL_DELAY_S / dt))
    stop = start
    while stop < end and v_b[stop] < 0.0:
        stop += 1
    return start, stop


def compute_metrics(
    t: np.ndarray,
    z_b: np.ndarray,
    v_b: np.ndarray,
    z_t: np.ndarray,
    f_contact: np.ndarray,
    z_ref: np.ndarray,
    alpha: np.ndarray,
    limits: tuple[float, float, float],
) -> Metrics:
    """Per-landing forces, alpha minimum, toe tracking error, apexes; ``limits`` = (z_bls, z_bus, z_tus)."""
    t = np.asarray(t)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    contact = np.asarray(z_t) <= CONTACT_TOL_M
    contacts = _episodes(contact, max(1, int(round(MIN_FLIGHT_S / dt))))
    landings = []
    for s, e in contacts:
        lift = t[e] if e < len(t) else None
        start, stop = controlled_window(v_b, s, e, dt)
        stopped = t[stop] if stop < e and start < e else None
        window = f_contact[start : max(stop, start + 1)] if start < e else np.empty(0)
        landings.append(
            Landing(
                touchdown_s=float(t[s]),
                liftoff_s=None if lift is None else float(lift),
                peak_n=float(np.max(f_contact[s:e])),
                controlled_max_n=float(window.max()) if window.size else None,
                body_stopped_s=None if stopped is None else float(stopped),
            )
        )
    flights = _episodes(~contact, 1)
    hop_apex, body_apex = [], []
    for s, e in flights:
        if s == 0 or e >= len(t):
            continue  # only complete flights (lift-off and touchdown inside the run)
        hop_apex.append(float(np.max(z_t[s:e])))
        body_apex.append(float(np.max(z_b[s:e])))
    err = np.asarray(z_t) - np.asarray(z_ref)
    flying = np.asarray(z_ref) > 0.0
    z_bls, z_bus, z_tus = limits
    hit = bool(np.any(z_b <= z_bls) or np.any(z_b >= z_bus) or np.any(z_t >= z_tus))
    return Metrics(
        landings=landings,
        alpha_min=float(np.min(alpha)),
        toe_rms_m=float(np.sqrt(np.mean(err**2))),
        toe_rms_flight_m=float(np.sqrt(np.mean(err[flying] ** 2))) if flying.any() else 0.0,
        hop_apex_m=hop_apex,
        body_apex_m=body_apex,
        limiter_hit=hit,
    )


def format_table(m: Metrics, title: str = "") -> str:
    """The metrics table printed by ``hopper sim`` and ``hopper analyze``."""
    lines = [title] if title else []
    lines.append(f"{'landing':>7} {'touchdown s':>11} {'peak N':>8} {'controlled max N':>16} {'body stopped s':>14}")
    for i, lg in enumerate(m.landings, 1):
        ctl = "-" if lg.controlled_max_n is None else f"{lg.controlled_max_n:.1f}"
        stp = "-" if lg.body_stopped_s is None else f"{lg.body_stopped_s:.3f}"
        lines.append(f"{i:>7} {lg.touchdown_s:>11.3f} {lg.peak_n:>8.1f} {ctl:>16} {stp:>14}")
    apex = ", ".join(f"{a:.3f}" for a in m.hop_apex_m) or "-"
    lines += [
        f"alpha min          {m.alpha_min:.4f}",
        f"toe RMS error      {m.toe_rms_m * 1000:.2f} mm (in flight {m.toe_rms_flight_m * 1000:.2f} mm)",
        f"hop apex (toe)     {apex} m",
        f"limiter hit        {'yes' if m.limiter_hit else 'no'}",
    ]
    lines += [f"{k:<19} {_fmt(v)}" for k, v in m.extra.items()]
    return "\n".join(lines)


def run_metrics(signals: Mapping[str, np.ndarray], scenario: str, limits: tuple[float, float, float]) -> Metrics:
    """:func:`compute_metrics` on a mapping of signals (a :class:`RunLog`'s fields or a bag's), plus
    for the drop scenario the first landing's ``landing_force_max_N``, ``body_stopped_s``."""
    s = signals
    m = compute_metrics(s["t"], s["z_b"], s["v_b"], s["z_t"], s["f_contact"], s["z_ref"], s["alpha"], limits)
    if scenario == "drop":
        first = m.landings[0] if m.landings else None
        m.extra["landing_force_max_N"] = None if first is None else first.controlled_max_n
        m.extra["body_stopped_s"] = None if first is None else first.body_stopped_s
    return m


def _fmt(value: object) -> str:
    if isinstance(value, bool) or value is None:
        return {True: "yes", False: "no", None: "-"}[value]
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)
