"""The paper's four claims and the force-limiting tables of ``docs/reproduction.md``, from fresh runs.

The document's prose is written by hand; each table (and each verdict line) sits between markers
``<!-- generated: NAME -->`` and ``<!-- /generated: NAME -->`` and is replaced with what
:func:`generate_blocks` computes from the offline loop (the same core the nodes run). The closed forms
of the drop landing are in :mod:`hopper_sim.analysis.landings`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..analysis.landings import CHECK_COLUMNS, LandingCheck, check_landing, landing_check_columns, limits, predict_drop
from ..analysis.metrics import run_metrics
from ..bondgraph.report import bondgraph_blocks
from ..closed_loop import RunLog
from ..config import RunConfig
from .markdown import _n, _table, _yes
from .runs import base_config, drop, drop_values, run

CONTINUOUS_RATE_HZ = 1e5
"""Control rate of the 'continuous' proxy for claim (4)."""
PAPER_PEAK_N = 107.0
"""The independent check's number for claim (1) (later landings, A = 0.2 m)."""
MODES = ("paper", "alpha_fixed", "force_limit")


def _hop_landing_peaks(log: RunLog, cfg: RunConfig) -> tuple[list[float], list[float], float, float]:
    """Per landing: sampled peak, in-period peak; share of stance samples with the body on its stop and
    body-stop impacts per landing."""
    m = run_metrics(vars(log), "hop", limits(cfg))
    in_period = []
    for lg in m.landings:
        s = int(np.searchsorted(log.t, lg.touchdown_s))
        e = len(log.t) if lg.liftoff_s is None else int(np.searchsorted(log.t, lg.liftoff_s))
        in_period.append(float(log.f_peak[s:e].max()))
    stance = log.z_t <= 0.0
    on = log.z_b <= cfg.robot.z_bls
    on_stop = float(np.mean(on[stance])) if stance.any() else 0.0
    impacts = int(np.count_nonzero(on[1:] & ~on[:-1]))
    return [lg.peak_n for lg in m.landings], in_period, on_stop, impacts / max(1, len(m.landings))


def claim1(cfg: RunConfig) -> dict[str, str]:
    """(1) periodic hopping, Table 3 gains: alpha ~ 1, later peaks ~107 N with or without alpha."""
    cases = [(mode, 1000.0, 5.0) for mode in MODES] + [("paper", CONTINUOUS_RATE_HZ, 2.1)]
    rows, later, stats = [], {}, {}
    for mode, rate, duration in cases:
        values = {"scenario.name": "hop", "controller.mode": mode, "sim.duration": duration}
        c, log = run(cfg, **values, **{"timing.control_rate_hz": rate})
        sampled, in_period, on_stop, impacts = _hop_landing_peaks(log, c)
        key = mode if rate == 1000.0 else "paper_fast"
        later[key] = float(np.mean(in_period[1:]))
        stats[key] = (float(log.alpha.min()), on_stop, impacts)
        rows.append(
            [
                f"{mode} @ {rate / 1000:g} kHz",
                f"{stats[key][0]:.4f}",
                ", ".join(f"{x:.1f}" for x in sampled),
                ", ".join(f"{x:.1f}" for x in in_period),
                f"{later[key]:.1f}",
                f"{100 * on_stop:.0f} %",
                f"{impacts:.1f}",
            ]
        )
    header = ["run", "alpha min", "landing peaks N (sampled)", "in-period peaks N", "later mean N",
              "stance on stop", "stop impacts per hop"]
    return {"claim1": _table(header, rows), "claim1_verdict": _claim1_verdict(later, stats)}


def _claim1_verdict(later: dict[str, float], stats: dict[str, tuple[float, float, float]]) -> str:
    alpha_min, on_stop, impacts = stats["paper"]
    diff = abs(later["paper"] - later["alpha_fixed"]) / later["alpha_fixed"]
    fast_near = abs(later["paper_fast"] - PAPER_PEAK_N) / PAPER_PEAK_N < 0.05
    parts = [
        f"alpha barely leaves 1: **{'verified' if alpha_min > 0.95 else 'refuted'}** (min {alpha_min:.3f});",
        f"same peaks with or without alpha modulation: **{'verified' if diff < 0.05 else 'refuted'}** "
        f"({later['paper']:.1f} N vs {later['alpha_fixed']:.1f} N, {100 * diff:.1f} % apart);",
        f"about {PAPER_PEAK_N:.0f} N: **{'verified' if fast_near else 'not reproduced'} for a fast controller** "
        f"({later['paper_fast']:.1f} N at 100 kHz), {later['paper']:.1f} N at 1 kHz (claim 4);",
        f"the body rests on its lower stop: **{'verified' if on_stop > 0.5 else 'refuted as worded'}**: it "
        f"{'rests' if on_stop > 0.5 else 'bounces off'} its spring-damper stop ({impacts:.1f} impacts per hop, "
        f"on it {100 * on_stop:.0f} % of the stance); the conclusion holds: with 1 - alpha <= "
        f"{1 - alpha_min:.3f} the body term (1 - alpha) v_b of Eq. 18 has no lever.",
    ]
    return "\n".join(f"- {p}" for p in parts)


