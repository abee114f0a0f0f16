"""The recorder over real DDS: zero loss in a 1 kHz lockstep run, clean SIGINT close, SIGKILL + repair."""

from __future__ import annotations

import json
import signal
import time

import numpy as np
import yaml
from ros_helpers import (  # noqa: F401 (fixtures)
    client_fixture,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    suite_config,
)
from rosbags.rosbag2 import Reader

from hopper_msgs import contract as c
from hopper_msgs.ros.conversions import stamp_ns, to_stamp
from hopper_sim.bag.reader import read_run
from hopper_sim.bag.repair import repair
from hopper_sim.closed_loop import simulate
from hopper_sim.system.node_table import write_params_file
from hopper_sim.system.session import UPSTREAM, command_of, record_lockstep, recorder_matched, recorder_progress

STAMPED = (*c.STATE_TOPICS, *c.REFERENCE_TOPICS, c.MOTOR_COMMAND, c.APPLIED_FORCE)


def bag_stamps(bag) -> dict[str, list[int]]:
    """Header stamps of every stamped contract topic in the bag, in bag order (duplicates kept)."""
    from hopper_sim.bag.writer import TYPESTORE

    out: dict[str, list[int]] = {t: [] for t in STAMPED}
    with Reader(bag) as r:
        for conn, _, data in r.messages():
            rel = conn.topic.removeprefix(c.NAMESPACE + "/")
            if rel in out:
                msg = TYPESTORE.deserialize_cdr(data, conn.msgtype)
                out[rel].append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
    return out


def test_lockstep_1khz_recording_loses_nothing(node_set, client, tmp_path):
    cfg = suite_config("sim.duration=0.5")
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    subs = [client.subscriptions[t] for t in UPSTREAM]
    ready = lambda: client.spin_until(lambda: all(s.get_publisher_count() for s in subs), 0.05)  # noqa: E731
    rec = record_lockstep(node_set, cfg, tmp_path / "bag", tmp_path, extra_subscribers=1, ready=ready)
    # the client is a Python reader of ten topics and may still be working through its queue
    client.spin_until(lambda: len(client.applied) >= n and all(len(client.state[t]) >= n for t in c.STATE_TOPICS), 10.0)
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = json.loads(meta["custom_data"]["hopper.recorder"])
    assert rec.received == rec.written == counts["written"] == meta["message_count"] > 0
    stamps = bag_stamps(tmp_path / "bag")
    samples = [stamp_ns(to_stamp(k * cfg.timing.period)) for k in range(n)]
    seen_by_client = {
        **{t: client.state[t] for t in c.STATE_TOPICS},
        **{t: client.reference[t] for t in c.REFERENCE_TOPICS},
        c.MOTOR_COMMAND: client.command,
        c.APPLIED_FORCE: client.applied,
    }
    for topic in STAMPED:
        assert sorted(set(stamps[topic])) == sorted(seen_by_client[topic]), topic  # what was published
        assert set(samples) <= set(stamps[topic]), f"{topic}: samples missing"
    with Reader(tmp_path / "bag") as r:
        alpha_count = r.topics[f"{c.NAMESPACE}/{c.ALPHA}"].msgcount
    client.spin_until(lambda: len(client.alpha) >= alpha_count, 5.0)  # the client may lag the recorder
    assert alpha_count == len(client.alpha)


