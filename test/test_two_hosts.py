"""Two hosts: the plant ("robot") in one network namespace, controller + reference + recorder ("pc") in
another, over a veth pair (or the delay/loss wire of :mod:`netns_wire`), discovery as the README says.

What is checked, on the stamps and on what the plant applied (no timed assertions):

* lockstep across the hosts equals the offline core to 1e-9 (the bag, recorded on the pc side), with
  LOCALHOST + static peers and with SUBNET discovery, and under 10 % frame loss (RELIABLE: no sample
  lost or duplicated in the bag);
* realtime, the link down for 200 ms: the watchdog applies exactly 0 N, never a command older than
  ``node.command_timeout`` of robot time, and the loop resumes; the plant's log says so;
* realtime, a 20 ms delay each way (round trip twice the timeout): the commands arrive stale and are
  refused, the motor gets exactly 0 N (mostly; where the plant's robot time falls behind the wall clock
  a command can still be valid by its stamp, and is then applied: the test asks for a third);
* a node of a third host on the same domain publishing motor commands is refused (realtime: never
  applied; lockstep: the plant exits 1, "two command sources");
* the Fast DDS of these wheels has no security plugins (SROS2 cannot run here).

Skipped (with the reason) where network namespaces cannot be made.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from netns_helpers import Hosts, Lab, lab_fixture  # noqa: F401 (fixture)
from ros_helpers import REPO, ros_domain_fixture, suite_config  # noqa: F401 (fixture)
from test_nodes_realtime import realtime_config as local_realtime_config

from hopper_sim.bag.reader import TYPESTORE, custom_data, iter_messages, open_reader, read_run
from hopper_sim.closed_loop import simulate
from hopper_sim.config import RunConfig
from hopper_sim.system.node_table import new_run_id, write_params_file
from hopper_sim.system.processes import NodeSet
from hopper_sim.system.session import UPSTREAM, command_of, record_lockstep, recorder_matched, recorder_progress

TOL = 1e-9
PC_SIDE = {"controller": "pc", "reference": "pc", "recorder": "pc"}
PLACEMENT = {"plant": "robot", **PC_SIDE, "intruder": "intruder"}
LOSSY_PROFILE = REPO / "config" / "fastdds_lossy_link.xml"
COMMANDER = Path(__file__).with_name("netns_commander.py")
IMPOSTOR_N = 4321.0
WAIT_S = 90.0
GRID = ("body/pose", "body/twist", "toe/pose", "toe/twist", "toe/force", "reference/toe_pose",
        "reference/toe_twist", "motor/force_command", "plant/applied_force")
PLANT_TOPICS = ("toe/force", "plant/applied_force", "plant/refused_commands")
WATCHDOG_LINE = "no valid motor command for"
ACTIVE_LINE = "motor commands received: control active"


# --- helpers -------------------------------------------------------------------------------------

def lockstep_config(*assignments: str) -> RunConfig:
    return suite_config("node.mode=lockstep", "sim.duration=0.3", *assignments)


def realtime_config(*assignments: str) -> RunConfig:
    """As the local realtime tests: 250 Hz with controller.preflight=warn (plumbing, not flight)."""
    return local_realtime_config(*assignments)


def log(nodes: NodeSet, name: str) -> str:
    return "\n".join(nodes.children[name].lines) if name in nodes.children else ""


def logs(nodes: NodeSet) -> str:
    return "\n".join(f"--- {n}\n" + "\n".join(ch.lines[-40:]) for n, ch in nodes.children.items())


def topic_values(bag: Path, relative: str) -> tuple[dict[int, float], int]:
    """``{header stamp ns: force.z}`` of a WrenchStamped contract topic in the bag, and its message count."""
    values: dict[int, float] = {}
    count = 0
    for m in iter_messages(bag, [f"/hopper/{relative}"]):
        msg = TYPESTORE.deserialize_cdr(m.data, m.msgtype)
        values[msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec] = msg.wrench.force.z
        count += 1
    return values, count


def bag_gaps(bag: Path) -> dict:
    reader = open_reader(bag)
    try:
        return json.loads(custom_data(reader).get("hopper.gaps", "{}"))
    finally:
        reader.close()


def uint_values(bag: Path, relative: str) -> list[int]:
    return [TYPESTORE.deserialize_cdr(m.data, m.msgtype).data for m in iter_messages(bag, [f"/hopper/{relative}"])]


def assert_bag_is_the_offline_run(bag: Path, cfg: RunConfig) -> set[int]:
    """Every grid topic has every sample 0..n-1, a sample twice only as a byte-identical copy (the
    plant's re-send of a sample whose command did not come within node.resend_period), and every
    signal equals the offline core to 1e-9. Returns the stamps (ns) that were re-sent."""
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    period_ns = round(cfg.timing.period * 1e9)
    expected = [k * period_ns for k in range(n)]
    resent: set[int] = set()
    for rel in GRID:
        copies: dict[int, set[bytes]] = {}
        for stamp, data in _stamped(bag, rel):
            copies.setdefault(stamp, set()).add(data)
        assert sorted(copies) == expected, f"{rel}: {len(copies)} distinct samples of {n}"
        differing = [k for k, v in copies.items() if len(v) > 1]
        assert not differing, f"{rel}: samples {differing[:5]} recorded twice with different contents"
    for rel in GRID[:5]:  # the state topics: what the plant re-sends
        resent |= {stamp for stamp, count in Counter(s for s, _ in _stamped(bag, rel)).items() if count > 1}
    gaps = bag_gaps(bag)
    assert all(gaps[t]["missing_start"] == 0 and gaps[t]["missing_inside"] == 0 for t in GRID), gaps
    run = read_run(bag)
    offline = simulate(cfg)
    lim = cfg.robot.max_motor_force
    for name, got in run.signals.items():
        if name == "t":
            np.testing.assert_allclose(got, offline.t[:n], rtol=0, atol=TOL)
            continue
        want = np.clip(offline.f_applied, -lim, lim) if name == "f_applied" else getattr(offline, name)
        np.testing.assert_allclose(got, want[:n], rtol=0, atol=TOL, err_msg=name)
    assert np.ptp(run.signals["f_motor"]) > 1.0  # not two flat lines
    return resent


def _stamped(bag: Path, relative: str) -> list[tuple[int, bytes]]:
    out = []
    for m in iter_messages(bag, [f"/hopper/{relative}"]):
        msg = TYPESTORE.deserialize_cdr(m.data, m.msgtype)
        out.append((msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, m.data))
    return out


def start_realtime(nodes: NodeSet, cfg: RunConfig, tmp: Path, bag: Path) -> None:
    """pc side first (recorder, reference, controller), then the plant once the recorder has matched the
    pc side's writers; returns when control is active and the recorder has matched the plant's too."""
    cfg = cfg.with_values({"bag.output": str(bag), "node.run_id": new_run_id()})
    params = write_params_file(cfg, tmp / "params.yaml")
    for name in ("recorder", "reference", "controller"):
        nodes.start(name, command_of(name, params))
    matched = lambda topics: set(topics) <= recorder_matched(nodes.children["recorder"].lines)  # noqa: E731
    wait_for(nodes, lambda: matched(UPSTREAM), "the recorder to match the pc side")
    nodes.start("plant", command_of("plant", params))
    wait_for(nodes, lambda: ACTIVE_LINE in log(nodes, "plant") and matched((*UPSTREAM, *PLANT_TOPICS)),
             "control to become active, recorded")


def wait_for(nodes: NodeSet, done, what: str, timeout: float = WAIT_S) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        died = [n for n, ch in nodes.children.items() if ch.returncode is not None and not ch.stopping]
        assert not died, f"{died} exited while waiting for {what}\n{logs(nodes)}"
        assert time.monotonic() < deadline, f"no {what} after {timeout} s\n{logs(nodes)}"
        time.sleep(0.05)


def stop_recording(nodes: NodeSet) -> None:
    """Stop the loop, then the recorder (it drains, closes the bag, exits 0)."""
    for name in ("plant", "controller", "reference"):
        nodes.stop(name)
    assert nodes.stop("recorder", timeout=15.0) == 0, log(nodes, "recorder")


def zero_runs(applied: dict[int, float]) -> list[list[int]]:
    """Maximal runs of consecutive applied samples of exactly 0 N (stamps), after control began."""
    stamps = sorted(applied)
    first_active = next((s for s in stamps if applied[s] != 0.0), None)
    runs: list[list[int]] = []
    current: list[int] = []
    for s in stamps:
        if first_active is None or s < first_active:
            continue
        if applied[s] == 0.0:
            current.append(s)
        elif current:
            runs.append(current)
            current = []
    if current:
        runs.append(current)
    return runs


def assert_watchdog_invariant(applied: dict[int, float], commands: dict[int, float], cfg: RunConfig) -> int:
    """Every non-zero applied force is a command of a sample no older than ``node.command_timeout``
    (robot time, by stamps); the number of such samples."""
    timeout_ns = round(cfg.node.command_timeout * 1e9)
    lim = cfg.robot.max_motor_force
    cmd_stamps = np.array(sorted(commands), dtype=np.int64)
    active = 0
    for t, f in applied.items():
        if f == 0.0:
            continue
        lo = np.searchsorted(cmd_stamps, t - timeout_ns, side="left")
        hi = np.searchsorted(cmd_stamps, t, side="right")
        valid = [s for s in cmd_stamps[lo:hi] if math.copysign(min(abs(commands[s]), lim), commands[s]) == f]
        assert valid, f"applied {f} N at {t * 1e-9:.6f} s: no command of the last {cfg.node.command_timeout} s has it"
        active += 1
    return active


# --- lockstep --------------------------------------------------------------------------------------

@pytest.mark.parametrize("how", ["static", "subnet"])
def test_lockstep_across_two_hosts_equals_the_offline_core(lab: Lab, tmp_path, how):
    """static: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST + ROS_STATIC_PEERS=<the other host>; subnet: SUBNET."""
    hosts = lab.hosts(("robot", "pc"))
    nodes = lab.nodes(hosts, PLACEMENT, how)
    cfg = lockstep_config("controller.mode=force_limit", "scenario.name=drop", "timing.command_delay_samples=1")
    rec = record_lockstep(nodes, cfg, tmp_path / "bag", tmp_path, run_timeout=120.0)
    assert rec.received == rec.written
    assert_bag_is_the_offline_run(rec.bag, cfg)


def test_lockstep_survives_ten_percent_frame_loss(lab: Lab, tmp_path):
    """10 % of the frames dropped each way: RELIABLE repairs them (with the lossy-link Fast DDS profile,
    fast enough that the plant never re-sends a sample); the bag is the offline run, every sample once."""
    hosts = lab.hosts(("robot", "pc"), wire=True)
    hosts.impair(delay_ms=1.0, loss=0.10)
    nodes = lab.nodes(hosts, PLACEMENT, "static", extra={"FASTDDS_DEFAULT_PROFILES_FILE": str(LOSSY_PROFILE)})
    cfg = lockstep_config("node.resend_period=2.0")  # a re-send would put a second copy of a sample in the bag
    rec = record_lockstep(nodes, cfg, tmp_path / "bag", tmp_path, run_timeout=150.0)
    stop = nodes.stop_all()
    hosts.close()
    dropped = int(hosts.wire_stats().split("dropped=")[1])
    assert dropped > 300, hosts.wire_stats()  # the loss happened (about 10 % of some 10,000 frames)
    assert rec.received == rec.written and not nodes.failed(stop)
    resent = assert_bag_is_the_offline_run(rec.bag, cfg)
    # Loss is repaired by RELIABLE, not by the plant's re-send: at most sample 0 is re-sent, at the start
    # (on a loaded machine the controller may match the plant's writers more than resend_period late).
    assert resent <= {0}, f"samples re-sent after loss: {sorted(resent)[:10]}"


# --- realtime --------------------------------------------------------------------------------------

def test_realtime_link_down_gives_exactly_zero_newtons_then_resumes(lab: Lab, tmp_path):
    """With the lossy-link profile: without it the frames lost while the link was down are repaired only
    at the next heartbeat (3 s), RELIABLE readers wait for them in order, and by then the plant's
    KEEP_LAST 100 writer has dropped them (gaps in the bag, a late resume)."""
    hosts = lab.hosts(("robot", "pc"))
    nodes = lab.nodes(hosts, PLACEMENT, "static", extra={"FASTDDS_DEFAULT_PROFILES_FILE": str(LOSSY_PROFILE)})
    cfg = realtime_config()
    bag = tmp_path / "bag"
    start_realtime(nodes, cfg, tmp_path, bag)
    time.sleep(1.0)  # run a while (not an assertion)
    hosts.link("robot", up=False)
    time.sleep(0.2)
    hosts.link("robot", up=True)
    plant_log = lambda: log(nodes, "plant")  # noqa: E731
    wait_for(nodes, lambda: plant_log().count(ACTIVE_LINE) >= 2, "the loop to resume")
    time.sleep(2.0)
    stop_recording(nodes)

    applied, _ = topic_values(bag, "plant/applied_force")
    commands, _ = topic_values(bag, "motor/force_command")
    gaps = bag_gaps(bag)["plant/applied_force"]
    assert gaps["missing_inside"] == 0, gaps  # every applied sample of the outage reached the bag later
    active = assert_watchdog_invariant(applied, commands, cfg)
    runs = zero_runs(applied)
    assert runs, "the watchdog never applied 0 N"
    outage = max(runs, key=len)
    period_ns = round(cfg.timing.period * 1e9)
    assert len(outage) >= 10, [len(r) for r in runs]  # 200 ms down: tens of periods (a loaded machine: fewer)
    before = [s for s in commands if s < outage[0]]
    timeout_ns = round(cfg.node.command_timeout * 1e9)
    # the last command computed before the zeros is at most command_timeout (+ one period) older
    assert outage[0] - max(before) <= timeout_ns + period_ns, (outage[0], max(before))
    after = [s for s in applied if s > outage[-1] and applied[s] != 0.0]
    assert len(after) >= 50, "the loop did not resume"
    assert active > 100
    text = plant_log()
    down = text.index(WATCHDOG_LINE, text.index(ACTIVE_LINE))
    assert ACTIVE_LINE in text[down:], text[-3000:]  # watchdog, then control active again


def test_realtime_with_a_round_trip_beyond_the_timeout_never_applies_a_stale_command(lab: Lab, tmp_path):
    """20 ms each way (40 ms round trip, twice node.command_timeout): commands arrive stale, are refused,
    and the motor gets exactly 0 N; with 1 ms each way the same loop is in control. Never, in either,
    is a command older than node.command_timeout applied (by the stamps)."""
    hosts = lab.hosts(("robot", "pc"), wire=True)
    nodes = lab.nodes(hosts, PLACEMENT, "static")
    cfg = realtime_config()
    bag = tmp_path / "bag"
    hosts.impair(delay_ms=1.0)
    start_realtime(nodes, cfg, tmp_path, bag)
    # 3 s of robot time with the short round trip, not 1 s of wall time: under load the user-space wire and
    # the loop are slower, and one run had only 49 periods in control in that second (the check is > 50)
    rec = nodes.children["recorder"]
    start = recorder_progress(rec.lines) or 0.0
    wait_for(nodes, lambda: (recorder_progress(rec.lines) or 0.0) >= start + 3.0, "3 s of robot time recorded")
    hosts.impair(delay_ms=20.0)
    wait_for(nodes, lambda: "refused motor command (stale)" in log(nodes, "plant"), "stale refusals")
    time.sleep(1.5)
    stop_recording(nodes)
    applied, _ = topic_values(bag, "plant/applied_force")
    commands, _ = topic_values(bag, "motor/force_command")
    active = assert_watchdog_invariant(applied, commands, cfg)
    assert active > 50  # controlled while the round trip was short
    first_stale = re.search(r"refused motor command \(stale\).* at plant time ([0-9.]+) s", log(nodes, "plant"))
    assert first_stale, log(nodes, "plant")
    late = [f for t, f in applied.items() if t > float(first_stale.group(1)) * 1e9]
    # From then on the motor is mostly at 0 N: 99 % of the periods in bench/two_hosts.py, but where the
    # plant's robot time falls behind the wall clock (a loaded machine: 68 % seen) a command is still
    # valid by its stamp and applied, so the margin is a third.
    assert len(late) >= 100 and late.count(0.0) >= len(late) / 3, (late.count(0.0), len(late))
    assert max(uint_values(bag, "plant/refused_commands")) >= 50


# --- a third host on the domain ----------------------------------------------------------------------

def commander(nodes: NodeSet, duration: float) -> None:
    nodes.start("intruder", [sys.executable, str(COMMANDER), "--force", str(IMPOSTOR_N), "--duration", str(duration)])


def test_a_third_host_never_drives_the_motor_in_realtime(lab: Lab, tmp_path):
    hosts = lab.hosts(("robot", "pc", "intruder"))
    nodes = lab.nodes(hosts, PLACEMENT, "static")
    cfg = realtime_config()
    bag = tmp_path / "bag"
    start_realtime(nodes, cfg, tmp_path, bag)
    commander(nodes, 60.0)
    named = lambda: any("refused motor command (foreign)" in line and "/hopper/intruder" in line  # noqa: E731
                        for line in nodes.children["plant"].lines)
    wait_for(nodes, named, "a foreign refusal naming the intruder")
    time.sleep(1.0)  # more of them (not an assertion)
    assert nodes.stop("intruder") == 0, log(nodes, "intruder")
    stop_recording(nodes)
    applied, _ = topic_values(bag, "plant/applied_force")
    assert IMPOSTOR_N not in applied.values()
    assert sum(1 for f in applied.values() if f != 0.0) > 100  # the controller kept control
    counts = re.findall(r"motor commands refused: \d+ \([^)]*foreign (\d+)", log(nodes, "plant"))  # the last: at exit
    assert counts and int(counts[-1]) >= 10, log(nodes, "plant")[-2000:] + log(nodes, "intruder")
    assert max(uint_values(bag, "plant/refused_commands")) >= int(counts[-1])


def test_a_third_host_commanding_a_lockstep_run_stops_it(lab: Lab, tmp_path):
    hosts = lab.hosts(("robot", "pc", "intruder"))
    nodes = lab.nodes(hosts, PLACEMENT, "static")
    cfg = lockstep_config("sim.duration=20.0")
    params = write_params_file(cfg, tmp_path / "params.yaml")
    for name in ("reference", "controller"):
        nodes.start(name, command_of(name, params))
    commander(nodes, 60.0)
    nodes.start("plant", command_of("plant", params))
    assert nodes.wait("plant", WAIT_S) == 1, log(nodes, "plant")
    text = log(nodes, "plant")
    assert "lockstep refuses to run with two command sources" in text and "/hopper/intruder" in text
    assert "ROS_DOMAIN_ID" in text


# --- security --------------------------------------------------------------------------------------

SECURITY_FILES = ("identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem", "governance.p7s",
                  "permissions.p7s")


def test_the_fast_dds_of_these_wheels_has_no_security_plugins(tmp_path):
    """With ROS_SECURITY_ENABLE=true and an enclave (placeholder files: the check comes before they are
    read), creating a node fails: SROS2 cannot run in this venv. Fails when a wheel gains the plugins
    (then the README's security section must change)."""
    enclave = tmp_path / "keystore" / "enclaves" / "hopper" / "plant"
    enclave.mkdir(parents=True)
    for name in SECURITY_FILES:
        (enclave / name).write_text("placeholder\n")
    from hopper_sim.system.processes import node_command, ros_env

    env = ros_env(0) | {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce",
                        "ROS_SECURITY_KEYSTORE": str(tmp_path / "keystore"),
                        "ROS_SECURITY_ENCLAVE_OVERRIDE": "/hopper/plant"}
    done = subprocess.run(node_command("hopper_sim", "plant"), env=env, capture_output=True, text=True, timeout=60)
    out = done.stdout + done.stderr
    assert done.returncode != 0, out[-2000:]
    assert "Found security directory" in out and "This Fast DDS version doesn't have the security libraries" in out
