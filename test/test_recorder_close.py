"""The recorder's verdict at close on a lockstep run whose last samples or alphas did not all arrive
(issue 9, item 7: a lockstep bag once held 399 complete samples of 400 and the recorder said nothing).

The recorder node runs in this process and its subscription callbacks are fed serialized contract messages
directly (no DDS, no timing): what arrives is exactly what the test says. Its publishers are never matched
here, so "the run is over" cannot come from the graph; it must come from the run's last sample.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from ros_helpers import ros_context_fixture, ros_domain_fixture  # noqa: F401 (fixtures)
from std_msgs.msg import Float64, String

from hopper_msgs import contract as c
from hopper_sim.analysis.bag_run import sample_gaps
from hopper_sim.bag.reader import BagRun, read_run
from hopper_sim.config import RunConfig
from hopper_sim.nodes.message_types import message_class
from hopper_sim.nodes.recorder import GRID_TOPICS, RecorderNode

RATE_HZ, N = 1000.0, 20


def serialized(topic: str, k: int) -> bytes:
    msg = message_class(c.TOPIC_BY_NAME[topic].type)()
    if topic == c.ALPHA:
        return serialize_message(Float64(data=1.0 - 0.01 * k))
    ns = round(k * 1e9 / RATE_HZ)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    return serialize_message(msg)


@pytest.fixture(name="recorder")
def recorder_fixture(ros_context, tmp_path):
    overrides = [
        Parameter("node.mode", value="lockstep"),
        Parameter("bag.output", value=str(tmp_path / "bag")),
        Parameter("timing.control_rate_hz", value=RATE_HZ),
        Parameter("sim.duration", value=N / RATE_HZ),
    ]
    node = RecorderNode(context=ros_context, parameter_overrides=overrides)
    try:
        yield node
    finally:
        node.destroy_node()


def feed(node: RecorderNode, topic: str, ks) -> None:
    call = node.subs[topic].callback
    for k in ks:
        call(serialized(topic, k))


def record_run(node: RecorderNode, skip: dict[str, set[int]]) -> None:
    """The plant's parameters, then every sample of the run on every grid topic and alpha, less ``skip``."""
    doc = {"sim.duration": N / RATE_HZ, "timing.control_rate_hz": RATE_HZ, "node.run_id": "run-test"}
    node.subs[c.PLANT_PARAMETERS].callback(serialize_message(String(data=json.dumps(doc))))
    for topic in (*GRID_TOPICS, c.ALPHA):
        feed(node, topic, [k for k in range(N) if k not in skip.get(topic, set())])


def gaps_in_bag(tmp_path) -> dict:
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return json.loads(meta["custom_data"]["hopper.gaps"])


def test_a_complete_lockstep_run_closes_with_exit_0(recorder, tmp_path):
    record_run(recorder, {})
    assert recorder.lockstep_complete()
    assert recorder.close() == 0
    assert len(read_run(tmp_path / "bag").signals["t"]) == N


def test_the_last_command_missing_is_counted_although_the_graph_still_shows_its_writer(
    recorder, tmp_path, monkeypatch
):
    """The graph lags a writer that went (under load, its participant's goodbye can come late): the run is
    over because the plant's topics reached the last sample, so the command's missing last sample counts."""
    for sub in recorder.subs.values():
        monkeypatch.setattr(sub, "get_publisher_count", lambda: 1)
    record_run(recorder, {c.MOTOR_COMMAND: {N - 1}, c.ALPHA: {N - 1}})
    assert not recorder.lockstep_complete()
    assert recorder.close() == 1
    g = gaps_in_bag(tmp_path)[c.MOTOR_COMMAND]
    assert (g["missing_end"], g["last_k"]) == (1, N - 2)


def test_a_lost_alpha_makes_the_lockstep_bag_incomplete(recorder):
    """alpha has no stamp: one lost alpha shifts every later one against the commands; the recorder must
    say so (exit 1), not close a bag whose reader then drops or misaligns samples silently."""
    record_run(recorder, {c.ALPHA: {N - 1}})
    assert recorder.alpha_mismatch() == f"{N - 1} alpha messages for {N} motor commands " \
        "(alpha is matched to the commands by order)"
    assert not recorder.lockstep_complete()
    assert recorder.close() == 1


def test_analysis_counts_the_missing_end_of_a_lockstep_bag():
    """``hopper analyze``: a lockstep bag says how long its run was, so a missing last sample is a gap."""
    cfg = RunConfig()
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    t = np.arange(n - 1) * cfg.timing.period
    params = {"node.mode": "lockstep", "sim.duration": cfg.sim.duration}
    assert sample_gaps(BagRun({"t": t}, params, {}), cfg).missing_end == 1
    assert sample_gaps(BagRun({"t": t}, {}, {}), cfg).missing == 0  # the run's length is not known