def test_sigkill_then_repair_keeps_the_flushed_prefix(node_set, tmp_path):
    cfg = suite_config("sim.duration=3.0", "bag.flush_period=0.2").with_values(
        {"node.min_subscribers": 2, "bag.output": str(tmp_path / "bag")}
    )
    params = write_params_file(cfg, tmp_path / "params.yaml")
    for name in ("recorder", "reference", "controller"):
        node_set.start(name, command_of(name, params))
    rec = node_set.children["recorder"]
    deadline = time.monotonic() + 60
    while not set(UPSTREAM) <= recorder_matched(rec.lines):
        assert time.monotonic() < deadline, "\n".join(rec.lines)
        time.sleep(0.05)
    node_set.start("plant", command_of("plant", params))
    while (recorder_progress(rec.lines) or 0.0) < 0.3:
        assert time.monotonic() < deadline and node_set.children["plant"].returncode is None, "\n".join(rec.lines)
        time.sleep(0.05)
    time.sleep(0.5)  # > 2 flush periods after at least 0.3 s of samples
    node_set.signal("recorder", signal.SIGKILL)
    assert node_set.wait("recorder", 10) == -signal.SIGKILL
    done = repair(tmp_path / "bag")
    kept = done.kept
    assert done.backup is not None and done.backup.is_dir()  # the killed original is kept
    run = read_run(tmp_path / "bag")
    m = len(run.signals["t"])
    assert kept > 0 and m >= 300
    np.testing.assert_allclose(run.signals["t"], np.arange(m) * cfg.timing.period, rtol=0, atol=1e-9)  # no gap
    offline = simulate(cfg)
    for name in ("z_b", "z_t", "f_contact", "f_motor", "alpha"):
        np.testing.assert_allclose(run.signals[name], getattr(offline, name)[:m], rtol=0, atol=1e-9, err_msg=name)
    assert run.params["sim.duration"] == 3.0  # the parameters survived the crash


def test_sigterm_closes_the_bag_cleanly(node_set, tmp_path):
    cfg = suite_config("bag.storage=sqlite3").with_values({"bag.output": str(tmp_path / "bag")})
    params = write_params_file(cfg, tmp_path / "params.yaml")
    node_set.start("recorder", command_of("recorder", params))
    rec = node_set.children["recorder"]
    deadline = time.monotonic() + 30
    while not any("recording" in line for line in rec.lines):
        assert time.monotonic() < deadline and rec.returncode is None, "\n".join(rec.lines)
        time.sleep(0.05)
    node_set.signal("recorder", signal.SIGTERM)
    assert node_set.wait("recorder", 15) == 0, "\n".join(rec.lines)
    assert "received 0, written 0 messages" in rec.lines[-1]
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "sqlite3" and len(meta["topics_with_message_count"]) == len(c.TOPICS)
    with Reader(tmp_path / "bag") as r:
        assert r.message_count == 0 and f"{c.NAMESPACE}/{c.TOE_FORCE}" in r.topics


def test_the_bag_carries_the_parameters_the_nodes_ran_with_not_the_recorders(node_set, tmp_path):
    """A recorder started on its own (as `ros2 run hopper_sim recorder` with the default params file) stores
    the plant's and the controller's values, which they publish latched on their */parameters topics."""
    run = suite_config("sim.duration=0.3", "alpha.f_lim=75", "node.min_subscribers=2")
    own = suite_config().with_values({"bag.output": str(tmp_path / "bag")})  # sim.duration 5, f_lim 60
    assert own.sim.duration != run.sim.duration and own.alpha.f_lim != run.alpha.f_lim
    rec_params = write_params_file(own, tmp_path / "recorder.yaml")
    run_params = write_params_file(run, tmp_path / "run.yaml")
    node_set.start("recorder", command_of("recorder", rec_params))
    for name in ("reference", "controller", "plant"):
        node_set.start(name, command_of(name, run_params))
    assert node_set.wait("plant", 120) == 0, "\n".join(node_set.children["plant"].lines)
    assert node_set.stop("recorder", timeout=15.0) == 0, "\n".join(node_set.children["recorder"].lines)
    params = read_run(tmp_path / "bag").params
    assert params["sim.duration"] == 0.3 and params["alpha.f_lim"] == 75.0
    assert params["bag.output"] == str(tmp_path / "bag")  # the recorder's own group is its own
    with Reader(tmp_path / "bag") as r:
        for topic in c.PARAMETER_TOPICS:
            assert r.topics[f"{c.NAMESPACE}/{topic}"].msgcount >= 1, topic
