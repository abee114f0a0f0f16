"""Benchmark of the node suite over real DDS (prints figures; no pass/fail).

* lockstep: real-time factor at the control rate (simulated seconds per wall second), from the
  arrival times of the plant's per-period diagnostic at a client.
* realtime, at ``--rate`` (1 kHz) with plant, controller, reference and recorder running, the two
  designs side by side in one run (``node.composition``: ``separate`` processes over topics, today's
  design before the in-process loop, and ``in_process``, the controller stepped in the plant's loop):
  periods per wall second, the share of periods whose command was computed from that period's sample
  (or the one before), periods at 0 N, state-to-command latency p50/p99 (separate: plant publishes
  state k -> receives command k; in process: read -> write), watchdog trips, as the plant logs them at
  its stop; then the physics of a realtime 5 s hop and of a 0.08 m force_limit drop from the bags,
  next to the offline core with ``timing.command_delay_samples=1``.

Usage: .venv/bin/python bench/nodes.py [--lockstep-duration 2] [--realtime-duration 60] [--hop-duration 5]
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rclpy
from rclpy.context import Context

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from ros_helpers import ContractClient, reserve_domain_id, start_observed, suite_config

from hopper_msgs import contract as c
from hopper_sim.analysis.bag_run import run_config, run_log
from hopper_sim.analysis.landings import check_landing, limits
from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.bag.reader import read_run
from hopper_sim.closed_loop import RunLog, simulate
from hopper_sim.system.node_table import control_loop, write_params_file
from hopper_sim.system.processes import NodeSet, ros_env
from hopper_sim.system.protocol import RECORDER_MATCHED
from hopper_sim.system.session import command_of


def lockstep_rtf(ctx: Context, duration: float, tmp: Path) -> None:
    cfg = suite_config("node.mode=lockstep", f"sim.duration={duration}")
    n = round(duration * cfg.timing.control_rate_hz)
    client = ContractClient(ctx, "bench_lockstep", topics=(c.APPLIED_FORCE, c.MOTOR_COMMAND))
    try:
        with NodeSet(env=ros_env(int(os.environ["ROS_DOMAIN_ID"])), out=None) as nodes:
            start_observed(nodes, client, cfg, tmp)
            plant = nodes.children["plant"]
            finished = lambda: len(client.applied) >= n or plant.returncode is not None  # noqa: E731
            client.spin_until(finished, 120.0 + 20 * duration, nodes)
    finally:
        client.close()
    arrivals = sorted(client.arrivals[c.MOTOR_COMMAND].values())  # one per sample, first receipt
    got = len(arrivals)
    wall = arrivals[-1] - arrivals[0]
    sim = (got - 1) * cfg.timing.period
    rate = cfg.timing.control_rate_hz
    print(f"lockstep at {rate:g} Hz: {got}/{n} periods, {sim:.3f} s simulated in {wall:.3f} s wall")
    print(f"  real-time factor {sim / wall:.3f}  ({wall / (got - 1) * 1e3:.3f} ms wall per control period)")


DESIGNS = ("separate", "in_process")
"""``node.composition``: three processes over topics (the design before the in-process loop), and the
controller stepped in the plant's loop."""
SUMMARY = re.compile(
    r"realtime loop: (\d+) periods, command latency p50 ([\d.]+) ms p99 ([\d.]+) ms.*?own sample ([\d.]+) %, "
    r"from it or the one before ([\d.]+) %, none \(0 N\) ([\d.]+) %, watchdog trips (\d+), deadlines skipped (\d+)"
)


@dataclass
class RealtimeRun:
    design: str
    wall_s: float
    periods: int = 0
    p50_ms: float = math.nan
    p99_ms: float = math.nan
    own: float = math.nan
    within_one: float = math.nan
    none: float = math.nan
    trips: int = -1
    skipped: int = -1
    log: RunLog | None = None
    note: str = ""


def realtime_run(design: str, rate_hz: float, sim_s: float, tmp: Path, *sets: str) -> RealtimeRun:
    """One realtime run of ``design`` with the recorder: ``sim_s`` wall seconds from the plant's first
    period (as many simulated seconds if the loop keeps up), then every node stopped, the plant first;
    the plant's loop summary and the bag."""
    bag = tmp / f"{design}-{len(list(tmp.iterdir()))}"
    cfg = suite_config(
        "node.mode=realtime", f"timing.control_rate_hz={rate_hz}", f"node.composition={design}",
        "controller.preflight=warn", f"bag.output={bag}", "node.min_subscribers=2", *sets,
    )
    params = write_params_file(cfg, tmp / "params.yaml")
    plant_name = "loop" if design == "in_process" else "plant"
    with NodeSet(env=ros_env(int(os.environ["ROS_DOMAIN_ID"])), out=None) as nodes:
        nodes.start("recorder", command_of("recorder", params))
        rec = nodes.children["recorder"]
        wait_for(lambda: any(RECORDER_MATCHED in line for line in rec.lines) or rec.returncode is not None, 60.0)
        for spec in control_loop(design):
            nodes.start(spec.name, command_of(spec.name, params))
        plant = nodes.children[plant_name]
        started = wait_for(lambda: any("simulated time runs" in line for line in plant.lines), 60.0)
        t0 = time.monotonic()
        time.sleep(sim_s)  # wall seconds; simulated time keeps up only if the loop does
        nodes.stop(plant_name, timeout=15.0)
        wall = time.monotonic() - t0
        for name in [n for n in nodes.children if n not in (plant_name, "recorder")]:
            nodes.stop(name, timeout=15.0)
        nodes.stop("recorder", timeout=60.0)  # it drains, waits for repairs and closes the bag
        lines = list(plant.lines)
    run = RealtimeRun(design, wall)
    if not started:
        run.note = "the plant never let simulated time run (no command, or subscribers not matched)"
    summary = next((m for line in lines if (m := SUMMARY.search(line))), None)
    if summary is None:
        run.note = next((line for line in lines if "realtime loop:" in line), "no loop summary")
    else:
        n, p50, p99, own, within, none, trips, skipped = summary.groups()
        run.skipped = int(skipped)
        run.periods, run.p50_ms, run.p99_ms = int(n), float(p50), float(p99)
        run.own, run.within_one, run.none, run.trips = float(own), float(within), float(none), int(trips)
    try:
        recorded = read_run(bag)
        cfg_bag, _ = run_config(recorded.params)
        run.log = run_log(recorded, cfg_bag)
    except Exception as exc:  # a benchmark reports, it does not stop
        run.note += f" bag: {exc}"
    return run


