"""The plant as a ROS 2 managed (lifecycle) node, driven from outside as ``ros2 lifecycle set`` would:
the example driver (examples/minimal_driver, installed through its entry point) under the real plant
process records every call, so each transition is checked on what reached the "motor".

* ``node.autostart`` (default): configured and activated at start, the loop runs;
* ``node.autostart:=false``: nothing (no driver call, no state) until configure and activate through
  ``/hopper/plant/change_state``; deactivate: 0 N and the writes stop; activate: they resume; cleanup:
  the device is closed; shutdown: 0 N, close, exit 0;
* a backend failing in configure or activate: the transition fails, one error line, only 0 N written;
* lockstep (the simulator): deactivate pauses the run, no time passes, activate resumes it.

Absence ("no write before activate") is checked over a window of at least 1 s, at the 250 Hz loop
rate that is hundreds of periods; everything that must happen is waited for by condition.
"""

from __future__ import annotations

import itertools
import signal
import time
from pathlib import Path

import pytest
from driver_helpers import command_for, driver_calls, driver_writes, fake_plant, wait_for
from lifecycle_msgs.srv import ChangeState, GetState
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
from hopper_sim.system.node_table import write_params_file

WAIT_S = 60.0
QUIET_S = 1.5
"""Window over which an absence is checked (the loop would run ~375 periods in it)."""
PLANT = f"{c.NAMESPACE}/plant"


class LifecycleClient:
    """``ros2 lifecycle get/set`` from the test: the plant's ChangeState and GetState services."""

    def __init__(self, cl: ContractClient):
        self.cl = cl
        self.change = cl.node.create_client(ChangeState, f"{PLANT}/change_state")
        self.get = cl.node.create_client(GetState, f"{PLANT}/get_state")

    def _call(self, client, request, node_set):
        assert self.cl.spin_until(client.service_is_ready, WAIT_S, node_set), f"{client.srv_name} not available"
        future = client.call_async(request)
        assert self.cl.spin_until(future.done, WAIT_S, node_set), f"{client.srv_name}: no answer"
        return future.result()

    def state(self, node_set) -> str:
        return self._call(self.get, GetState.Request(), node_set).current_state.label

    def set(self, transition: str, node_set) -> bool:
        """Trigger ``transition`` by label (configure, activate, deactivate, cleanup, shutdown)."""
        request = ChangeState.Request()
        request.transition.label = transition
        return self._call(self.change, request, node_set).success


@pytest.fixture
def observer(ros_context):
    """A test node named like the controller (its commands are applied), with a lifecycle client."""
    cl = ContractClient(ros_context, "impedance_controller", topics=(c.TOE_FORCE, c.APPLIED_FORCE))
    try:
        yield cl, LifecycleClient(cl)
    finally:
        cl.close()


def _states(cl: ContractClient) -> int:
    return len(cl.state[c.TOE_FORCE])


def _unchanged_for(cl: ContractClient, record: Path, seconds: float = QUIET_S) -> bool:
    """Nothing new from the plant (driver calls, state messages) over ``seconds`` of spinning."""
    calls, states = len(driver_calls(record)), _states(cl)
    cl.spin_for(seconds)
    return len(driver_calls(record)) == calls and _states(cl) == states


def _errors(log: str) -> list[str]:
    return [line for line in log.splitlines() if "[ERROR]" in line or "[FATAL]" in line]


def test_autostart_is_the_default_and_runs_the_loop(node_set, tmp_path, observer):
    cl, lc = observer
    record = fake_plant(node_set, tmp_path)
    assert cl.spin_until(lambda: _states(cl) > 20, WAIT_S, node_set), node_log(node_set, "plant")
    assert lc.state(node_set) == "active"
    assert driver_calls(record)[:2] == ["configure", "activate"]
    assert wait_for(lambda: len(driver_writes(record)) > 20), driver_calls(record)[-5:]


