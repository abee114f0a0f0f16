"""``hopper sim``: the offline closed loop (or the ball), metrics table, time series, figures."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..analysis.metrics import format_table, run_metrics
from ..closed_loop import simulate
from ..config import RunConfig
from ..physics.ball import bounces, simulate_ball
from . import UserError
from .common import add_param_args, add_param_option, config_from_args, output_path, write_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="run plant + controller + reference offline (one process)")
    add_param_option(p, "--scenario", "scenario.name", help="scenario.name: hop, drop or ball")
    add_param_option(p, "--duration", "sim.duration", metavar="S", help="simulated seconds (sim.duration)")
    add_param_option(p, "--mode", "controller.mode")
    add_param_option(
        p, "--alpha-fixed", "controller.alpha_fixed", metavar="ALPHA",
        help="hold alpha (sets controller.mode alpha_fixed); 1: no force control",
    )
    add_param_option(p, "--drop-height", "scenario.drop_height", metavar="M")
    add_param_args(p)
    p.add_argument("--out", metavar="PATH", help="write the time series (.npz, or .csv)")
    p.add_argument("--metrics-json", metavar="PATH", help="write the metrics as JSON")
    p.add_argument("--figures", metavar="DIR", help="write the paper's figures as PNG into DIR")
    p.set_defaults(func=run)


def _overrides(args: argparse.Namespace) -> dict[str, object]:
    """``--alpha-fixed`` implies its mode."""
    return {"controller.mode": "alpha_fixed"} if args.alpha_fixed is not None else {}


def run(args: argparse.Namespace) -> int:
    cfg = config_from_args(args, _overrides(args))
    if cfg.scenario.name == "ball":
        return _run_ball(cfg, args)
    check_outputs(args)
    warn_unstable(cfg)
    log = simulate(cfg)
    refuse_non_finite(log)
    r = cfg.robot
    metrics = run_metrics(vars(log), cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))
    title = f"hopper sim: scenario {cfg.scenario.name}, mode {cfg.controller.mode}, {cfg.sim.duration:g} s"
    print(format_table(metrics, title))
    if args.out:
        _save_series(log, args.out)
    if args.metrics_json:
        write_json(args.metrics_json, metrics.to_json(cfg.as_dict()))
    if args.figures:
        from ..report.figures import hopper_figures

        for path in hopper_figures(log, cfg, Path(args.figures)):
            print(f"figure: {path}")
    return 0


def check_outputs(args: argparse.Namespace) -> None:
    """Every output path is usable before the run starts (one line, exit 2, otherwise)."""
    if args.out:
        output_path(args.out, "--out")
    if args.metrics_json:
        output_path(args.metrics_json, "--metrics-json")
    if args.figures:
        output_path(args.figures, "--figures", directory=True)


def warn_unstable(cfg: RunConfig) -> None:
    """The controller node's pre-flight, with the simulated robot's masses: offline, an unstable loop is
    simulated (to study it) but said loudly."""
    from hopper_controller.stability import preflight

    if cfg.controller.preflight == "off":
        return
    check = preflight(cfg.impedance, cfg.controller, cfg.robot.m_t, cfg.robot.m_b, cfg.timing.control_rate_hz,
                      cfg.timing.command_delay_samples)
    if not check.stable:
        print(f"hopper sim: warning: {check.describe()}; the controller node would refuse it", file=sys.stderr)


def refuse_non_finite(log) -> None:
    """A run whose numbers overflowed (absurd stiffness or masses) is refused, not printed."""
    import numpy as np

    bad = [name for name, values in vars(log).items() if values.dtype.kind == "f" and not np.isfinite(values).all()]
    if bad:
        raise UserError(
            f"the run diverged: non-finite values in {', '.join(bad)} (check the stiffness, masses and rate)"
        )


def _save_series(log, out: str) -> None:
    import numpy as np

    path = Path(out)
    if path.suffix == ".csv":
        names = list(vars(log))
        np.savetxt(
            path, np.column_stack([vars(log)[n] for n in names]), delimiter=",", header=",".join(names), comments=""
        )
    else:
        log.save(str(path))
    print(f"time series: {path}")


def _run_ball(cfg: RunConfig, args: argparse.Namespace) -> int:
    check_outputs(args)
    run = simulate_ball(cfg.ball, cfg.scenario.g, cfg.sim.duration)
    refuse_non_finite(run)
    bs = bounces(run)
    print(f"hopper sim: ball (Section 3), {cfg.sim.duration:g} s")
    print(f"{'bounce':>6} {'contact ms':>10} {'peak N':>9} {'apex m':>8}")
    for i, b in enumerate(bs, 1):
        print(f"{i:>6} {b.contact_s * 1000:>10.3f} {b.peak_force_n:>9.1f} {b.apex_m:>8.4f}")
    if args.metrics_json:
        doc = {
            "bounce_heights_m": [b.apex_m for b in bs],
            "peak_forces_N": [b.peak_force_n for b in bs],
            "contact_durations_s": [b.contact_s for b in bs],
            "params": cfg.as_dict(),
        }
        write_json(args.metrics_json, doc)
    if args.out:
        _save_series(run, args.out)
    if args.figures:
        from ..report.figures import ball_figure

        print(f"figure: {ball_figure(run, Path(args.figures))}")
    return 0
