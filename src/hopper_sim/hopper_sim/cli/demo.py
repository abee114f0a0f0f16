"""``hopper demo``: the project in one command. A lockstep run over DDS (plant + controller +
reference + recorder) per control mode, each recorded as a bag, analyzed, tabulated side by side.

Writes ``runs/<UTC timestamp>/`` with, per mode, ``<mode>/bag/`` and ``<mode>/figures/``, and
``metrics.json`` (``{mode: metrics}``); with one mode, ``bag/``, ``figures/`` and ``metrics.json``
directly in the run folder. The two runs go in parallel, each on its own ROS domain id (a lockstep
chain is mostly waiting on DDS round trips, so two of them share the two cores well). Exit 0 if
every run and analysis succeeded, 2 with a one-line reason otherwise.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from functools import partial
from pathlib import Path

from ..analysis.metrics import format_table
from ..config import RunConfig
from ..system.processes import LaunchError, NodeSet, domain_from_env, reserve_domains, ros_env
from ..system.session import Recording, SessionError, record_lockstep
from . import UserError
from .common import add_param_args, config_from_args, output_path, write_json

MODES = ("paper", "force_limit")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="record + analyze a lockstep DDS run: paper law vs force limiting")
    p.add_argument("--duration", type=float, default=5.0, metavar="S", help="simulated seconds (default 5)")
    p.add_argument("--mode", choices=(*MODES, "both"), default="both", help="controller.mode to run (default both)")
    p.add_argument(
        "--scenario", choices=("drop", "hop"), default="drop",
        help="drop (default): the robot falls from scenario.drop_height and lands, the case the force-limiting"
        " mode is built for; hop: the paper's periodic hopping (Eq. 26)",
    )
    p.add_argument("--out", metavar="DIR", default="runs", help="parent folder of the run folder (default runs/)")
    add_param_args(p)
    p.set_defaults(func=run)


def available_modes() -> tuple[str, ...]:
    from hopper_controller.params import CONTROL_MODES

    return tuple(CONTROL_MODES)


def reserve_demo_domains(count: int) -> list[int]:
    """``count`` free ROS domain ids (the tests' lock files), searched from ``$ROS_DOMAIN_ID`` (default 0)."""
    try:
        got = reserve_domains(count, first=domain_from_env() or 0)
    except LaunchError as exc:
        raise UserError(f"demo runs: {exc}") from None
    print(f"hopper demo: ROS_DOMAIN_ID {' and '.join(map(str, got))} (free ids from $ROS_DOMAIN_ID, default 0;"
          " each run has its own)", flush=True)
    return got


def run(args: argparse.Namespace) -> int:
    modes = MODES if args.mode == "both" else (args.mode,)
    missing = [m for m in modes if m not in available_modes()]
    if missing:
        raise UserError(f"controller mode(s) {', '.join(missing)} not available in this version")
    base = config_from_args(
        args, {"sim.duration": args.duration, "node.mode": "lockstep", "scenario.name": args.scenario}
    )
    folder = output_path(args.out, "--out", directory=True) / datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    if folder.exists():
        raise UserError(f"{folder} exists already")
    start = time.monotonic()
    subs = {mode: folder if len(modes) == 1 else folder / mode for mode in modes}
    what = f"drop from {base.scenario.drop_height:g} m" if args.scenario == "drop" else "periodic hopping (Eq. 26)"
    print(f"hopper demo: {what}, F_lim {base.alpha.f_lim:g} N; lockstep runs over DDS (plant, controller,"
          f" reference, recorder) for {args.duration:g} s of simulated time, controller.mode"
          f" {' and '.join(modes)}, in parallel", flush=True)
    recordings = _record_all({m: base.with_values({"controller.mode": m}) for m in modes}, subs)
    results = {mode: _analyze(subs[mode], recordings[mode]) for mode in modes}
    _print_side_by_side(results)
    doc = {mode: r["doc"] for mode, r in results.items()}
    write_json(folder / "metrics.json", doc if len(modes) > 1 else doc[modes[0]])
    print(f"\nhopper demo: done in {time.monotonic() - start:.0f} s; results in {folder}/")
    for mode, r in results.items():
        print(f"  {mode:<12} bag {r['bag']}/")
        for path in r["figures"]:
            print(f"  {'':<12} figure {path}")
    print(f"  metrics      {folder / 'metrics.json'}")
    return 0


def _record_all(cfgs: dict[str, RunConfig], folders: dict[str, Path]) -> dict[str, Recording]:
    """One lockstep recording per mode, in parallel (each on its own domain id), with one progress line."""
    domains = reserve_demo_domains(len(cfgs))
    progress = dict.fromkeys(cfgs, 0.0)
    out: dict[str, Recording | SessionError] = {}

    def one(mode: str, domain: int) -> None:
        folders[mode].mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix="hopper-demo-") as tmp, NodeSet(env=ros_env(domain), out=None) as nodes:
            try:
                out[mode] = record_lockstep(
                    nodes, cfgs[mode], folders[mode] / "bag", Path(tmp), progress=partial(progress.__setitem__, mode)
                )
            except SessionError as exc:
                out[mode] = exc

    threads = [threading.Thread(target=one, args=(m, d), daemon=True) for m, d in zip(cfgs, domains, strict=True)]
    for th in threads:
        th.start()
    shown = ""
    tty = sys.stdout.isatty()  # one line rewritten in place; a log gets a new line every 5 s
    last = time.monotonic()
    while any(th.is_alive() for th in threads):
        line = "  ".join(f"{m} {t:5.2f}/{cfgs[m].sim.duration:g} s" for m, t in progress.items())
        if tty and line != shown:
            print(f"\rhopper demo: simulated {line}", end="", flush=True)
            shown = line
        elif not tty and time.monotonic() - last >= 5.0:
            print(f"hopper demo: simulated {line}", flush=True)
            last = time.monotonic()
        time.sleep(0.2)
    if tty:
        print()
    failed = {m: r for m, r in out.items() if isinstance(r, SessionError)}
    if failed or len(out) < len(cfgs):
        raise UserError("; ".join(f"{m} run failed: {e}" for m, e in failed.items()) or "a run did not finish")
    for mode, rec in out.items():
        print(f"hopper demo: {mode}: {rec.wall_s:.0f} s wall, recorder received {rec.received}, "
              f"wrote {rec.written} messages")
    return out  # type: ignore[return-value]


def _analyze(folder: Path, rec: Recording) -> dict:
    from ..analysis.bag_run import run_log
    from ..report.figures import hopper_figures
    from .analyze import bag_metrics, load

    run, cfg = load(str(rec.bag))
    metrics = bag_metrics(run, cfg)
    figures = hopper_figures(run_log(run, cfg), cfg, folder / "figures")
    return {"metrics": metrics, "doc": metrics.to_json(cfg.as_dict()), "bag": rec.bag, "figures": figures}


def _print_side_by_side(results: dict) -> None:
    tables = {mode: format_table(r["metrics"], f"controller.mode = {mode}").splitlines() for mode, r in results.items()}
    width = max(len(line) for lines in tables.values() for line in lines) + 4
    rows = max(len(lines) for lines in tables.values())
    print()
    for i in range(rows):
        print("".join((lines[i] if i < len(lines) else "").ljust(width) for lines in tables.values()).rstrip())
    sys.stdout.flush()
