"""The realtime loop that flies the robot: plant, reference and controller in one ``control_loop`` process
at the paper's 1 kHz, the controller stepped in the plant's loop (``node.composition`` ``in_process``).

No timed assertions (capacity is measured by ``bench/nodes.py``): with a simulated robot each period
steps the physics once, whenever the wall clock lets it run, so what the robot does is checked exactly
against the offline core, on every sample a test client received.
"""

from __future__ import annotations

import numpy as np
import pytest
from ros_helpers import (  # noqa: F401 (fixtures)
    ContractClient,
    node_log,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    suite_config,
)

from hopper_msgs import contract as c
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import wrench
from hopper_sim.closed_loop import simulate
from hopper_sim.system.node_table import LOOP, ros_args, write_params_file
from hopper_sim.system.processes import node_command

WAIT_S = 120.0
SAMPLES = 600
"""Samples (0.6 s of simulated time at 1 kHz) a run must have delivered to the test client."""


def in_process_config(*assignments: str):
    return suite_config("node.mode=realtime", "timing.control_rate_hz=1000", "node.composition=in_process",
                        *assignments)


def start_loop(node_set, cfg, tmp_path) -> None:
    params = write_params_file(cfg, tmp_path / "params.yaml")
    node_set.start(LOOP.name, node_command(LOOP.package, LOOP.executable, ros_args(params)))


def fly(node_set, ros_context, tmp_path, cfg, during=None) -> dict[int, float]:
    """Run the loop until the client has ``SAMPLES`` applied forces from t = 0 on; ``during(client)`` is
    called while it runs. Returns the applied forces by stamp (ns)."""
    client = ContractClient(ros_context, "loop_client", topics=(c.APPLIED_FORCE,))
    try:
        start_loop(node_set, cfg, tmp_path)
        got = client.spin_until(lambda: len(client.applied) >= SAMPLES, WAIT_S, node_set)
        if during is not None:
            during(client)
        assert got, node_log(node_set, "loop")
        node_set.stop("loop")
        client.spin_until_quiet(client.applied)
        return dict(client.applied)
    finally:
        client.close()


def offline_applied(cfg, applied: dict[int, float]) -> tuple[np.ndarray, np.ndarray]:
    """(received, offline) applied forces on the stamps the client received."""
    stamps = sorted(applied)
    log = simulate(cfg, (stamps[-1] * 1e-9) + 2 * cfg.timing.period)
    by_stamp = {round(t * 1e9): f for t, f in zip(log.t, log.f_applied, strict=True)}
    common = [ns for ns in stamps if ns in by_stamp]
    assert len(common) >= SAMPLES - 5
    return np.array([applied[ns] for ns in common]), np.array([by_stamp[ns] for ns in common])


@pytest.mark.parametrize(
    "scenario",
    [
        ("scenario.name=hop",),
        ("scenario.name=drop", "controller.mode=force_limit", "timing.command_delay_samples=1"),
    ],
    ids=["hop-paper", "drop-force_limit-delay1"],
)
def test_the_realtime_loop_at_1khz_flies_exactly_as_the_offline_core(node_set, ros_context, tmp_path, scenario):
    """Every applied force the client saw is the offline core's for that sample (1e-9 N): the loop reads,
    computes and writes in one period, with the configured delay, and time starts controlled at t = 0."""
    cfg = in_process_config(*scenario)
    applied = fly(node_set, ros_context, tmp_path, cfg)
    got, want = offline_applied(cfg, applied)
    assert np.abs(want).max() > 1.0  # the controller is working, not a run of zeros
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    log = node_log(node_set, "loop")
    assert "controller in this process" in log and "simulated time runs" in log
    assert "watchdog trips 0" in log and "Traceback" not in log


def test_commands_of_another_publisher_never_reach_the_motor_of_the_loop(node_set, ros_context, tmp_path):
    """An impostor (or a flood) on motor/force_command is not even subscribed to: the physics stays the offline
    core's, and the plant names the publisher it ignores."""
    cfg = in_process_config()

    def impostor(client) -> None:
        pub = client.node.create_publisher(type(wrench(0.0, 0.0)), c.MOTOR_COMMAND, qos.COMMAND)
        for k in range(3000):  # a flood of large forces stamped like the samples
            pub.publish(wrench((SAMPLES + k) * cfg.timing.period, 4000.0))
            if k % 100 == 0:
                client.spin_for(0.01)
        client.spin_until(lambda: "are ignored" in node_log(node_set, "loop"), 30.0, node_set)

    applied = fly(node_set, ros_context, tmp_path, cfg, during=impostor)
    got, want = offline_applied(cfg, applied)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    log = node_log(node_set, "loop")
    assert "/hopper/loop_client are ignored" in log, log


def test_the_in_process_scenario_time_starts_at_the_robots_first_sample():
    """A robot on the system clock starts at a wall time: the scenario (a drop's fall, the hop's phase) is
    evaluated from its first sample, stamped with the sample's own time; a simulated robot starts at 0, so
    nothing changes for it (0 again after a restart too)."""
    from hopper_msgs.types import RobotState
    from hopper_sim.nodes.control_loop import InProcessController

    calls = []

    class Reference:
        def reference_at(self, t, since=0.0, publish=True):
            calls.append((t, since))
            assert not publish  # published after the motor got the command (InProcessController.publish)

        def get_logger(self):
            return type("Log", (), {"info": lambda self, text: None})()

    class Controller:
        def step_in_loop(self, state, ref):
            return None

    loop = InProcessController(Reference(), Controller())
    for t in (1.8e9, 1.8e9 + 0.001, 1.8e9 + 0.002):
        loop.step_in_loop(RobotState(t, 0.5, 0.0, 0.0, 0.0, 0.0))
    assert calls == [(1.8e9, 1.8e9), (1.8e9 + 0.001, 1.8e9), (1.8e9 + 0.002, 1.8e9)]
    calls.clear()
    sim = InProcessController(Reference(), Controller())
    for t in (0.0, 0.0, 0.001, 0.0):  # before the start gate, running, started again (a new configure)
        sim.step_in_loop(RobotState(t, 0.5, 0.0, 0.0, 0.0, 0.0))
    assert [since for _, since in calls] == [0.0, 0.0, 0.0, 0.0]
