"""``hopper analyze BAG``: the metrics table of a recorded run (same function as ``hopper sim``),
the Fig. 9 / Fig. 10 figures, and optionally the offline core's run with the bag's parameters."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..analysis.bag_run import run_config, run_log, sample_gaps
from ..analysis.metrics import Metrics, format_table, run_metrics
from ..bag.errors import BagError
from ..bag.gaps import Gaps
from ..bag.reader import BagRun, read_run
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
    metrics = bag_metrics(bag, cfg)
    n = len(bag.signals["t"])
    title = f"hopper analyze: {args.bag}: scenario {cfg.scenario.name}, mode {cfg.controller.mode}, {n} samples"
    print(format_table(metrics, title))
    doc = metrics.to_json(cfg.as_dict())
    doc["samples"] = gaps.as_dict()
    if args.compare_offline:
        doc["compare_offline"] = compare_offline(bag, cfg, args.figures)
    if args.metrics_json:
        write_json(args.metrics_json, doc)
    if args.figures:
        from ..report.figures import hopper_figures

        for path in hopper_figures(run_log(bag, cfg), cfg, Path(args.figures)):
            print(f"figure: {path}")
    return 0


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
