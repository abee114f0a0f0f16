"""Fault injection over real DDS: who may command the motor, for which sample, and two runs on one domain.

Each case is one the fault-injection run found open: a future-stamped command pinned the motor, an
impostor drove most applied samples, two runs on one domain mixed their data or hung. No timed
assertions: behaviour is checked on the stamps and on what the plant applied.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from ros_helpers import (  # noqa: F401 (fixtures)
    REPO,
    ContractClient,
    node_log,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    start_node,
    start_observed,
    suite_config,
)
from test_nodes_realtime import WAIT_S, realtime_config

from hopper_msgs import contract as c
from hopper_msgs.ros.conversions import wrench

IMPOSTOR_N = 4321.0
"""A force no controller of these runs commands (the motor limit is 5000 N)."""


def _publish_for(client: ContractClient, seconds: float, stamp_s, force: float, period: float = 0.004,
                 until=None, watcher: ContractClient | None = None, most_s: float = 30.0) -> None:
    """Publish at 1/period for ``seconds``, and on (at most ``most_s``) until ``until()`` holds, spinning
    ``watcher`` too: on a loaded machine the plant's newest-only (BEST_EFFORT) command reader gets only part
    of what is sent in a fixed time."""
    client.command_publisher()
    start = time.monotonic()
    while True:
        client.publish_command(wrench(stamp_s(), force))
        client.spin_for(period)
        if watcher is not None:
            watcher.executor.spin_once(timeout_sec=0.0)
        elapsed = time.monotonic() - start
        if elapsed >= most_s or (elapsed >= seconds and (until is None or until())):
            return


def test_an_impostor_never_drives_the_motor_in_realtime(node_set, ros_context, tmp_path):
    """A second publisher of motor/force_command at 250 Hz, stamped like the current sample and ahead."""
    cfg = realtime_config()
    topics = (c.TOE_FORCE, c.MOTOR_COMMAND, c.APPLIED_FORCE, c.REFUSED_COMMANDS)
    watcher = ContractClient(ros_context, "watcher", topics=topics)
    impostor = ContractClient(ros_context, "impostor", topics=(c.TOE_FORCE,))
    try:
        start_observed(node_set, watcher, cfg, tmp_path)
        assert watcher.spin_until(lambda: len(watcher.applied) > 100, WAIT_S, node_set)
        latest = lambda: max(impostor.state[c.TOE_FORCE] or [0]) * 1e-9  # noqa: E731
        _publish_for(impostor, 1.5, latest, IMPOSTOR_N, until=lambda: watcher.refused >= 80, watcher=watcher)
        # and ahead of the plant's time
        _publish_for(impostor, 0.5, lambda: latest() + 3.0, IMPOSTOR_N, until=lambda: watcher.refused >= 100,
                     watcher=watcher)
        watcher.spin_until_quiet(watcher.applied)
        assert watcher.refused >= 100, node_log(node_set, "plant")
        assert IMPOSTOR_N not in watcher.applied.values()
        log = node_log(node_set, "plant")
        assert "refused motor command (foreign)" in log and "/hopper/impostor" in log
        assert sum(1 for f in watcher.applied.values() if f != 0.0) > 100  # the controller kept control
    finally:
        impostor.close()
        watcher.close()


def test_a_future_stamped_command_from_the_controller_node_never_pins_the_motor(node_set, ros_context, tmp_path):
    """The commander is named like the controller (so it passes the source check): its commands stamped
    ahead of the plant are refused as future, and the watchdog takes the motor to 0 N."""
    cfg = realtime_config("node.min_subscribers=0")  # the commander reads the toe force only
    topics = (c.TOE_FORCE, c.APPLIED_FORCE, c.REFUSED_COMMANDS)
    fake = ContractClient(ros_context, "impedance_controller", topics=topics)
    try:
        start_node(node_set, cfg, _params(cfg, tmp_path), "plant")
        # a simulated robot's time runs once the first valid command came: sample 0 waits for it
        assert fake.spin_until(lambda: len(fake.state[c.TOE_FORCE]) >= 1, WAIT_S, node_set)
        latest = lambda: max(fake.state[c.TOE_FORCE]) * 1e-9  # noqa: E731
        # valid commands: applied (on a loaded machine this client's newest sample can be older than the
        # command timeout for a while, and then its commands are refused as stale: go on until one is applied)
        _publish_for(fake, 0.5, latest, 7.0, until=lambda: 7.0 in fake.applied.values())
        assert 7.0 in fake.applied.values(), node_log(node_set, "plant")
        switched = max(fake.state[c.TOE_FORCE])
        _publish_for(fake, 1.0, lambda: latest() + 2.0, IMPOSTOR_N)
        _publish_for(fake, 0.3, lambda: 1e9, IMPOSTOR_N)  # far ahead
        fake.spin_until_quiet(fake.applied)
        after = [f for ns, f in fake.applied.items() if ns > switched + round(cfg.node.command_timeout * 1e9)]
        assert after and set(after) == {0.0}, sorted(set(after))  # watchdog: exactly zero, never the future force
        assert fake.refused >= 50 and "refused motor command (future)" in node_log(node_set, "plant")
    finally:
        fake.close()


def test_lockstep_refuses_to_run_with_a_second_command_source(node_set, ros_context, tmp_path):
    cfg = suite_config("sim.duration=20.0")
    impostor = ContractClient(ros_context, "impostor", topics=(c.TOE_FORCE,))
    try:
        start_observed(node_set, impostor, cfg, tmp_path)
        assert impostor.spin_until(lambda: len(impostor.state[c.TOE_FORCE]) > 10, WAIT_S, node_set)
        deadline = time.monotonic() + WAIT_S
        while node_set.children["plant"].returncode is None and time.monotonic() < deadline:
            newest = max(impostor.state[c.TOE_FORCE])
            impostor.publish_command(wrench(newest * 1e-9 + cfg.timing.period, 100.0))  # the awaited sample
            impostor.spin_for(0.002)
        assert node_set.wait("plant", 10.0) == 1, node_log(node_set, "plant")
        log = node_log(node_set, "plant")
        assert "lockstep refuses to run with two command sources" in log and "/hopper/impostor" in log
        assert "ROS_DOMAIN_ID" in log  # says how to separate the runs
    finally:
        impostor.close()


def _params(cfg, tmp_path: Path) -> Path:
    from hopper_sim.system.node_table import write_params_file

    return write_params_file(cfg, tmp_path / "params.yaml")


def test_two_runs_on_one_domain_are_refused_not_mixed(ros_domain, tmp_path):
    """Two `hopper launch` on the same ROS_DOMAIN_ID and namespace: neither may report success."""
    from hopper_sim.system.processes import ros_env

    hopper = [str(Path(sys.executable).with_name("hopper")), "launch", "--duration", "2"]
    env = ros_env(ros_domain)
    runs = [subprocess.Popen(hopper, env=env, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True) for _ in range(2)]
    try:
        outs = [p.communicate(timeout=120)[0] for p in runs]
    finally:
        for p in runs:
            if p.poll() is None:
                p.kill()
                p.wait()
    refused = [out for p, out in zip(runs, outs, strict=True) if p.returncode != 0]
    assert refused, outs[0][-3000:]  # the overlap was seen (at least by one of them) and refused
    for out in refused:
        assert "two runs share this ROS_DOMAIN_ID and namespace" in out or "two command sources" in out, out[-3000:]
    for out in outs:
        assert "Traceback" not in out
    for p, out in zip(runs, outs, strict=True):
        if p.returncode == 0:  # a run that succeeded ran alone: nothing refused, no time jump, complete
            assert "no motor command refused" in out and "lockstep run complete: 2000 samples" in out, out[-3000:]
