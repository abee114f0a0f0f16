"""``hopper analyze BAG``: the metrics table of a recorded run (same function as ``hopper sim``),
the Fig. 9 / Fig. 10 figures, and optionally the offline core's run with the bag's parameters.

A bag of ``hopper launch --emulate --record`` also holds the device emulator's ground truth
(``truth/*``, :mod:`hopper_sim.bag.truth`): then the estimation error of the state the controller used
(estimated - true: RMS and max per signal) and the metrics of the true motion are printed too
(:mod:`hopper_sim.analysis.estimation`)."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from ..analysis.bag_run import SIMULATED_TIME_LIMIT_S, run_config, run_log, sample_gaps
from ..analysis.estimation import estimation_errors, format_errors, landing_force_window, pair, true_signals
from ..analysis.metrics import Metrics, format_table, run_metrics
from ..bag.errors import BagError
from ..bag.gaps import Gaps
from ..bag.reader import BagRun, read_run
from ..bag.truth import read_truth
from ..config import RunConfig
from . import UserError
from .common import output_path, write_json

COMPARED = ("z_b", "v_b", "z_t", "v_t", "f_contact", "z_ref", "f_motor", "alpha")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("analyze", help="metrics table and figures of a recorded bag")
    p.add_argument("bag", help="bag directory (hopper bag record, hopper demo)")
    p.add_argument("--metrics-json", metavar="PATH", help="write the metrics as JSON (as hopper sim)")
    p.add_argument("--figures", metavar="DIR", help="write Fig. 9 and Fig. 10 as PNG into DIR")
    p.add_argument(
        "--compare-offline", action="store_true", help="run the offline core with the bag's parameters and overlay it"
    )
    p.add_argument(
        "--strict", action="store_true", help="refuse (exit 2) a bag with missing samples instead of warning"
    )
    p.set_defaults(func=run)


def bag_metrics(run: BagRun, cfg: RunConfig) -> Metrics:
    r = cfg.robot
    return run_metrics(run.signals, cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))


def load(bag: str) -> tuple[BagRun, RunConfig]:
    """The bag's signals and parameters, or a one-line :class:`UserError`."""
    try:
        run = read_run(bag)
    except BagError as exc:
        raise UserError(str(exc)) from None
    for note in run.notes:
        print(f"hopper analyze: warning: {bag}: {note}", file=sys.stderr)
    if not run.params:
        print(f"hopper analyze: warning: {bag} carries no run parameters; using the defaults", file=sys.stderr)
    cfg, missing = run_config(run.params)
    if run.params and missing:
        names = ", ".join(missing)
        print(f"hopper analyze: warning: parameters not in the bag, defaults used: {names}", file=sys.stderr)
    return run, cfg


def check_samples(bag: BagRun, cfg: RunConfig, name: str, strict: bool) -> Gaps:
    """Say how many samples the analysis uses; warn on missing ones (or refuse them with ``strict``)."""
    gaps = sample_gaps(bag, cfg)
    t = bag.signals["t"]
    print(f"hopper analyze: {gaps.received} complete samples, t = {t[0]:.3f} .. {t[-1]:.3f} s")
    if gaps.missing:
        what = f"{name}: {gaps.missing} samples missing ({gaps.describe(cfg.timing.period)})"
        if strict:
            raise UserError(f"{what}; the metrics would describe part of the run (drop --strict to see them)")
        print(f"hopper analyze: warning: {what}: the metrics describe only the samples present", file=sys.stderr)
    return gaps


def run(args: argparse.Namespace) -> int:
    if args.figures:
        output_path(args.figures, "--figures", directory=True)
    if args.metrics_json:
        output_path(args.metrics_json, "--metrics-json")
    bag, cfg = load(args.bag)
    gaps = check_samples(bag, cfg, args.bag, args.strict)
    if args.compare_offline and bag.signals["t"][0] >= SIMULATED_TIME_LIMIT_S:
        raise UserError(f"--compare-offline: {args.bag} is stamped on the system clock (a robot without simulated"
                        " time): there is no offline run to line it up with")
    try:
        truth = read_truth(args.bag)
    except BagError as exc:
        raise UserError(str(exc)) from None
    t0 = float(bag.signals["t"][0])
    if t0 >= SIMULATED_TIME_LIMIT_S:  # a robot on the system clock: times from its first sample
        bag = dataclasses.replace(bag, signals={**bag.signals, "t": bag.signals["t"] - t0})
        if truth is not None:
            truth = ({**truth[0], "t": truth[0]["t"] - t0}, truth[1])
        print(f"hopper analyze: stamped on the system clock: times below are seconds from the first sample"
              f" ({t0:.6f} s)")
    metrics = bag_metrics(bag, cfg)
    n = len(bag.signals["t"])
    what = ", the estimated state the controller used" if truth is not None else ""
    title = f"hopper analyze: {args.bag}: scenario {cfg.scenario.name}, mode {cfg.controller.mode}, {n} samples{what}"
    print(format_table(metrics, title))
    doc = metrics.to_json(cfg.as_dict())
    doc["samples"] = gaps.as_dict()
    if cfg.scenario.name == "drop":
        doc["landing_force_window_N"] = _print_window(bag.signals, cfg)
    if truth is not None:
        doc["truth"] = analyze_truth(bag, cfg, *truth)
    if args.compare_offline:
        doc["compare_offline"] = compare_offline(bag, cfg, args.figures)
    if args.metrics_json:
        write_json(args.metrics_json, doc)
    if args.figures:
        from ..report.figures import hopper_figures

        for path in hopper_figures(run_log(bag, cfg), cfg, Path(args.figures)):
            print(f"figure: {path}")
    return 0