def claim2(cfg: RunConfig) -> dict[str, str]:
    """(2) drops of 0.1-0.5 m: Eq. 25 behaves like alpha = 1, the body falls onto its stop."""
    rows, like, hits, amin = [], True, True, 1.0
    for h in (0.1, 0.2, 0.3, 0.5):
        cp, lp = drop(cfg, h, "paper")
        _, la = drop(cfg, h, "alpha_fixed")
        on = (lp.z_b <= cp.robot.z_bls) | (la.z_b <= cp.robot.z_bls)
        first = int(np.argmax(on)) if on.any() else len(lp.t)
        dz = float(np.max(np.abs(lp.z_b[:first] - la.z_b[:first])))
        hit_p, hit_a = check_landing(lp, cp).limiter_hit, check_landing(la, cp).limiter_hit
        like &= dz < 0.005
        hits &= hit_p and hit_a
        amin = min(amin, float(lp.alpha.min()))
        rows.append(
            [
                f"{h:.2f}",
                f"{float(lp.alpha.min()):.4f}",
                f"{float(lp.f_peak.max()):.1f}",
                f"{float(la.f_peak.max()):.1f}",
                f"{1000 * dz:.2f}",
                _yes(hit_p),
                _yes(hit_a),
                _n(float(lp.t[first]) if first < len(lp.t) else None, 3),
            ]
        )
    header = [
        "drop h m",
        "alpha min",
        "peak N (Eq. 25)",
        "peak N (alpha=1)",
        "max body diff before the stop mm",
        "stop hit (Eq. 25)",
        "stop hit (alpha=1)",
        "body on stop at s",
    ]
    verdict = (
        f"**{'Verified' if like and hits else 'Refuted'}.** alpha >= {amin:.3f}; until the body reaches its stop "
        f"the Eq. 25 and alpha = 1 body trajectories {'agree within 5 mm' if like else 'differ by more than 5 mm'}; "
        f"the body {'hits its lower stop in every drop' if hits else 'does not always reach its stop'}."
    )
    return {"claim2": _table(header, rows), "claim2_verdict": verdict}


def claim3(cfg: RunConfig) -> dict[str, str]:
    """(3) the touchdown floor R_g |v_td| for every controller."""
    rows, ok = [], True
    for h in (0.05, 0.08, 0.2, 0.5):
        p = predict_drop(cfg, h, cfg.alpha.f_lim)
        cells = [f"{h:.2f}", f"{p.v_td:.3f}", f"{p.floor_n:.1f}"]
        for mode in MODES:
            _, log = drop(cfg, h, mode, delay=1)
            td = int(np.flatnonzero(log.z_t <= 0.0)[0])
            peak = float(log.f_peak[td - 1 : td + 1].max())
            ok &= peak >= p.floor_n * (1 - 1e-9)
            cells.append(f"{peak:.1f}")
        rows.append(cells)
    header = ["drop h m", "v_td m/s", "R_g v_td N", *(f"touchdown-period peak N ({m})" for m in MODES)]
    verdict = (
        f"**{'Verified' if ok else 'Refuted'}.** In every run the ground force in the period containing "
        f"touchdown {'reaches' if ok else 'does not always reach'} R_g v_td, whatever the motor does."
    )
    return {"claim3": _table(header, rows), "claim3_verdict": verdict}


def _landing_peak(log: RunLog, which: int) -> float:
    """In-period peak ground force of landing ``which`` (0-based) over its first 50 ms."""
    contact = log.z_t <= 0.0
    starts = np.flatnonzero(contact & ~np.concatenate(([False], contact[:-1])))
    dt = float(log.t[1] - log.t[0])
    s = int(starts[which])
    return float(log.f_peak[s : s + int(round(0.05 / dt))].max())


