"""``hopper demo``: the project in one command. A lockstep run over DDS (plant + controller +
reference + recorder) per control mode, each recorded as a bag, analyzed, tabulated side by side.

Writes ``runs/<UTC timestamp>/`` with, per mode, ``<mode>/bag/`` and ``<mode>/figures/``, and
``metrics.json`` (``{mode: metrics}``); with one mode, ``bag/``, ``figures/`` and ``metrics.json``
directly in the run folder. Exit 0 if every run and analysis succeeded.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

from ..bag.session import SessionError, record_lockstep
from ..config import RunConfig
from ..launching import NodeSet, ros_env
from ..metrics import format_table
from . import UserError
from .common import add_param_args, config_from_args, write_json

MODES = ("paper", "force_limit")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="record + analyze a lockstep DDS run: paper law vs force limiting")
    p.add_argument("--duration", type=float, default=5.0, metavar="S", help="simulated seconds (default 5)")
    p.add_argument("--mode", choices=(*MODES, "both"), default="both", help="controller.mode to run (default both)")
    p.add_argument("--out", metavar="DIR", default="runs", help="parent folder of the run folder (default runs/)")
    add_param_args(p)
    p.set_defaults(func=run)


def available_modes() -> tuple[str, ...]:
    from hopper_controller.params import CONTROL_MODES

    return tuple(CONTROL_MODES)


def run(args: argparse.Namespace) -> int:
    modes = MODES if args.mode == "both" else (args.mode,)
    missing = [m for m in modes if m not in available_modes()]
    if missing:
        raise UserError(f"controller mode(s) {', '.join(missing)} not available in this version")
    base = config_from_args(args, [f"sim.duration={args.duration}", "node.mode=lockstep"])
    folder = Path(args.out) / datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    if folder.exists():
        raise UserError(f"{folder} exists already")
    folder.mkdir(parents=True)
    start = time.monotonic()
    results = {}
    for mode in modes:
        sub = folder if len(modes) == 1 else folder / mode
        results[mode] = _one(base.with_values({"controller.mode": mode}), sub, mode)
    _print_side_by_side(results)
    doc = {mode: r["doc"] for mode, r in results.items()}
    write_json(folder / "metrics.json", doc if len(modes) > 1 else doc[modes[0]])
    print(f"\nhopper demo: done in {time.monotonic() - start:.0f} s; results in {folder}/")
    for mode, r in results.items():
        print(f"  {mode:<12} bag {r['bag']}  figures {', '.join(str(p) for p in r['figures'])}")
    print(f"  metrics     {folder / 'metrics.json'}")
    return 0


def _one(cfg: RunConfig, folder: Path, mode: str) -> dict:
    from ..bag.reader import run_log
    from ..figures import hopper_figures
    from .analyze import bag_metrics, load

    bag = folder / "bag"
    folder.mkdir(parents=True, exist_ok=True)
    total = cfg.sim.duration

    shown = [-1.0]

    def progress(t: float) -> None:
        if t != shown[0]:
            shown[0] = t
            print(f"\rhopper demo: {mode:<12} simulated {t:5.2f} / {total:g} s", end="", flush=True)

    print(f"hopper demo: {mode}: starting plant, controller, reference, recorder (lockstep, DDS)", flush=True)
    with tempfile.TemporaryDirectory(prefix="hopper-demo-") as tmp, NodeSet(env=ros_env(), out=None) as nodes:
        try:
            rec = record_lockstep(nodes, cfg, bag, Path(tmp), progress=progress)
        except SessionError as exc:
            print()
            raise UserError(f"{mode} run failed: {exc}") from None
    print(f"\rhopper demo: {mode:<12} simulated {total:5.2f} / {total:g} s in {rec.wall_s:.0f} s wall; "
          f"recorder received {rec.received}, wrote {rec.written} messages")
    run, bag_cfg = load(str(bag))
    metrics = bag_metrics(run, bag_cfg)
    figures = hopper_figures(run_log(run, bag_cfg), bag_cfg, folder / "figures")
    return {"metrics": metrics, "doc": metrics.to_json(bag_cfg.as_dict()), "bag": bag, "figures": figures}


def _print_side_by_side(results: dict) -> None:
    tables = {mode: format_table(r["metrics"], f"controller.mode = {mode}").splitlines() for mode, r in results.items()}
    width = max(len(line) for lines in tables.values() for line in lines) + 4
    rows = max(len(lines) for lines in tables.values())
    print()
    for i in range(rows):
        print("".join((lines[i] if i < len(lines) else "").ljust(width) for lines in tables.values()).rstrip())
    sys.stdout.flush()