def _print_window(signals: dict, cfg: RunConfig) -> list[float] | None:
    """The drop's controlled landing force, min .. max against F_lim (printed; the JSON value)."""
    window = landing_force_window(signals, cfg.timing.period)
    if window is None:
        print("landing force window -")
        return None
    f_lim = cfg.alpha.f_lim
    low, high = ((f - f_lim) / f_lim * 100.0 for f in window)
    print(f"landing force window {window[0]:.1f} .. {window[1]:.1f} N"
          f" (F_lim {f_lim:g} N: {low:+.1f} % .. {high:+.1f} %)")
    return list(window)


def analyze_truth(bag: BagRun, cfg: RunConfig, truth: dict, summary: dict) -> dict:
    """Estimation error and the metrics of the true motion (printed); the JSON ``truth`` entry."""
    period = cfg.timing.period
    pairing = pair(bag.signals["t"], truth["t"], period, bag.signals.get("f_applied"), truth["f_applied"])
    outside = int(len(pairing.inside) - pairing.inside.sum())
    if not pairing.inside.any():
        raise UserError("the bag's ground truth does not overlap its samples (stamped on other clocks?)")
    errors = estimation_errors(bag.signals, truth, pairing)
    print()
    print(format_errors(errors, pairing, period))
    if outside:
        print(f"({outside} estimated samples outside the truth's time span are left out)")
    true = true_signals(bag.signals, truth, pairing)
    r = cfg.robot
    true_metrics = run_metrics(true, cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))
    print()
    print(format_table(true_metrics, f"ground truth (device emulator), the same {len(true['t'])} samples"))
    if "limiter_hit_enabled" in summary:
        print(f"limiter hit at any instant while the motor was enabled (emulator's physics):"
              f" {'yes' if summary['limiter_hit_enabled'] else 'no'}; in-period peak force"
              f" {summary['peak_force_enabled_n']:.1f} N")
    doc = {
        "metrics": true_metrics.to_json({}),
        "estimation_error": {k: {"rms": e.rms, "max_abs": e.max_abs} for k, e in errors.items()},
        "pairing": {"samples": int(pairing.inside.sum()), "outside": outside, "offset_s": pairing.offset_s,
                    "largest_deviation_s": pairing.deviation_s, "shift_periods": pairing.shift,
                    "applied_force_agrees": pairing.applied_agree},
        "summary": summary,
    }
    doc["metrics"].pop("params", None)
    if cfg.scenario.name == "drop":
        doc["landing_force_window_N"] = _print_window(true, cfg)
    return doc


def compare_offline(bag: BagRun, cfg: RunConfig, figures: str | None) -> dict:
    """Offline core over the bag's samples: prints its table and the largest difference per signal."""
    from ..closed_loop import simulate

    t = bag.signals["t"]
    offline = simulate(cfg, duration=(int(round(t[-1] * cfg.timing.control_rate_hz)) + 1) * cfg.timing.period)
    k = np.rint(t * cfg.timing.control_rate_hz).astype(int)
    k = k[k < len(offline.t)]
    diffs = {
        name: float(np.max(np.abs(bag.signals[name][: len(k)] - getattr(offline, name)[k])))
        for name in COMPARED
        if name in bag.signals
    }
    r = cfg.robot
    off_metrics = run_metrics(vars(offline), cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))
    print()
    print(format_table(off_metrics, "offline core, same parameters (hopper sim)"))
    print("largest |bag - offline| per signal: " + ", ".join(f"{n} {d:.3g}" for n, d in diffs.items()))
    if figures:
        from ..report.figures import offline_overlay_figure

        print(f"figure: {offline_overlay_figure(bag, offline, cfg, Path(figures))}")
    return {"max_abs_diff": diffs, "offline": off_metrics.to_json({})}
