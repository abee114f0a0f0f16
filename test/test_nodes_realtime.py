"""Realtime mode over real DDS: wall-clock timers, the plant's command watchdog, malformed commands.

No timed assertions: the watchdog is checked on the stamps (a command is valid for
``node.command_timeout`` of robot time after the sample it was computed from), not on wall time.
"""

from __future__ import annotations

import math
import signal
import time

import numpy as np
import pytest
from ros_helpers import (  # noqa: F401 (fixtures)
    ContractClient,
    client_fixture,
    node_log,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    start_node,
    start_observed,
    suite_config,
)

from hopper_controller.reference import toe_reference
from hopper_msgs import contract as c
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import wrench

WAIT_S = 60.0


REALTIME_RATE_HZ = 250.0
"""Three Python nodes at 1 kHz saturate this 2-core machine (bench/nodes.py measures it), and a
test client that falls behind loses samples; these tests check behaviour (timers, watchdog, refusals),
not capacity and not flight, so they run the realtime mode at a rate the machine keeps up with. At
250 Hz with a realtime loop's one sample of delay the sampled loop is unstable (the controller's
pre-flight refuses it by default; test_preflight checks that), so these runs say controller.preflight=warn:
the robot here is a simulation used to test the node plumbing, not flown."""


def realtime_config(*assignments: str):
    return suite_config(
        "node.mode=realtime", f"timing.control_rate_hz={REALTIME_RATE_HZ}", "controller.preflight=warn", *assignments
    )


def test_realtime_nodes_run_on_their_timers_and_close_the_loop(node_set, ros_context, tmp_path):
    topics = (c.TOE_FORCE, c.TOE_POSE, c.MOTOR_COMMAND, c.APPLIED_FORCE, c.REFERENCE_TWIST)
    client = ContractClient(ros_context, "rate_client", topics=topics)  # few topics: it keeps up with 1 kHz
    try:
        check_realtime_loop(node_set, client, tmp_path)
    finally:
        client.close()


def check_realtime_loop(node_set, client, tmp_path):
    cfg = realtime_config()
    start_observed(node_set, client, cfg, tmp_path)
    enough = client.spin_until(
        # the reference's stamps advance once its sim-time clock has matched the plant's /clock, which
        # discovery may deliver after the first state samples on a loaded machine
        lambda: len(client.command) >= 300
        and len(client.state[c.TOE_FORCE]) >= 300
        and sum(ns <= 10**15 for ns in client.reference[c.REFERENCE_TWIST]) > 10,  # simulated-time stamps
        WAIT_S,
        node_set,
    )
    assert enough, node_log(node_set, "plant")
    period_ns = round(cfg.timing.period * 1e9)
    stamps = sorted(client.state[c.TOE_FORCE])
    assert set(np.diff(stamps)) == {period_ns}  # the plant steps one control period per tick
    assert set(client.state[c.TOE_POSE]) >= set(stamps[1:-1])  # one stamp for every topic of a sample
    answered = {ns for ns in client.command if stamps[0] <= ns <= stamps[-1]}
    assert answered and answered <= set(stamps)  # commands carry the stamp of the sample they answer
    applied = np.array(list(client.applied.values()))
    assert np.isfinite(applied).all() and np.abs(applied).max() > 0.0  # the controller's force reaches the plant
    # The reference streams on its own timer; once the plant's /clock reached it (follow_plant_clock), stamped
    # with the plant's simulated time (before that, with the system clock: the controller refuses those).
    refs = {ns: v for ns, v in client.reference[c.REFERENCE_TWIST].items() if ns <= stamps[-1] + 10**9}
    assert len(refs) > 10
    for ns, v in refs.items():
        assert v == pytest.approx(toe_reference(ns * 1e-9, cfg.scenario, cfg.reference).v, abs=1e-9)


def test_nan_and_inf_commands_never_reach_the_physics(node_set, client, tmp_path):
    cfg = realtime_config()
    start_observed(node_set, client, cfg, tmp_path)
    assert client.spin_until(lambda: len(client.command) >= 100 and len(client.applied) >= 100, WAIT_S, node_set)
    bad = [math.nan, math.inf, -math.inf, math.nan]
    for f in bad:
        # The realtime command reader keeps only the newest few commands (contract.LATEST_QOS): on a loaded
        # machine a bad command can be overwritten by the controller's before the plant reads it, which is
        # fine for the plant but not for this count, so a command that was not seen refused is sent again.
        seen = client.refused
        for _ in range(10):
            client.publish_command(wrench(max(client.command) * 1e-9, f))
            if client.spin_until(lambda seen=seen: client.refused > seen, 0.5, node_set):
                break
        assert client.refused > seen, node_log(node_set, "plant")
    client.spin_for(0.3)
    assert client.refused >= len(bad)
    for store in (client.applied, *client.state.values()):
        assert np.isfinite(list(store.values())).all()
    assert "refused motor command" in node_log(node_set, "plant")