def test_without_autostart_a_lifecycle_client_drives_the_transitions(node_set, tmp_path, observer):
    cl, lc = observer
    record = fake_plant(node_set, tmp_path, "node.autostart=false")
    assert lc.state(node_set) == "unconfigured"  # the node is up and answers
    assert _unchanged_for(cl, record) and driver_calls(record) == [] and _states(cl) == 0

    assert lc.set("configure", node_set)
    assert lc.state(node_set) == "inactive"
    assert driver_calls(record) == ["configure"]  # the device is open, the motor is not enabled
    assert _unchanged_for(cl, record) and _states(cl) == 0  # nothing is published before activate
    cl.command_publisher()  # matched now: the subscription exists from configure on
    for _ in range(50):  # the controller's commands while inactive: no sample awaits them
        cl.publish_command(wrench(time.time(), 77.0))
        cl.spin_for(0.02)
    assert _unchanged_for(cl, record) and driver_calls(record) == ["configure"]

    assert lc.set("activate", node_set)
    assert lc.state(node_set) == "active"
    assert driver_calls(record)[:2] == ["configure", "activate"]
    assert wait_for(lambda: len(driver_writes(record)) > 20), driver_calls(record)[-5:]
    assert cl.spin_until(lambda: _states(cl) > 20, WAIT_S, node_set), node_log(node_set, "plant")
    command_for(cl, 33.0, 1.0)
    assert wait_for(lambda: 33.0 in driver_writes(record)), driver_calls(record)[-5:]  # the controller has control
    assert 77.0 not in driver_writes(record)  # what came while inactive was never applied

    assert lc.set("deactivate", node_set)
    assert lc.state(node_set) == "inactive"
    calls = driver_calls(record)
    assert calls[-2:] == ["write 0.0", "deactivate"], calls[-5:]  # done before the answer came back
    cl.spin_until_quiet(cl.state[c.TOE_FORCE])  # samples published before the deactivate, still in flight
    assert _unchanged_for(cl, record), driver_calls(record)[len(calls) - 2 :]  # no period runs: writes stop

    n_writes, n_states = len(driver_writes(record)), _states(cl)
    assert lc.set("activate", node_set)
    assert driver_calls(record)[len(calls)] == "activate"
    assert wait_for(lambda: len(driver_writes(record)) > n_writes + 20), driver_calls(record)[-5:]
    assert cl.spin_until(lambda: _states(cl) > n_states + 20, WAIT_S, node_set)

    assert lc.set("deactivate", node_set) and lc.set("cleanup", node_set)
    assert lc.state(node_set) == "unconfigured"
    calls = driver_calls(record)
    assert calls[-3:] == ["write 0.0", "deactivate", "close"], calls[-5:]
    cl.spin_until_quiet(cl.state[c.TOE_FORCE])  # samples published before the deactivate, still in flight
    assert _unchanged_for(cl, record), driver_calls(record)[len(calls) - 3 :]

    node_set.signal("plant", signal.SIGINT)
    assert node_set.wait("plant", 20.0) == 0, node_log(node_set, "plant")
    assert driver_calls(record) == calls  # nothing was owed: closed once, no write after close
    assert not _errors(node_log(node_set, "plant")), node_log(node_set, "plant")


def test_shutdown_leaves_zero_newtons_closes_and_ends_the_node(node_set, tmp_path, observer):
    _, lc = observer
    record = fake_plant(node_set, tmp_path, "node.autostart=false")
    assert lc.set("configure", node_set) and lc.set("activate", node_set)
    assert wait_for(lambda: len(driver_writes(record)) > 20), driver_calls(record)[-5:]
    assert lc.set("shutdown", node_set)
    assert node_set.wait("plant", 20.0) == 0, node_log(node_set, "plant")
    assert driver_calls(record)[-3:] == ["write 0.0", "deactivate", "close"], driver_calls(record)[-5:]


@pytest.mark.parametrize("autostart", [False, True], ids=["client", "autostart"])
def test_a_device_that_does_not_come_up_fails_configure_with_zero_newtons(node_set, tmp_path, observer, autostart):
    cl, lc = observer
    record = fake_plant(node_set, tmp_path, f"node.autostart={str(autostart).lower()}", "fake.fail_configure=true")
    if autostart:  # ros2 run alone: the node ends, exit 1
        assert node_set.wait("plant", WAIT_S) == 1, node_log(node_set, "plant")
    else:  # the transition fails; the node stays up, in 'unconfigured'
        assert not lc.set("configure", node_set)
        assert lc.state(node_set) == "unconfigured"
    log = node_log(node_set, "plant")
    assert len(_errors(log)) == 1, log
    assert "the device did not answer (fake.fail_configure)" in _errors(log)[0]
    assert "Traceback" not in log
    calls = driver_calls(record)
    assert calls == ["configure", "write 0.0", "deactivate", "close"], calls  # 0 N, never enabled
    assert _states(cl) == 0


