"""The reproduction report: every table and figure of ``docs/reproduction.md``, computed from the code.

The document's prose is written by hand; each table (and each verdict line) sits between markers
``<!-- generated: NAME -->`` and ``<!-- /generated: NAME -->`` and is replaced by :func:`update_document`
with what :func:`generate_blocks` computes from fresh runs of the offline loop (the same core the
nodes run). ``hopper report`` rewrites the blocks and the figures; ``hopper report --check`` and
test/test_reproduction.py fail when the committed document is stale.

Closed forms used for the drop landing (robot of mass M = m_b + m_t released at rest from toe height h):

* touchdown speed v_td = sqrt(2 g h); ground force at the touchdown instant R_g v_td (the spring is
  not yet indented, Eq. 12 with the paper's contact law): the floor claim (3) is about;
* momentum balance with the ground force held at F_lim after touchdown: the robot stops after
  t_s = M v_td / (F_lim - M g); the toe is stopped at once, so the body carries M v_td and moves
  s = M^2 v_td^2 / (2 m_b (F_lim - M g)) (the stroke needed); the stroke available is L_b - Z_bls.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from hopper_controller.controller import HopperController
from hopper_msgs.types import RobotState, ToeReference

from .closed_loop import RunLog, simulate
from .config import RunConfig, load_config
from .metrics import CONTACT_TOL_M, controlled_window, run_metrics

DOC = Path(__file__).resolve().parents[3] / "docs" / "reproduction.md"
FIGURES = DOC.parent / "figures"
BAND = 0.10
"""The force-limiting target: F_lim +/- 10 % from touchdown + 10 ms until the body stops."""
REST_TOL = 1e-3
"""|v_b|, |v_t| (m/s) below which the robot counts as at rest at the end of a drop run."""
CONTINUOUS_RATE_HZ = 1e5
"""Control rate of the 'continuous' proxy for claim (4)."""
PAPER_PEAK_N = 107.0
"""The independent check's number for claim (1) (later landings, A = 0.2 m)."""
MODES = ("paper", "alpha_fixed", "force_limit")


def base_config() -> RunConfig:
    """The paper defaults of ``config/hopper.yaml`` (the report never reads a user's file)."""
    from .config import DEFAULT_PARAMS_FILE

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


def limits(cfg: RunConfig) -> tuple[float, float, float]:
    r = cfg.robot
    return r.z_bls, r.z_bus, r.z_tus


# --- drop landing: closed forms and the force-limiting check -------------------------------------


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


# --- the four claims ---------------------------------------------------------------------------


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _n(x: float | None, digits: int = 1) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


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


CHECK_COLUMNS = tuple(f"check.{f.name}" for f in fields(LandingCheck))


def landing_check_columns(log: RunLog, cfg: RunConfig) -> dict:
    """:func:`check_landing` as study columns (``extra`` of :func:`hopper_sim.sweep.run_study`)."""
    return {f"check.{k}": v for k, v in asdict(check_landing(log, cfg)).items()}


def feasibility_table(cfg: RunConfig, h: float = 0.08) -> dict[str, str]:
    """The force-limiting mode across F_lim at one height: where physics allows it and where not
    (a one-axis study of the sweep engine)."""
    from .sweep import Axis, StudySpec, run_study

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
    return blocks


# --- the document --------------------------------------------------------------------------------

BLOCK = re.compile(
    r"(<!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>(?:.*?\n)?)(<!-- /generated: (?P=name) -->)", re.S
)


def read_blocks(text: str) -> dict[str, str]:
    """The body of every generated block, by name (without its last newline)."""
    return {m["name"]: m["body"].removesuffix("\n") for m in BLOCK.finditer(text)}


def update_document(text: str, blocks: dict[str, str]) -> str:
    """``text`` with every generated block replaced; a block the text lacks is an error."""
    missing = set(blocks) - set(read_blocks(text))
    if missing:
        raise ValueError(f"document lacks generated blocks: {', '.join(sorted(missing))}")
    return BLOCK.sub(lambda m: m[1] + blocks.get(m["name"], m["body"].removesuffix("\n")) + "\n" + m[4], text)