@pytest.fixture
def light_client(ros_context):
    """Only commands and applied forces: this client keeps up, so it sees the dead controller's last command."""
    cl = ContractClient(ros_context, "watchdog_client", topics=(c.MOTOR_COMMAND, c.APPLIED_FORCE))
    try:
        yield cl
    finally:
        cl.close()


def test_watchdog_zeroes_the_motor_when_the_controller_dies_and_a_restart_takes_over(node_set, light_client, tmp_path):
    client = light_client
    cfg = realtime_config()
    timeout_ns = round(cfg.node.command_timeout * 1e9)
    params = start_observed(node_set, client, cfg, tmp_path)
    assert client.spin_until(lambda: len(client.command) >= 200 and len(client.applied) >= 200, WAIT_S, node_set)
    node_set.signal("controller", signal.SIGKILL)
    assert node_set.wait("controller", 10.0) is not None
    client.spin_until_quiet(client.command)  # every command the dead controller sent
    last_command = max(client.command)
    horizon = last_command + timeout_ns + 50_000_000
    assert client.spin_until(lambda: max(client.applied) > horizon, WAIT_S)
    after = {ns: f for ns, f in client.applied.items() if ns > last_command}
    stale = [f for ns, f in after.items() if ns - last_command > timeout_ns]
    bad = {ns - last_command: f for ns, f in after.items() if ns - last_command > timeout_ns and f != 0.0}
    assert stale and not bad, f"nonzero after the timeout: {sorted(bad.items())[:10]}"  # exactly zero motor force
    held = [f for ns, f in after.items() if ns - last_command <= timeout_ns]
    lim = cfg.robot.max_motor_force
    sent = {*(min(max(f, -lim), lim) for f in client.command.values()), 0.0}  # after saturation
    unknown = [f for f in held if f not in sent]
    assert not unknown, f"{unknown[:5]} {sorted(client.command.items())[-5:]}"  # only what the controller sent (or 0)
    assert "no valid motor command" in node_log(node_set, "plant")

    restart_from = max(client.applied)
    start_node(node_set, cfg, params, "controller")

    def taken_over() -> bool:
        active = sum(1 for ns, f in client.applied.items() if ns > restart_from and f != 0.0)
        return active >= 100 and max(client.command) > restart_from

    assert client.spin_until(taken_over, WAIT_S, node_set), node_log(node_set, "controller")
    assert min(ns for ns in client.command if ns > last_command) > restart_from  # the new controller answers


def test_a_stale_reference_gives_no_command(node_set, ros_context, tmp_path):
    """Realtime: the controller steps only with a reference within node.command_timeout of the state."""
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from ros_helpers import start_suite

    from hopper_msgs.ros.conversions import reference_messages
    from hopper_msgs.types import ToeReference

    cfg = realtime_config()
    client = ContractClient(ros_context, "skew_client", topics=(c.TOE_FORCE, c.MOTOR_COMMAND))
    pubs = [client.node.create_publisher(kind, topic, qos.SENSOR)
            for kind, topic in zip((PoseStamped, TwistStamped), c.REFERENCE_TOPICS, strict=True)]
    try:
        params = start_suite(node_set, cfg, tmp_path, names=("controller",))  # our reference, not the node
        start_node(node_set, cfg, params, "plant")

        def stream_reference(stamp_s, seconds: float, until=lambda: True) -> None:
            """Publish the reference of ``stamp_s()`` for ``seconds``, and on until ``until()`` (at most WAIT_S)."""
            start = time.monotonic()
            while (elapsed := time.monotonic() - start) < seconds or (not until() and elapsed < WAIT_S):
                for pub, msg in zip(pubs, reference_messages(ToeReference(stamp_s(), 0.0, 0.0)), strict=True):
                    pub.publish(msg)
                client.spin_for(0.005)

        # sample 0 waits for the first command (a simulated robot's time starts controlled): the reference
        # of t = 0 gets it; then, stuck at t = 0, it is stale for every later sample. Under load the
        # controller can take more than the 1 s to match this client's reference publishers: stream on until
        # the plant ran on (it stayed at sample 0 once)
        assert client.spin_until(lambda: len(client.state[c.TOE_FORCE]) >= 1, WAIT_S, node_set)
        limit_ns = round((cfg.node.command_timeout + cfg.timing.period) * 1e9)
        ran_on = lambda: max(client.state[c.TOE_FORCE]) > 10 * limit_ns  # noqa: E731
        stream_reference(lambda: 0.0, 1.0, until=ran_on)  # a reference stuck at t = 0
        assert ran_on(), node_log(node_set, "plant")  # the plant ran on meanwhile
        assert [ns for ns in client.command if ns > limit_ns] == []
        logged = lambda: "is stale for the state" in node_log(node_set, "controller")  # noqa: E731
        assert client.spin_until(logged, 10.0), node_log(node_set, "controller")  # its log is read by a thread
        stream_reference(lambda: max(client.state[c.TOE_FORCE]) * 1e-9, 1.0)  # a current reference
        assert [ns for ns in client.command if ns > limit_ns], node_log(node_set, "controller")
    finally:
        client.close()
