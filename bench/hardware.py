"""Benchmark (not a test): the hopper_hw driver against the device emulator, side by side with the simulator.

Prints, measured in one run on whatever machine runs it (use ``nice -n 10``):

* round trip host -> emulator -> host over the pty: PING/PONG (the link alone) and COMMAND -> the
  sample it caused (emulator clock 'sync'), percentiles over ``--pings`` round trips;
* the 0.08 m drop in ``controller.mode force_limit``: the controlled landing force (touchdown + 10 ms
  until the body stops, the ground truth) against F_lim, the limiter, for the simulator backend and
  the driver with estimated and ideal sensors, emulator clock 'sync' (host-paced, command delay 0,
  compared with the simulator at delay 0) and 'free' (its own 1 kHz clock, compared at delay 1);
* the hop apexes (force_limit, 2.2 s) the same way;
* what was lost on the link and why (emulated drops and bit flips, samples the host missed);
* how long a killed emulator takes to be reported (read timeout 20 ms).

Usage: ``nice -n 10 .venv/bin/python bench/hardware.py [--pings 5000]``.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from hopper_hardware import protocol as pr
from hopper_hardware.driver import HardwareRobot
from hopper_hardware.params import HardwareParams
from hopper_msgs.robot_interface import RobotInterfaceError
from hopper_sim.analysis.landings import check_landing
from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config
from hopper_sim.emulator.loop import run_interface_loop, truth_log
from hopper_sim.emulator.process import start_emulator

DROP = {"scenario.name": "drop", "controller.mode": "force_limit"}
HOP = {"scenario.name": "hop", "controller.mode": "force_limit"}
PAPER_HOP = {"scenario.name": "hop", "controller.mode": "paper"}
CLOSED_LOOP_READ_TIMEOUT = 0.2
"""The closed loops use 0.2 s instead of the default 20 ms: on a loaded shared machine the emulator
process is sometimes not scheduled for more than 20 ms, which the default (rightly) reports as link lost."""


def _driver(emu, **hw) -> HardwareRobot:
    values = {k.split(".", 1)[1]: v for k, v in emu.hardware_values().items()}
    robot = HardwareRobot()
    robot.configure({"hardware": HardwareParams(**({"stamp": "device", "device_watchdog_timeout": 0.5} | values | hw))})
    return robot


def _pct(xs: list[float]) -> str:
    a = np.array(xs) * 1e3
    return f"p50 {np.percentile(a, 50):.3f}  p99 {np.percentile(a, 99):.3f}  max {a.max():.3f} ms  (n={a.size})"


def round_trips(n: int, tmp: Path) -> None:
    print("== round trip over the pty (emulated latency 0, losses 0)")
    quiet = {"emulator.drop_rate": 0.0, "emulator.corrupt_rate": 0.0, "emulator.truth": ""}
    with start_emulator({**quiet, "emulator.clock": "free"}) as emu:
        robot = _driver(emu, read_timeout=1.0)
        pings = [robot.ping(0.1) for _ in range(n)]
        robot.close()
    got = [p for p in pings if p is not None]
    print(f"PING -> PONG (free clock)        {_pct(got)}, {n - len(got)} unanswered,"
          f" {sum(p > 0.0005 for p in got) / max(len(got), 1) * 100:.1f} % over 0.5 ms")
    with start_emulator({**quiet, "emulator.clock": "sync"}) as emu:
        robot = _driver(emu, read_timeout=1.0)
        robot.activate()
        trips = []
        robot.read(0.0)
        for _ in range(n):
            t0 = time.perf_counter()
            robot.write(0.0)
            robot.read(0.0)  # waits for the sample the command caused
            trips.append(time.perf_counter() - t0)
        robot.close()
    print(f"COMMAND -> its sample (sync)     {_pct(trips)}, {sum(t > 0.02 for t in trips)} over 20 ms"
          " (read_timeout 1 s here)")


def _hw_run(values: dict, seconds: float, tmp: Path, **hw):
    cfg = load_config(None, values=values)
    if cfg.scenario.name == "drop":
        hw.setdefault("initial_toe_height", cfg.scenario.drop_height)
    else:
        hw.setdefault("initial_velocity", -4 * math.pi * cfg.reference.amplitude * cfg.reference.frequency_hz)
    hw.setdefault("read_timeout", CLOSED_LOOP_READ_TIMEOUT)
    truth_file = tmp / "truth.npz"
    with start_emulator({**values, "emulator.truth": str(truth_file)}) as emu:
        robot = _driver(emu, **hw)
        log = run_interface_loop(cfg, robot, seconds)
        stats = robot.stats
        robot.close()
    with np.load(truth_file) as data:
        raw = {k: data[k] for k in data.files}
    return cfg, log, truth_log(raw), stats, raw


def _landing(cfg, log) -> str:
    c = check_landing(log, cfg)
    f = cfg.alpha.f_lim
    lo, hi = (c.window_min_n - f) / f * 100, (c.window_max_n - f) / f * 100
    return (f"{c.window_min_n:6.1f} .. {c.window_max_n:6.1f} N ({lo:+5.1f} % .. {hi:+5.1f} %)  "
            f"limiter {'hit' if c.limiter_hit else 'no '}")


def _apex(cfg, log) -> list[float]:
    limits = (cfg.robot.z_bls, cfg.robot.z_bus, cfg.robot.z_tus)
    return [a for a in run_metrics(vars(log), "hop", limits).hop_apex_m if a > 0.1]


def closed_loops(tmp: Path) -> None:
    losses = []
    for clock, delay in (("sync", 0), ("free", 1)):
        print(f"== emulator clock {clock}: drop 0.08 m, force_limit, F_lim 60 N (simulator at command delay {delay};"
              f" hardware.read_timeout {CLOSED_LOOP_READ_TIMEOUT:g} s)")
        sim_cfg = load_config(None, values={**DROP, "timing.command_delay_samples": delay})
        print(f"{'simulator':<22} {_landing(sim_cfg, simulate(sim_cfg, 0.45))}")
        for sensors in ("estimated", "ideal"):
            cfg, log, truth, stats, raw = _hw_run({**DROP, "emulator.clock": clock}, 0.45, tmp, sensors=sensors)
            print(f"{'hopper_hw ' + sensors:<22} {_landing(cfg, truth)}   (estimate: {_landing(cfg, log)})")
            losses.append((f"drop {clock} {sensors}", stats, raw))
        for hop in (HOP, PAPER_HOP):
            sim_hop = load_config(None, values={**hop, "timing.command_delay_samples": delay})
            sim_apex = _apex(sim_hop, simulate(sim_hop, 2.2))
            mode = hop["controller.mode"]
            print(f"hop apex (toe), {mode}, 2.2 s: simulator {', '.join(f'{a:.4f}' for a in sim_apex)} m")
            for sensors in ("estimated", "ideal"):
                cfg, log, truth, stats, raw = _hw_run({**hop, "emulator.clock": clock}, 2.2, tmp, sensors=sensors)
                apex = _apex(cfg, truth)
                rel = ", ".join(f"{(a - s) / s * 100:+.1f} %" for a, s in zip(apex, sim_apex, strict=False))
                print(f"                       hopper_hw {sensors:<9} {', '.join(f'{a:.4f}' for a in apex)} m ({rel})"
                      f"{'' if len(apex) == len(sim_apex) else f'  {len(apex)} of {len(sim_apex)} hops'}")
                losses.append((f"hop {mode} {clock} {sensors}", stats, raw))
    print("== link losses (emulator.drop_rate = corrupt_rate = 0.001 per frame and direction)")
    for name, s, raw in losses:
        print(f"{name:<30} frames {s['frames']:5d}  emulated: dropped {raw['dropped'].size}, bit-flipped"
              f" {raw['corrupted'].size};  host saw: lost {s['frames_lost']}, CRC errors {s['crc_errors']},"
              f" bad version/length {s['version_errors'] + s['length_errors']}, skipped bytes {s['bytes_skipped']};"
              f" samples missed {s['missed_samples']}")


def kill_detection(tmp: Path, repeat: int = 5) -> None:
    print("== emulator killed (SIGKILL) -> RobotInterfaceError; emulator stopped (SIGSTOP) -> read timeout")
    for sig in (signal.SIGKILL, signal.SIGSTOP):
        took = []
        for _ in range(repeat):
            with start_emulator({"emulator.clock": "free", "emulator.truth": ""}) as emu:
                robot = _driver(emu, reconnect=False)
                robot.activate()
                for _ in range(100):
                    robot.read(0.0)
                    robot.write(0.0)
                os.kill(emu.pid, sig)
                t0 = time.monotonic()
                try:
                    while True:
                        robot.read(0.0)
                        robot.write(0.0)
                except RobotInterfaceError as exc:
                    took.append(time.monotonic() - t0)
                    msg = str(exc)
                finally:
                    if sig == signal.SIGSTOP:
                        os.kill(emu.pid, signal.SIGCONT)
                robot.close()
        print(f"{sig.name:<8} detected after {_pct(took)}: {msg}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pings", type=int, default=5000)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        round_trips(args.pings, tmp)
        closed_loops(tmp)
        kill_detection(tmp)
    sensor = pr.OVERHEAD + pr.PAYLOADS[pr.MsgType.SENSORS][1].size
    print(f"(protocol v{pr.PROTOCOL_VERSION}, frame {sensor} bytes sensor / {pr.OVERHEAD + 4} bytes command)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
