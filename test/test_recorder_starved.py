"""A recorder starved of CPU (SIGSTOP for a second, then SIGCONT) must lose nothing: issue 9, item 7.

A loaded machine stops a process for a moment; SIGSTOP does the same, deterministically. While the
recorder is stopped its DDS threads neither take nor acknowledge anything, the transport drops what
does not fit, and the samples can only be repaired from the writers' histories afterwards. The
lockstep plant paces on the controller, not on the recorder, so it keeps writing meanwhile.

Each test starts its own processes through the ``node_set`` fixture (stopped by PID even when the test
fails; a stopped recorder is continued in ``finally`` and SIGKILL ends it in any case).
"""

from __future__ import annotations

import json
import signal
import time

import numpy as np
import pytest
import yaml
from ros_helpers import (  # noqa: F401 (fixtures)
    node_set_fixture,
    ros_domain_fixture,
    suite_config,
)
from test_nodes_realtime import realtime_config

from hopper_msgs import contract as c
from hopper_sim.bag.reader import read_run
from hopper_sim.bag.repair import repair
from hopper_sim.closed_loop import simulate
from hopper_sim.system.node_table import write_params_file
from hopper_sim.system.session import (
    UPSTREAM,
    SessionError,
    command_of,
    record_lockstep,
    recorder_matched,
    recorder_progress,
)

STOP_S = 0.8
"""How long the recorder is stopped: 200-300 samples of every topic, more than the 100 a writer history
held before the fix (lockstep runs at 250-400 samples per wall second here while the recorder is stopped;
realtime at 250 Hz). Below the 1 s after which Fast DDS's shared-memory transport declares a silent
listener's port dead: a longer stall takes its recovery path, which is Fast DDS's, not hopper's (once in
about fifteen 1.5 s stalls under load the plant's samples stopped reaching the recorder for good)."""
PLANT_TOPICS = (*c.STATE_TOPICS, c.APPLIED_FORCE)
"""Published by the plant once per period in either mode: complete from the first one received on."""
WAIT_S = 120.0


def stop_for(node_set, name: str, seconds: float = STOP_S) -> None:
    """SIGSTOP node ``name`` for ``seconds``, then SIGCONT (whatever interrupts the sleep)."""
    node_set.signal(name, signal.SIGSTOP)
    try:
        time.sleep(seconds)
    finally:
        node_set.signal(name, signal.SIGCONT)


def bag_gaps(bag) -> dict[str, dict]:
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return json.loads(meta["custom_data"]["hopper.gaps"])


def wait_for(done, what: str, lines: list[str], timeout: float = WAIT_S) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        assert time.monotonic() < deadline, f"timed out {what}:\n" + "\n".join(lines[-30:])
        time.sleep(0.05)


def test_a_recorder_stopped_mid_run_in_lockstep_loses_nothing(node_set, tmp_path):
    cfg = suite_config("sim.duration=2.0")
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    done = {"stopped": False}

    def progress(t: float) -> None:
        if t >= 0.3 and not done["stopped"]:
            done["stopped"] = True
            stop_for(node_set, "recorder")

    try:  # record_lockstep raises if the recorder exits 1, which it does for lockstep samples lost inside the run
        rec = record_lockstep(node_set, cfg, tmp_path / "bag", tmp_path, progress=progress, run_timeout=WAIT_S * 2)
    except SessionError as exc:
        pytest.fail(f"{exc}\n" + "\n".join(node_set.children["recorder"].lines[-15:]))
    assert done["stopped"], "the run ended before the recorder could be stopped"
    assert rec.received == rec.written
    gaps = bag_gaps(tmp_path / "bag")
    for topic in (*PLANT_TOPICS, *c.REFERENCE_TOPICS, c.MOTOR_COMMAND):
        g = gaps[topic]
        assert (g["received"], g["missing_start"], g["missing_inside"]) == (n, 0, 0), f"{topic}: {g}"