def claim4(cfg: RunConfig) -> dict[str, str]:
    """(4) 1 kHz ZOH vs a 100 kHz proxy for a continuous controller."""
    cases: list[tuple[str, dict, int]] = [
        ("hop, landing 2 (Eq. 25)", {"scenario.name": "hop", "sim.duration": 1.1}, 1),
        ("drop 0.3 m (Eq. 25)", {"scenario.name": "drop", "scenario.drop_height": 0.3, "sim.duration": 0.4}, 0),
        ("drop 0.5 m (Eq. 25)", {"scenario.name": "drop", "scenario.drop_height": 0.5, "sim.duration": 0.45}, 0),
        (
            "drop 0.08 m (force_limit)",
            {"scenario.name": "drop", "scenario.drop_height": 0.08, "controller.mode": "force_limit",
             "sim.duration": 0.3},
            0,
        ),
    ]
    rows, ratios = [], []
    for name, values, which in cases:
        fast = _landing_peak(run(cfg, **values, **{"timing.control_rate_hz": CONTINUOUS_RATE_HZ})[1], which)
        zoh0 = _landing_peak(run(cfg, **values)[1], which)
        zoh1 = _landing_peak(run(cfg, **values, **{"timing.command_delay_samples": 1})[1], which)
        ratios += [zoh0 / fast, zoh1 / fast]
        rows.append([name, f"{fast:.1f}", f"{zoh0:.1f}", f"{zoh1:.1f}", f"{100 * (zoh0 / fast - 1):+.1f} %",
                     f"{100 * (zoh1 / fast - 1):+.1f} %"])
    header = ["landing", "100 kHz peak N", "1 kHz peak N", "1 kHz + 1 delay N", "1 kHz vs 100 kHz",
              "delayed vs 100 kHz"]
    literal = ratios[: 2 * 3]
    zoh = [100 * (r - 1) for r in literal[0::2]]
    late = [100 * (r - 1) for r in literal[1::2]]
    if min(late) >= 20.0 and min(zoh) >= 20.0:
        word = "Verified"
    elif max(zoh) < 20.0 and max(late) < 20.0:
        word = "Refuted"
    else:
        word = "Partly verified"
    verdict = (
        f"**{word}.** Literal law: the 1 kHz zero-order hold alone raises the landing peaks by {min(zoh):+.1f} % to "
        f"{max(zoh):+.1f} % over the 100 kHz proxy; with the one-sample command delay of a real-time loop by "
        f"{min(late):+.1f} % to {max(late):+.1f} %. The force-limiting mode: {100 * (ratios[6] - 1):+.1f} % and "
        f"{100 * (ratios[7] - 1):+.1f} %."
    )
    return {"claim4": _table(header, rows), "claim4_verdict": verdict}


# --- the force-limiting mode ---------------------------------------------------------------------

DEMO_HEIGHTS = (0.05, 0.065, 0.08)
FEASIBILITY_F_LIM = (20.0, 30.0, 40.0, 45.0, 60.0, 80.0, 100.0)


def _check_row(c: LandingCheck, f_lim: float) -> list[str]:
    return [
        f"{c.touchdown_peak_n:.1f}",
        _n(c.window_min_n),
        _n(c.window_max_n),
        _n(c.body_stopped_after_s, 3),
        f"{1000 * c.stroke_used_m:.1f}",
        _yes(c.limiter_hit),
        _yes(c.at_rest),
        _yes(c.target_met(f_lim)),
    ]


CHECK_HEADER = ["td peak N", "min N", "max N", "stopped after s", "stroke mm", "limiter", "at rest", "target"]


def force_limit_table(cfg: RunConfig) -> dict[str, str]:
    """Literal law, alpha = 1 and the force-limiting mode side by side (1 kHz, delay 0 and 1)."""
    f_lim = cfg.alpha.f_lim
    rows = []
    for h in DEMO_HEIGHTS:
        for delay in (0, 1):
            for mode in MODES:
                c, log = drop(cfg, h, mode, delay=delay)
                rows.append([f"{h:.3f}", str(delay), mode, *_check_row(check_landing(log, c), f_lim)])
    return {"force_limit": _table(["drop h m", "delay", "mode", *CHECK_HEADER], rows)}


def feasibility_table(cfg: RunConfig, h: float = 0.08) -> dict[str, str]:
    """The force-limiting mode across F_lim at one height: where physics allows it and where not
    (a one-axis study of the sweep engine)."""
    from ..sweep import Axis, StudySpec, run_study

    base = cfg.with_values(drop_values(cfg, h, "force_limit", delay=1))
    spec = StudySpec(base.as_dict(), (Axis("alpha.f_lim", FEASIBILITY_F_LIM),), extra_columns=CHECK_COLUMNS)
    rows = []
    for row in run_study(spec, jobs=1, extra=landing_check_columns, progress=False).rows:
        if row["status"] != "ok":
            raise RuntimeError(f"feasibility run alpha.f_lim={row['alpha.f_lim']}: {row['error']}")
        f_lim = row["alpha.f_lim"]
        p = predict_drop(cfg, h, f_lim)
        c = LandingCheck(**{name.removeprefix("check."): row[name] for name in CHECK_COLUMNS})
        rows.append(
            [
                f"{f_lim:.0f}",
                f"{p.floor_n:.1f}",
                _n(p.stroke_needed_m if math.isfinite(p.stroke_needed_m) else None, 3),
                f"{p.stroke_available_m:.3f}",
                _n(p.stop_time_s if math.isfinite(p.stop_time_s) else None, 3),
                *_check_row(c, f_lim),
            ]
        )
    header = ["F_lim N", "R_g v_td N", "stroke needed m", "available m", "predicted stop s", *CHECK_HEADER]
    return {"feasibility": _table(header, rows)}


SECTIONS: tuple[Callable[[RunConfig], dict[str, str]], ...] = (
    claim1,
    claim2,
    claim3,
    claim4,
    force_limit_table,
    feasibility_table,
)


def generate_blocks(cfg: RunConfig | None = None) -> dict[str, str]:
    """Every generated block of the document, by name."""
    cfg = base_config() if cfg is None else cfg
    blocks: dict[str, str] = {}
    for section in SECTIONS:
        blocks.update(section(cfg))
    blocks.update(bondgraph_blocks(cfg))  # the paper's bond graphs (hopper_sim.bondgraph)
    return blocks