# --- figures -------------------------------------------------------------------------------------


def write_figures(cfg: RunConfig | None = None, out: Path = FIGURES, h: float = 0.08) -> list[Path]:
    """GIF with and without force limiting, body trajectory with the stops, alpha and the mode's state."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = base_config() if cfg is None else cfg
    out.mkdir(parents=True, exist_ok=True)
    runs = {mode: drop(cfg, h, mode, delay=1) for mode in MODES}
    c0, l0 = runs["force_limit"]
    td = float(l0.t[np.flatnonzero(l0.z_t <= 0.0)[0]])
    f_lim = cfg.alpha.f_lim
    labels = {
        "paper": "Eq. 25 (paper, literal)",
        "alpha_fixed": "alpha = 1 (on top of Eq. 25)",
        "force_limit": "force_limit mode",
    }
    paths = []

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=90)
    for mode, (_, log) in runs.items():
        ax.plot((log.t - td) * 1000, log.f_contact, label=labels[mode])
    ax.axhspan((1 - BAND) * f_lim, (1 + BAND) * f_lim, color="0.85", label="F_lim +/- 10 %")
    ax.axhline(predict_drop(cfg, h, f_lim).floor_n, ls=":", c="k", label="R_g v_td (touchdown floor)")
    ax.axvline(10, ls="--", c="0.5", lw=0.8)
    ax.set(xlim=(-10, 300), xlabel="time after touchdown (ms)", ylabel="ground force (N)",
           title=f"Ground impact force, drop {h:.2f} m, 1 kHz, 1 sample delay")
    ax.legend(fontsize=8)
    paths.append(_save(fig, out / "drop_gif.png"))

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=90)
    for mode, (_, log) in runs.items():
        ax.plot(log.t, log.z_b, label=f"body, {labels[mode]}")
    ax.plot(l0.t, l0.z_t, c="0.4", lw=0.8, label="toe (force_limit)")
    ax.axhline(cfg.robot.z_bls, c="r", ls="--", label="lower body stop Z_bls")
    ax.set(xlabel="time (s)", ylabel="height (m)", title="Body trajectory and its lower stop")
    ax.legend(fontsize=8)
    paths.append(_save(fig, out / "drop_body.png"))

    states, _ = replay_states(l0, c0)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 4.8), dpi=90, sharex=True)
    a1.plot(runs["paper"][1].t, runs["paper"][1].alpha, label="alpha, Eq. 25")
    a1.plot(l0.t, l0.alpha, label="alpha, force_limit (1 flight/limit, 0 hold)")
    a1.set(ylabel="alpha")
    a1.legend(fontsize=8)
    phase = np.array([("flight", "limit", "hold").index(s.phase) for s in states])
    a2.plot(l0.t, [s.f_ref for s in states], label="reference flow f_ref (m/s)")
    a2.step(l0.t, phase * 0.5, where="post", label="phase (0 flight, 0.5 limit, 1 hold)")
    a2.set(xlabel="time (s)", ylabel="force_limit state")
    a2.legend(fontsize=8)
    paths.append(_save(fig, out / "drop_state.png"))

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=90)
    for mode in ("paper", "alpha_fixed"):
        _, log = run(cfg, **{"scenario.name": "hop", "controller.mode": mode, "sim.duration": 3.0})
        ax.plot(log.t, log.f_contact, label=labels[mode], lw=0.9)
    ax.axhline(f_lim, c="k", ls="--", label="F_lim")
    ax.set(xlabel="time (s)", ylabel="ground force (N)", title="Periodic hopping (Eq. 26, A = 0.2 m)")
    ax.legend(fontsize=8)
    paths.append(_save(fig, out / "hop_gif.png"))
    return paths


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