def test_a_drive_that_refuses_to_enable_fails_activate_with_zero_newtons(node_set, tmp_path, observer):
    cl, lc = observer
    record = fake_plant(node_set, tmp_path, "node.autostart=false", "fake.fail_activate=true")
    assert lc.set("configure", node_set)
    assert not lc.set("activate", node_set)
    assert lc.state(node_set) == "inactive"  # back where the transition started: the device stays open
    log = node_log(node_set, "plant")
    assert len(_errors(log)) == 1 and "lifecycle activate failed: robot: the drive refused" in log, log
    assert driver_calls(record) == ["configure", "activate", "write 0.0", "deactivate"], driver_calls(record)
    assert _unchanged_for(cl, record) and _states(cl) == 0  # no loop, nothing published
    assert lc.set("cleanup", node_set)
    assert driver_calls(record)[-1] == "close"
    node_set.signal("plant", signal.SIGTERM)
    assert node_set.wait("plant", 20.0) == 0, node_log(node_set, "plant")
    assert set(driver_writes(record)) == {0.0}


def _answer(cl: ContractClient, answered: set[int], seconds: float) -> None:
    """Be the lockstep controller for ``seconds``: answer every new sample with 0 N, stamped like it, and
    the newest again if none came (the plant re-sends the sample it awaits, which this client's store,
    keyed by stamp, does not show; a second answer to an answered sample is refused as a duplicate)."""
    end = time.monotonic() + seconds
    before = len(answered)
    while time.monotonic() < end:
        for ns in sorted(set(cl.state[c.TOE_FORCE]) - answered):
            cl.publish_command(wrench(ns * 1e-9, 0.0))
            answered.add(ns)
        cl.spin_for(0.002)
    if answered and len(answered) == before:
        cl.publish_command(wrench(max(answered) * 1e-9, 0.0))


def test_lockstep_deactivate_pauses_the_run_and_activate_resumes_it(node_set, tmp_path, observer):
    cl, lc = observer
    cfg = suite_config(
        "node.mode=lockstep", "node.autostart=false", "node.min_subscribers=0", "sim.duration=600", "scenario.name=drop"
    )
    start_node(node_set, cfg, write_params_file(cfg, tmp_path / "params.yaml"), "plant")
    assert lc.set("configure", node_set)
    cl.command_publisher()  # the lockstep start gate waits for a command publisher
    assert lc.set("activate", node_set)
    answered: set[int] = set()
    deadline = time.monotonic() + WAIT_S
    while _states(cl) < 100 and time.monotonic() < deadline:
        _answer(cl, answered, 0.1)
    assert _states(cl) >= 100, node_log(node_set, "plant")

    assert lc.set("deactivate", node_set)
    cl.spin_until_quiet(cl.state[c.TOE_FORCE])
    paused = set(cl.state[c.TOE_FORCE])
    end = time.monotonic() + QUIET_S
    while time.monotonic() < end:  # the newest sample answered again and again: no sample is awaited
        _answer(cl, answered, 0.1)
    assert set(cl.state[c.TOE_FORCE]) == paused

    assert lc.set("activate", node_set)
    deadline = time.monotonic() + WAIT_S
    while _states(cl) < len(paused) + 100 and time.monotonic() < deadline:
        _answer(cl, answered, 0.1)
    assert _states(cl) >= len(paused) + 100, node_log(node_set, "plant")
    cl.spin_until_quiet(cl.applied)
    period_ns = round(1e9 / cfg.timing.control_rate_hz)
    for store in (cl.state[c.TOE_FORCE], cl.applied):  # every sample published, every period's force
        stamps = sorted(store)
        steps = {b - a for a, b in itertools.pairwise(stamps)}
        assert stamps[0] == 0 and max(steps) - min(steps) <= 1 and abs(min(steps) - period_ns) <= 1, sorted(steps)
