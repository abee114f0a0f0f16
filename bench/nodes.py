"""Benchmark of the node suite over real DDS (prints figures; no pass/fail).

* lockstep: real-time factor at the control rate (simulated seconds per wall second), from the
  arrival times of the plant's per-period diagnostic at a client.
* realtime: command latency (the plant's wall time from publishing state k to receiving command
  k) p50/p99 and the share of missed control periods (the plant's next tick came before command
  k), as the plant logs them at shutdown, over ``--realtime-duration`` wall seconds.

Usage: .venv/bin/python bench/nodes.py [--lockstep-duration 2] [--realtime-duration 30]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.context import Context

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from ros_helpers import ContractClient, reserve_domain_id, start_observed, suite_config

from hopper_msgs import contract as c
from hopper_sim.system.processes import NodeSet, ros_env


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


def realtime_latency(ctx: Context, duration: float, tmp: Path, rate_hz: float) -> None:
    # capacity, not flight: the pre-flight would refuse the rates below 737 Hz (one sample of delay)
    cfg = suite_config("node.mode=realtime", f"timing.control_rate_hz={rate_hz}", "controller.preflight=warn")
    client = ContractClient(ctx, "bench_realtime", topics=(c.APPLIED_FORCE,))
    try:
        with NodeSet(env=ros_env(int(os.environ["ROS_DOMAIN_ID"])), out=None) as nodes:
            start_observed(nodes, client, cfg, tmp)
            client.spin_until(lambda: len(client.applied) > 0, 60.0, nodes)
            first = max(client.applied)
            t0 = time.monotonic()
            client.spin_for(duration)
            wall = time.monotonic() - t0
            last = max(client.applied)
            nodes.stop_all()
            plant_log = nodes.children["plant"].lines
    finally:
        client.close()
    applied = np.array([f for ns, f in client.applied.items() if first < ns <= last])
    rate = cfg.timing.control_rate_hz
    print(f"realtime at {rate:g} Hz over {wall:.1f} s wall: plant stepped {(last - first) * 1e-9:.2f} s simulated "
          f"({applied.size / wall:.0f} periods per wall second of {rate:g})")
    summary = next((line.split("]: ", 1)[-1] for line in plant_log if "realtime loop:" in line), "no summary")
    print(f"  plant: {summary}")
    print(f"  periods with 0 N applied: {100 * np.mean(applied == 0.0):.2f} %, watchdog warnings (throttled 1/s): "
          f"{sum('no valid motor command' in line for line in plant_log)}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lockstep-duration", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--realtime-duration", type=float, default=30.0, help="wall seconds per rate")
    parser.add_argument(
        "--realtime-rates", type=float, nargs="+", default=[1000.0, 250.0], metavar="HZ",
        help="control rates of the realtime runs, measured one after the other in this run",
    )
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
            for rate in args.realtime_rates:
                realtime_latency(ctx, args.realtime_duration, Path(tmp), rate)
    finally:
        rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == "__main__":
    sys.exit(main())
