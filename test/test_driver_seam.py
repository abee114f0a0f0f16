"""The robot-interface seam with a real third-party backend: the example driver (examples/minimal_driver),
installed through its entry point like any driver, under the real plant node. It records every call, so
each safety path of the plant is checked on what reached the "motor": the clamp, NaN refusal, 0 N on
SIGINT/SIGTERM and on a backend error, lockstep refused for a robot on the system clock, its own
parameters reaching it."""

from __future__ import annotations

import math
import signal
import time

import pytest
from driver_helpers import WAIT_S, command_for, driver_calls, driver_writes, fake_plant, wait_for
from ros_helpers import (  # noqa: F401 (fixtures)
    ContractClient,
    node_log,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    start_node,
    suite_config,
)

from hopper_msgs import contract as c
from hopper_msgs.ros.conversions import wrench


@pytest.fixture
def commander(ros_context):
    """A test node named like the controller (the plant's node.command_source)."""
    cl = ContractClient(ros_context, "impedance_controller", topics=(c.TOE_FORCE, c.BODY_POSE, c.REFUSED_COMMANDS))
    try:
        yield cl
    finally:
        cl.close()


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_commands_are_clamped_nan_refused_and_the_stop_leaves_zero_newtons(node_set, tmp_path, commander, stop):
    record = fake_plant(node_set, tmp_path, "safety.max_motor_force=120.0")
    assert commander.spin_until(lambda: len(commander.state[c.TOE_FORCE]) > 20, WAIT_S, node_set)
    assert driver_calls(record)[:2] == ["configure", "activate"]
    command_for(commander, 1e6, 0.6, until=lambda: 120.0 in driver_writes(record))  # far beyond the limit
    command_for(commander, math.nan, 0.3)
    command_for(commander, 33.0, 0.4, until=lambda: 33.0 in driver_writes(record))
    assert wait_for(lambda: 33.0 in driver_writes(record)), driver_calls(record)[-5:]
    writes = driver_writes(record)
    assert 120.0 in writes and max(writes) == 120.0  # clamped by the plant, for any backend
    assert all(math.isfinite(f) for f in writes)
    assert commander.refused > 0
    node_set.signal("plant", stop)
    assert node_set.wait("plant", 20.0) == 0, node_log(node_set, "plant")
    calls = driver_calls(record)
    assert calls[-3:] == ["write 0.0", "deactivate", "close"], calls[-6:]
    assert "robot deactivated: motor at 0 N" in node_log(node_set, "plant")


def test_a_backend_error_sets_zero_newtons_and_ends_the_node(node_set, tmp_path):
    record = fake_plant(node_set, tmp_path, "fake.fail_after_reads=100")
    assert node_set.wait("plant", WAIT_S) == 1, node_log(node_set, "plant")
    assert driver_calls(record)[-3:] == ["write 0.0", "deactivate", "close"]
    log = node_log(node_set, "plant")
    assert "robot read failed: RobotInterfaceError: sensor board stopped answering; motor set to 0 N" in log
    assert "Traceback" not in log


def test_a_loop_that_answers_too_few_samples_stops_the_motor_with_the_rate_guard(node_set, tmp_path, commander):
    """A commander that answers one sample in two or three (125 Hz of a 250 Hz robot): every command fresh
    (the watchdog sees nothing), but control at half the rate. safety.rate_guard: stop ends it at 0 N."""
    record = fake_plant(node_set, tmp_path, "safety.rate_guard=stop")
    assert commander.spin_until(lambda: len(commander.state[c.TOE_FORCE]) > 20, WAIT_S, node_set)
    commander.command_publisher()
    deadline = time.monotonic() + WAIT_S
    while node_set.children["plant"].returncode is None and time.monotonic() < deadline:
        commander.publish_command(wrench(max(commander.state[c.TOE_FORCE]) * 1e-9, 10.0))
        commander.spin_for(0.008)
    assert node_set.wait("plant", 10.0) == 1, node_log(node_set, "plant")
    log = node_log(node_set, "plant")
    assert "distinct motor commands per second of robot time" in log and "safety.rate_guard: stop" in log, log
    assert 10.0 in driver_writes(record)  # it was commanded, then stopped
    assert driver_calls(record)[-3:] == ["write 0.0", "deactivate", "close"]
    assert "Traceback" not in log


def test_lockstep_with_a_robot_on_the_system_clock_is_refused_at_start(node_set, tmp_path):
    record = fake_plant(node_set, tmp_path, mode="lockstep")
    assert node_set.wait("plant", WAIT_S) == 2, node_log(node_set, "plant")
    assert "lockstep needs a robot that owns simulated time" in node_log(node_set, "plant")
    assert driver_calls(record) == []  # refused before the device was opened


def test_the_driver_gets_its_own_parameters_and_the_watchdog_holds_zero(node_set, tmp_path, commander):
    record = fake_plant(node_set, tmp_path, "fake.body_height=0.75")
    assert commander.spin_until(lambda: len(commander.state[c.TOE_FORCE]) > 50, WAIT_S, node_set)
    assert driver_writes(record) and set(driver_writes(record)) == {0.0}  # no controller: the watchdog writes 0 N
    assert driver_calls(record)[0] == "configure"
    heights = set(commander.state[c.BODY_POSE].values())
    assert heights == {0.75}  # fake.body_height from the user's params file reached the driver
    node_set.stop("plant")
    plant_log = node_log(node_set, "plant")
    assert "backend 'fake'" in plant_log and "unknown parameter" not in plant_log


def test_the_plant_publishes_diagnostics(node_set, tmp_path, commander):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    got: list = []
    commander.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: got.extend(m.status), 10)
    fake_plant(node_set, tmp_path)
    assert commander.spin_until(lambda: any(s.name == "/hopper/plant" for s in got), WAIT_S, node_set)
    command_for(commander, 1e6, 1.5)  # refused? no: clamped; then nothing: the watchdog trips
    commander.spin_until(lambda: False, 2.5)
    status = [s for s in got if s.name == "/hopper/plant"][-1]
    values = {kv.key: kv.value for kv in status.values}
    assert status.hardware_id == "fake" and values["backend"] == "fake" and values["backend_active"] == "True"
    assert values["mode"] == "realtime" and float(values["control_rate_hz"]) == 250.0
    assert int(values["periods"]) > 100 and int(values["watchdog_trips"]) >= 1
    assert {"latency_p50_ms", "latency_p99_ms", "late", "missed", "refused_total"} <= set(values)
    assert status.level == DiagnosticStatus.WARN and "no valid motor command" in status.message