def test_a_recorder_stopped_in_realtime_loses_nothing_once_it_is_matched(node_set, tmp_path):
    """Realtime: the loop never waits for the recorder, and the plant's samples from the first one the
    recorder got to the last one are all in the bag (a realtime plant does not wait for subscribers, so
    the start may be missing: that is reported as missing_start, not checked here)."""
    cfg = realtime_config("bag.flush_period=0.2").with_values({"bag.output": str(tmp_path / "bag")})
    params = write_params_file(cfg, tmp_path / "params.yaml")
    for name in ("recorder", "reference", "controller", "plant"):
        node_set.start(name, command_of(name, params))
    rec = node_set.children["recorder"]
    progress = lambda: recorder_progress(rec.lines) or 0.0  # noqa: E731 (complete on every state topic, robot time)
    wait_for(lambda: set(PLANT_TOPICS) <= recorder_matched(rec.lines) and progress() >= 0.3, "recording", rec.lines)
    stop_for(node_set, "recorder")
    resumed = progress()
    try:  # the samples of the stall come back as repairs, some seconds later; then the run goes on for a while
        wait_for(lambda: progress() >= resumed + STOP_S + 1.0, "repairs", rec.lines)
    except AssertionError as exc:  # say which topics are behind: the recorder logs its gaps when it closes
        node_set.stop_all(timeout=5.0)
        raise AssertionError(f"{exc}\n" + "\n".join(line for line in rec.lines if "gaps:" in line)) from None
    for name in ("plant", "controller", "reference"):
        assert node_set.stop(name) == 0, "\n".join(node_set.children[name].lines[-20:])
    assert node_set.stop("recorder", timeout=15.0) == 0, "\n".join(rec.lines[-30:])
    gaps = bag_gaps(tmp_path / "bag")
    for topic in PLANT_TOPICS:
        g = gaps[topic]
        assert g["missing_inside"] == 0 and g["received"] > STOP_S * cfg.timing.control_rate_hz, f"{topic}: {g}"


def test_a_starved_recorder_killed_then_repaired_keeps_a_gap_free_prefix(node_set, tmp_path):
    """The SIGKILL + repair case of the suite under load: the recorder is starved, resumes, is killed;
    the repaired bag must be a prefix of the run without a hole."""
    cfg = suite_config("sim.duration=3.0", "bag.flush_period=0.2").with_values(
        {"node.min_subscribers": 2, "bag.output": str(tmp_path / "bag")}
    )
    params = write_params_file(cfg, tmp_path / "params.yaml")
    for name in ("recorder", "reference", "controller"):
        node_set.start(name, command_of(name, params))
    rec = node_set.children["recorder"]
    wait_for(lambda: set(UPSTREAM) <= recorder_matched(rec.lines), "matching", rec.lines)
    node_set.start("plant", command_of("plant", params))
    wait_for(lambda: (recorder_progress(rec.lines) or 0.0) >= 0.3, "recording", rec.lines)
    stop_for(node_set, "recorder")
    time.sleep(1.0)  # > 2 flush periods: what the recorder got after it resumed is on disk
    assert node_set.children["plant"].returncode is None, "the run ended during the test"
    node_set.signal("recorder", signal.SIGKILL)
    assert node_set.wait("recorder", 10) == -signal.SIGKILL
    repair(tmp_path / "bag")
    run = read_run(tmp_path / "bag")
    m = len(run.signals["t"])
    assert m >= 100
    np.testing.assert_allclose(run.signals["t"], np.arange(m) * cfg.timing.period, rtol=0, atol=1e-9)  # no hole
    offline = simulate(cfg)
    for name in ("z_b", "z_t", "f_contact", "f_motor", "alpha"):
        np.testing.assert_allclose(run.signals[name], getattr(offline, name)[:m], rtol=0, atol=1e-9, err_msg=name)


def test_a_recorder_that_misses_the_end_of_a_lockstep_run_says_so(node_set, tmp_path):
    """The recorder is stopped from mid-run until every writer is gone, so the tail is lost for good (the
    writers wait for its acknowledgments, bounded, then go): it must count the tail as missing and exit 1,
    not close a shorter bag as if it were the whole run."""
    cfg = suite_config("sim.duration=1.5").with_values(
        {"node.min_subscribers": 2, "bag.output": str(tmp_path / "bag")}
    )
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    params = write_params_file(cfg, tmp_path / "params.yaml")
    for name in ("recorder", "reference", "controller"):
        node_set.start(name, command_of(name, params))
    rec = node_set.children["recorder"]
    wait_for(lambda: set(UPSTREAM) <= recorder_matched(rec.lines), "matching", rec.lines)
    node_set.start("plant", command_of("plant", params))
    wait_for(lambda: (recorder_progress(rec.lines) or 0.0) >= 0.3, "recording", rec.lines)
    node_set.signal("recorder", signal.SIGSTOP)
    try:
        assert node_set.wait("plant", WAIT_S) == 0, "\n".join(node_set.children["plant"].lines[-20:])
        for name in ("controller", "reference"):
            node_set.signal(name, signal.SIGINT)
        for name in ("controller", "reference"):
            assert node_set.wait(name, 30.0) == 0, "\n".join(node_set.children[name].lines[-20:])
    finally:
        node_set.signal("recorder", signal.SIGCONT)
    assert "not acknowledged by every reader" in "\n".join(node_set.children["plant"].lines)
    assert node_set.stop("recorder", timeout=15.0) == 1, "\n".join(rec.lines[-30:])
    assert "lockstep samples lost inside the run or at its end" in "\n".join(rec.lines)
    gaps = bag_gaps(tmp_path / "bag")
    for topic in c.STATE_TOPICS:
        g = gaps[topic]
        assert g["missing_end"] > 0 and g["last_k"] + g["missing_end"] == n - 1, f"{topic}: {g}"