def wait_for(done, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        time.sleep(0.05)
    return done()


def offline(sim_s: float, *sets: str) -> RunLog:
    """The offline core with one sample of command delay, as the issue's comparison asks."""
    return simulate(suite_config("timing.command_delay_samples=1", *sets), sim_s)


def physics(log: RunLog | None, cfg_sets: tuple[str, ...], scenario: str) -> dict[str, float]:
    if log is None or len(log.t) < 10:
        return {}
    cfg = suite_config(*cfg_sets)
    m = run_metrics(vars(log), scenario, limits(cfg))
    out = {"first landing peak N": m.landings[0].peak_n if m.landings else math.nan,
           "apex m": max(m.hop_apex_m) if m.hop_apex_m else float(np.max(log.z_t))}
    if scenario == "drop":
        check = check_landing(log, cfg)
        f_lim = cfg.alpha.f_lim
        out |= {"window min/F_lim": (check.window_min_n or math.nan) / f_lim,
                "window max/F_lim": (check.window_max_n or math.nan) / f_lim}
    return out


def compare_physics(runs: list[RealtimeRun], sim_s: float, scenario: str, sets: tuple[str, ...]) -> None:
    reference = physics(offline(sim_s, *sets), sets, scenario)
    cols = [("offline core, delay 1", reference)] + [(r.design, physics(r.log, sets, scenario)) for r in runs]
    print(f"  physics, {scenario} ({' '.join(sets)}), realtime vs offline:")
    print("    " + f"{'':24}" + "".join(f"{name:>24}" for name, _ in cols))
    for key in reference:
        cells = []
        for name, values in cols:
            v = values.get(key, math.nan)
            ref = reference[key]
            rel = "" if name.startswith("offline") or not ref else f" ({100 * (v / ref - 1):+.1f} %)"
            cells.append(f"{v:.4g}{rel}".rjust(24))
        print(f"    {key:24}" + "".join(cells))


def print_loop(runs: list[RealtimeRun], rate_hz: float) -> None:
    print(f"  loop at {rate_hz:g} Hz with plant, controller, reference and recorder running:")
    print("    " + f"{'':44}" + "".join(f"{r.design:>14}" for r in runs))
    rows = [
        ("periods per wall second", lambda r: f"{r.periods / r.wall_s:.0f}" if r.wall_s else "-"),
        ("commands from the period's own sample %", lambda r: f"{r.own:.2f}"),
        ("... or the one before (target >= 99.5) %", lambda r: f"{r.within_one:.2f}"),
        ("periods at 0 N (no valid command) %", lambda r: f"{r.none:.2f}"),
        ("state-to-command latency p50 ms", lambda r: f"{r.p50_ms:.3f}"),
        ("state-to-command latency p99 (< 1.0) ms", lambda r: f"{r.p99_ms:.3f}"),
        ("watchdog trips (target 0)", lambda r: f"{r.trips}"),
        ("deadlines skipped (loop > 1 period late)", lambda r: f"{r.skipped}"),
    ]
    for label, cell in rows:
        print(f"    {label:44}" + "".join(cell(r).rjust(14) for r in runs))
    for r in runs:
        if r.note:
            print(f"    {r.design}: {r.note.strip()}")


def realtime_designs(tmp: Path, rate_hz: float, hop_s: float, loop_s: float) -> None:
    """Today's separate processes and the in-process loop, side by side: loop figures over ``loop_s``
    simulated seconds of the hop, then the physics of a 5 s hop and of the force_limit drop."""
    runs = [realtime_run(d, rate_hz, loop_s, tmp) for d in DESIGNS]
    print_loop(runs, rate_hz)
    delay = ("timing.command_delay_samples=1",)  # separate processes have at least that; in process it is set
    hops = [realtime_run(d, rate_hz, hop_s, tmp, *delay) for d in DESIGNS]
    compare_physics(hops, hop_s, "hop", ())
    drop = ("scenario.name=drop", "controller.mode=force_limit")
    drops = [realtime_run(d, rate_hz, 1.0, tmp, *drop, *delay) for d in DESIGNS]
    compare_physics(drops, 1.0, "drop", drop)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lockstep-duration", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--realtime-duration", type=float, default=60.0, help="seconds of the loop-figure runs")
    parser.add_argument("--hop-duration", type=float, default=5.0, help="seconds of the realtime hop")
    parser.add_argument("--rate", type=float, default=1000.0, help="control rate of the realtime runs (Hz)")
    args = parser.parse_args()
    domain = reserve_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            print(f"ROS_DOMAIN_ID {domain}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
            lockstep_rtf(ctx, args.lockstep_duration, Path(tmp))
            realtime_designs(Path(tmp), args.rate, args.hop_duration, args.realtime_duration)
    finally:
        rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == "__main__":
    sys.exit(main())
