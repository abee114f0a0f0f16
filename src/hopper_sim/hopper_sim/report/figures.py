"""Every PNG figure of the suite, drawn with matplotlib (Agg): the paper's Fig. 4 (ball), Fig. 9 and
Fig. 10 (hopper) of any run, a recorded run against the offline core, and the report's drop figures.

matplotlib is imported inside the functions with the non-interactive Agg backend, so the core and
``hopper sim`` without ``--figures`` never need it and no display is ever opened.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.landings import BAND, predict_drop
from ..closed_loop import RunLog
from ..config import RunConfig

if TYPE_CHECKING:
    from ..bag.reader import BagRun
    from ..physics.ball import BallRun

DPI = 120


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, directory: Path, name: str, dpi: float | str = DPI) -> Path:
    """Write ``fig`` as ``directory/name`` and close it (``dpi="figure"``: the figure's own dpi)."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _pyplot().close(fig)
    return path


def ball_figure(run: BallRun, directory: Path) -> Path:
    """Fig. 4: ball height y_B, ground contact force F and velocity V_B against time."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axes[0].plot(run.t, run.y, color="tab:blue")
    axes[0].set_ylabel("height y_B (m)")
    axes[1].plot(run.t, run.f_peak, color="tab:red", lw=0.8)
    axes[1].set_ylabel("contact force F (N)")
    axes[2].plot(run.t, run.v, color="tab:green")
    axes[2].set_ylabel("velocity V_B (m/s)")
    axes[2].set_xlabel("time (s)")
    axes[0].set_title("Ball on a spring-damper ground (paper Fig. 4)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return _save(fig, Path(directory), "fig4_ball.png")


def hopper_figures(log: RunLog, cfg: RunConfig, directory: Path) -> list[Path]:
    """Fig. 9 (ground impact force with F_lim; toe displacement vs reference) and Fig. 10 (body
    displacement with the limiter heights Z_bls, Z_bus; alpha) of a closed-loop run."""
    plt = _pyplot()
    directory = Path(directory)
    mode = cfg.controller.mode
    paths = []

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(log.t, log.f_contact, color="tab:red", lw=0.9, label="ground impact force F_env")
    axes[0].axhline(cfg.alpha.f_lim, color="k", ls="--", lw=0.9, label=f"F_lim = {cfg.alpha.f_lim:g} N")
    axes[0].set_ylabel("force (N)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Ground impact force and toe displacement (paper Fig. 9), mode {mode}")
    axes[1].plot(log.t, log.z_ref, color="0.5", ls="--", lw=1.2, label="reference y (Eq. 26)")
    axes[1].plot(log.t, log.z_t, color="tab:blue", lw=0.9, label="toe z_t")
    axes[1].set_ylabel("toe displacement (m)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    paths.append(_save(fig, directory, "fig9_force_toe.png"))

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    r = cfg.robot
    axes[0].plot(log.t, log.z_b, color="tab:purple", lw=0.9, label="body z_b")
    axes[0].axhline(r.z_bus, color="k", ls="--", lw=0.9, label=f"Z_bus = {r.z_bus:g} m")
    axes[0].axhline(r.z_bls, color="k", ls=":", lw=0.9, label=f"Z_bls = {r.z_bls:g} m")
    axes[0].set_ylabel("body displacement (m)")
    axes[0].legend(loc="center right", fontsize=8)
    axes[0].set_title(f"Body displacement and alpha (paper Fig. 10), mode {mode}")
    axes[1].plot(log.t, log.alpha, color="tab:orange", lw=0.9)
    axes[1].set_ylabel("alpha")
    axes[1].set_ylim(-0.05, 1.05)
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    paths.append(_save(fig, directory, "fig10_body_alpha.png"))
    return paths


def offline_overlay_figure(bag: BagRun, offline: RunLog, cfg: RunConfig, directory: Path) -> Path:
    """Bag (DDS run) against the offline core: ground force, toe, body, alpha."""
    plt = _pyplot()
    s = bag.signals
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, name, label in zip(
        axes,
        ("f_contact", "z_t", "z_b", "alpha"),
        ("ground force (N)", "toe z_t (m)", "body z_b (m)", "alpha"),
        strict=True,
    ):
        ax.plot(offline.t, getattr(offline, name), color="0.6", lw=2.5, label="offline core")
        ax.plot(s["t"], s[name], color="tab:blue", lw=0.9, label="bag (DDS)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].axhline(cfg.alpha.f_lim, color="k", ls="--", lw=0.8)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Recorded run vs offline core, mode {cfg.controller.mode}")
    axes[-1].set_xlabel("time (s)")
    return _save(fig, Path(directory), "compare_offline.png", dpi=110)


def report_figures(cfg: RunConfig | None = None, out: Path | None = None, h: float = 0.08) -> list[Path]:
    """The report's drop figures: ground force with and without force limiting, the body and its stop,
    alpha and the mode's state; and the hopping ground force (into ``out``, default docs/figures)."""
    from .claims import MODES
    from .markdown import FIGURES
    from .runs import base_config, drop, replay_states, run

    plt = _pyplot()
    cfg = base_config() if cfg is None else cfg
    out = FIGURES if out is None else Path(out)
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
    paths.append(_save(fig, out, "drop_gif.png", dpi="figure"))

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=90)
    for mode, (_, log) in runs.items():
        ax.plot(log.t, log.z_b, label=f"body, {labels[mode]}")
    ax.plot(l0.t, l0.z_t, c="0.4", lw=0.8, label="toe (force_limit)")
    ax.axhline(cfg.robot.z_bls, c="r", ls="--", label="lower body stop Z_bls")
    ax.set(xlabel="time (s)", ylabel="height (m)", title="Body trajectory and its lower stop")
    ax.legend(fontsize=8)
    paths.append(_save(fig, out, "drop_body.png", dpi="figure"))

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
    paths.append(_save(fig, out, "drop_state.png", dpi="figure"))

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=90)
    for mode in ("paper", "alpha_fixed"):
        _, log = run(cfg, **{"scenario.name": "hop", "controller.mode": mode, "sim.duration": 3.0})
        ax.plot(log.t, log.f_contact, label=labels[mode], lw=0.9)
    ax.axhline(f_lim, c="k", ls="--", label="F_lim")
    ax.set(xlabel="time (s)", ylabel="ground force (N)", title="Periodic hopping (Eq. 26, A = 0.2 m)")
    ax.legend(fontsize=8)
    paths.append(_save(fig, out, "hop_gif.png", dpi="figure"))
    from ..bondgraph.report import bondgraph_figures

    paths += bondgraph_figures(out)
    return paths
