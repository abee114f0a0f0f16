"""Benchmark: the loop across two hosts (network namespaces), with delay and loss (prints figures; no pass/fail).

The plant runs in the "robot" namespace, controller + reference + recorder in the "pc" namespace
(test/netns_helpers.py; discovery LOCALHOST + ROS_STATIC_PEERS). Links: ``one host`` (every node in one
namespace, for comparison), ``veth`` (a veth pair), ``wire D ms / L %`` (test/netns_wire.py: a user-space
cable adding D ms each way and dropping L % of the frames each way; this kernel has no netem).

* lockstep: wall seconds per control period, from the plant's "starting" and "complete" log stamps, and
  whether the bag has every sample exactly once;
* realtime at ``--rate`` Hz for ``--duration`` s: the plant's command latency (publishing state k to
  receiving command k, p50/p99, as it logs at shutdown) and the share of periods the watchdog held at 0 N
  (from the bag's ``plant/applied_force``, after control first became active).

Needs root. Usage: nice -n 10 .venv/bin/python bench/two_hosts.py [--duration 6] [--rate 250] [--only realtime]
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE / "test"))
from netns_helpers import HostNodeSet, Hosts, netns_unavailable, remove_leftovers  # noqa: E402
from ros_helpers import reserve_domain_id, suite_config  # noqa: E402

from hopper_sim.bag.reader import TYPESTORE, iter_messages  # noqa: E402
from hopper_sim.system.node_table import write_params_file  # noqa: E402
from hopper_sim.system.session import UPSTREAM, command_of, record_lockstep, recorder_matched  # noqa: E402

SPLIT = {"plant": "robot", "controller": "pc", "reference": "pc", "recorder": "pc"}
ONE = {name: "robot" for name in SPLIT}
LOSSY = {"FASTDDS_DEFAULT_PROFILES_FILE": str(HERE / "config" / "fastdds_lossy_link.xml")}
STAMP = re.compile(r"\[(\d+\.\d+)\]")
LATENCY = re.compile(r"command latency p50 ([0-9.]+) ms p99 ([0-9.]+) ms")
LINKS = [  # (label, wire impairment or None for a veth, placement, extra environment)
    ("one host", None, ONE, {}),
    ("veth", None, SPLIT, {}),
    ("wire 0 ms", (0.0, 0.0), SPLIT, {}),
    ("wire 1 ms", (1.0, 0.0), SPLIT, {}),
    ("wire 5 ms", (5.0, 0.0), SPLIT, {}),
    ("wire 20 ms", (20.0, 0.0), SPLIT, {}),
    ("wire 1 % loss", (0.0, 0.01), SPLIT, {}),
    ("wire 1 % loss, lossy profile", (0.0, 0.01), SPLIT, LOSSY),
    ("wire 10 % loss, lossy profile", (0.0, 0.10), SPLIT, LOSSY),
]


def log_time(lines: list[str], text: str) -> float | None:
    for line in lines:
        if text in line and (m := STAMP.search(line)):
            return float(m.group(1))
    return None


def setup(impair, placement, extra, domain: int) -> tuple[Hosts, HostNodeSet]:
    hosts = Hosts(("robot", "pc"), wire=impair is not None)
    if impair is not None:
        hosts.impair(*impair)
    return hosts, HostNodeSet(hosts, placement, domain, "static", extra)


def lockstep(label, impair, placement, extra, domain: int, tmp: Path, duration: float) -> str:
    cfg = suite_config("node.mode=lockstep", f"sim.duration={duration}")
    n = round(duration * cfg.timing.control_rate_hz)
    hosts, nodes = setup(impair, placement, extra, domain)
    try:
        rec = record_lockstep(nodes, cfg, tmp / "bag", tmp, run_timeout=300.0)
        lines = nodes.children["plant"].lines
        start, end = log_time(lines, "matched: starting"), log_time(lines, "lockstep run complete")
        stamps = list(iter_messages(rec.bag, ["/hopper/toe/force"]))
        per = (end - start) / n * 1e3 if start and end else float("nan")
        resent = sum(1 for line in lines if "duplicate" in line)
        return (f"{label:32s} lockstep {per:7.2f} ms/period  toe/force in bag {len(stamps)}/{n}"
                f"{'  (re-sends: ' + str(len(stamps) - n) + ')' if len(stamps) != n or resent else ''}")
    except Exception as exc:
        return f"{label:32s} lockstep failed: {str(exc).splitlines()[0]}"
    finally:
        nodes.stop_all(timeout=3.0)
        hosts.close()


def realtime(label, impair, placement, extra, domain: int, tmp: Path, duration: float, rate: float) -> str:
    cfg = suite_config(  # capacity, not flight: controller.preflight=warn (250 Hz is refused otherwise)
        "node.mode=realtime", f"timing.control_rate_hz={rate}", "controller.preflight=warn",
        f"bag.output={tmp / 'rt_bag'}",
    )
    params = write_params_file(cfg, tmp / "rt_params.yaml")
    hosts, nodes = setup(impair, placement, extra, domain)
    try:
        for name in ("recorder", "reference", "controller"):
            nodes.start(name, command_of(name, params))
        _wait(lambda: set(UPSTREAM) <= recorder_matched(nodes.children["recorder"].lines), 60.0)
        nodes.start("plant", command_of("plant", params))
        _wait(lambda: any("control active" in x for x in nodes.children["plant"].lines), 60.0)
        time.sleep(duration)
        for name in ("plant", "controller", "reference"):
            nodes.stop(name)
        nodes.stop("recorder", timeout=15.0)
        m = LATENCY.search("\n".join(nodes.children["plant"].lines))
        applied = {}
        for msg in iter_messages(tmp / "rt_bag", ["/hopper/plant/applied_force"]):
            w = TYPESTORE.deserialize_cdr(msg.data, msg.msgtype)
            applied[w.header.stamp.sec * 10**9 + w.header.stamp.nanosec] = w.wrench.force.z
        stamps = sorted(applied)
        first = next((i for i, s in enumerate(stamps) if applied[s] != 0.0), len(stamps))
        tail = [applied[s] for s in stamps[first:]]
        zero = 100.0 * tail.count(0.0) / len(tail) if tail else float("nan")
        lat = f"latency p50 {float(m.group(1)):6.2f} ms p99 {float(m.group(2)):6.2f} ms" if m else "no latency line"
        return f"{label:32s} realtime {rate:g} Hz  {lat}  0 N in {zero:5.1f} % of {len(tail)} periods"
    except Exception as exc:
        return f"{label:32s} realtime failed: {str(exc).splitlines()[0]}"
    finally:
        nodes.stop_all(timeout=3.0)
        hosts.close()


def _wait(done, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            raise TimeoutError(f"not ready after {timeout} s")
        time.sleep(0.05)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=6.0, help="realtime wall seconds per link")
    ap.add_argument("--lockstep-duration", type=float, default=0.3, help="simulated seconds per lockstep run")
    ap.add_argument("--rate", type=float, default=250.0)
    ap.add_argument("--only", choices=("lockstep", "realtime"))
    args = ap.parse_args()
    if (why := netns_unavailable()) is not None:
        print(f"cannot run: {why}")
        return 2
    remove_leftovers()
    domain = reserve_domain_id()
    out = []
    for label, impair, placement, extra in LINKS:
        with tempfile.TemporaryDirectory() as tmp:
            if args.only != "realtime":
                out.append(lockstep(label, impair, placement, extra, domain, Path(tmp), args.lockstep_duration))
                print(out[-1], flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            if args.only != "lockstep":
                out.append(realtime(label, impair, placement, extra, domain, Path(tmp), args.duration, args.rate))
                print(out[-1], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
