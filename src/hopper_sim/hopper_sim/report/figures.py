"""PNG figures reproducing the paper's Fig. 4 (ball), Fig. 9 and Fig. 10 (hopper), with matplotlib (Agg).

matplotlib is imported inside the functions with the non-interactive Agg backend, so the core and
``hopper sim`` without ``--figures`` never need it and no display is ever opened.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .ball import BallRun
    from .closed_loop import RunLog
    from .config import RunConfig

DPI = 120


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, directory: Path, name: str) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    fig.clf()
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
    path = _save(fig, Path(directory), "fig4_ball.png")
    plt.close(fig)
    return path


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
    plt.close(fig)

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
    plt.close(fig)
    return paths
