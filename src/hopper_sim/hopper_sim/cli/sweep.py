"""``hopper sweep``: a parameter study of the offline loop, one table row per run, maps as PNG."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import UserError
from .common import add_param_args, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="parameter study: grid or sampled points, a CSV row of metrics per run, heat maps",
        description="Run the offline loop over a grid of parameters (--grid) and/or sampled points (--sample,"
        " --range), on top of --params/--set; one CSV row of metrics per run (the metrics of hopper sim),"
        " written as runs finish; the same command resumes an interrupted study.",
    )
    add_param_args(p)
    p.add_argument(
        "--grid", metavar="NAME=SPEC", action="append", default=[],
        help="grid axis: lo:hi:n (linear), log:lo:hi:n (geometric) or a,b,c (list); repeatable",
    )
    p.add_argument("--sample", metavar="METHOD:N", help="sampled points: lhs:N (Latin hypercube) or random:N")
    p.add_argument(
        "--range", metavar="NAME=LO:HI", action="append", default=[], dest="ranges",
        help="range of a sampled parameter (log:lo:hi for log-uniform); repeatable",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    p.add_argument("--out", metavar="TABLE.csv", required=True,
                   help="the table (its folder must exist); the spec goes beside it as TABLE.json")
    p.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: all cores; 1: this process)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on Dask: tcp://host:8786, or 'local' for a LocalCluster")
    p.add_argument("--engine", choices=("batch", "reference"), default="batch",
                   help="batch: the batched numpy engine (default); reference: closed_loop.simulate per run")
    p.add_argument("--plot", nargs="?", const="", metavar="DIR",
                   help="draw the maps as PNG (default folder: TABLE_maps beside the table)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..sweep import SweepError, build_spec, run_study

    if args.jobs is not None and args.jobs < 1:
        raise UserError("--jobs must be >= 1")
    cfg = config_from_args(args)
    spec = build_spec(cfg, args.grid, args.sample, args.ranges, args.seed)
    table = Path(args.out)
    plot_dir = _plot_dir(args.plot, table)
    try:
        result = run_study(spec, table, jobs=args.jobs, dask=args.dask, engine=args.engine,
                           progress=not args.quiet)
    except SweepError as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        print(f"hopper sweep: interrupted; the finished runs are in {table} (run the same command to resume)",
              file=sys.stderr)
        raise
    ok = len(result.rows) - result.failed
    print(
        f"hopper sweep: {len(result.rows)} runs ({result.new_runs} new, {result.resumed_runs} already in the table), "
        f"{ok} ok, {result.failed} failed, {result.wall_s:.1f} s; table {table}"
    )
    if plot_dir is not None:
        from ..sweep.maps import draw_maps

        for path in draw_maps(result.rows, spec, plot_dir):
            print(f"map: {path}")
    return 0


def _plot_dir(option: str | None, table: Path) -> Path | None:
    """The folder of the maps (checked before the study runs)."""
    if option is None:
        return None
    folder = Path(option) if option else table.with_name(f"{table.stem}_maps")
    if folder.exists() and not folder.is_dir():
        raise UserError(f"--plot {folder}: not a directory")
    if not folder.parent.is_dir():
        raise UserError(f"--plot {folder}: folder {folder.parent} does not exist")
    return folder
