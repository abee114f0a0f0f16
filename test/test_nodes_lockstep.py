"""Lockstep over real DDS: three node processes, observed from outside by a client node.

The offline core (:func:`hopper_sim.closed_loop.simulate`, same parameters) is the reference the
DDS run must reproduce to 1e-9 in every stamped signal.
"""

from __future__ import annotations

import signal
import time
from dataclasses import replace

import numpy as np
import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_helpers import (  # noqa: F401 (fixtures)
    ContractClient,
    client_fixture,
    node_log,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    series,
    start_node,
    start_observed,
    suite_config,
)

from hopper_controller.controller import HopperController
from hopper_controller.reference import toe_reference
from hopper_msgs import contract as c
from hopper_msgs.ros.conversions import stamp_ns, to_stamp, wrench
from hopper_sim.closed_loop import make_plant, simulate

TOL = 1e-9
RUN_TIMEOUT_S = 90.0


def sample_stamps(cfg, n: int) -> list[int]:
    return [stamp_ns(to_stamp(k * cfg.timing.period)) for k in range(n)]


def run_to_end(client, nodes, n: int) -> None:
    done = client.spin_until(lambda: len(client.applied) >= n, RUN_TIMEOUT_S, nodes)
    assert done, f"lockstep run did not finish: {len(client.applied)}/{n}\n{node_log(nodes, 'plant')}"


@pytest.mark.parametrize(
    "assignments",
    [
        ("scenario.name=hop", "controller.mode=paper", "sim.duration=0.6"),
        ("scenario.name=drop", "controller.mode=force_limit", "timing.command_delay_samples=2", "sim.duration=0.35",
         "controller.preflight=warn"),  # unstable at 1 kHz with 2 samples (test_preflight); equality holds anyway
    ],
    ids=["hop-paper", "drop-force_limit-delay2"],
)
def test_lockstep_over_dds_reproduces_the_offline_core(node_set, client, tmp_path, assignments):
    cfg = suite_config("node.mode=lockstep", *assignments)
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    start_observed(node_set, client, cfg, tmp_path)
    run_to_end(client, node_set, n)
    log = simulate(cfg)
    stamps = sample_stamps(cfg, n)
    assert sorted(client.applied)[:n] == stamps  # one period per sample, none skipped
    recorded = {
        "z_b": client.state[c.BODY_POSE],
        "v_b": client.state[c.BODY_TWIST],
        "z_t": client.state[c.TOE_POSE],
        "v_t": client.state[c.TOE_TWIST],
        "f_contact": client.state[c.TOE_FORCE],
        "z_ref": client.reference[c.REFERENCE_POSE],
        "v_ref": client.reference[c.REFERENCE_TWIST],
        "f_motor": client.command,
        "f_applied": client.applied,
    }
    lim = cfg.robot.max_motor_force
    offline = {name: getattr(log, name) for name in recorded}
    offline["f_applied"] = np.clip(log.f_applied, -lim, lim)  # the diagnostic reports the force after saturation
    for name, store in recorded.items():
        missing = [ns for ns in stamps if ns not in store]
        assert not missing, f"{name}: {len(missing)} samples not received, first at {missing[0]} ns"
        np.testing.assert_allclose(series(store, stamps), offline[name], rtol=0, atol=TOL, err_msg=name)
    assert np.ptp(log.f_motor) > 1.0  # the comparison is not between two flat lines
    assert node_set.wait("plant", 10.0) == 0  # the plant finishes the run on its own


def offline_with_switch(cfg, n: int, k_switch: int, alpha) -> np.ndarray:
    """The offline loop with the alpha group swapped before sample ``k_switch``; the force sensor series."""
    plant, ctrl = make_plant(cfg), HopperController(cfg.controller_config())
    forces = np.empty(n)
    for k in range(n):
        if k == k_switch:
            ctrl.update(alpha=alpha)
        st = plant.sample()
        plant.step(ctrl.step(st, toe_reference(st.t, cfg.scenario, cfg.reference)).f_motor)
        forces[k] = st.f_contact
    return forces


def set_param(node, target: str, name: str, value) -> tuple[bool, str]:
    pc = AsyncParameterClient(node.node, target)
    assert node.spin_until(lambda: pc.services_are_ready(), 20.0), f"no parameter services on {target}"
    future = pc.set_parameters([Parameter(name, value=value)])
    assert node.spin_until(future.done, 20.0), "set_parameters did not answer"
    result = future.result().results[0]
    return result.successful, result.reason


def get_param(node, target: str, name: str):
    pc = AsyncParameterClient(node.node, target)
    future = pc.get_parameters([name])
    assert node.spin_until(future.done, 20.0)
    value: ParameterValue = future.result().values[0]
    assert value.type == ParameterType.PARAMETER_DOUBLE
    return value.double_value


def test_f_lim_changed_at_run_time_changes_the_landing_force(node_set, client, tmp_path):
    cfg = suite_config("node.mode=lockstep", "controller.mode=force_limit", "sim.duration=1.3")
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    target = "/hopper/impedance_controller"
    # Change F_lim in the flight phase after the first landing (0.6 s < t < 0.9 s). The plant is held
    # (SIGSTOP) meanwhile: a lockstep run waits for it, so the calls land in the window however slow the
    # loaded machine makes them (they took longer than the window's 0.3 s of robot time under load). The
    # moment comes from a client of /clock alone: the full client lags the plant by hundreds of samples under
    # load (it saw 0.6 s with the plant at 0.96 s); its readers keep what arrives meanwhile.
    trigger = ContractClient(client.node.context, "flight_trigger", topics=(c.CLOCK,))
    try:
        start_observed(node_set, client, cfg, tmp_path)
        at_flight = lambda: bool(trigger.clock) and trigger.clock[-1] >= 0.6e9  # noqa: E731
        assert trigger.spin_until(at_flight, RUN_TIMEOUT_S, node_set)
        node_set.signal("plant", signal.SIGSTOP)
    finally:
        trigger.close()
    try:
        flight_end = wait_until_steady(client)
        ok, reason = set_param(client, target, "alpha.f_lim", 120.0)
        assert ok, reason
        ok, reason = set_param(client, target, "alpha.f_lim", -5.0)
        assert not ok and "alpha.f_lim" in reason
        ok, reason = set_param(client, target, "controller.mode", "paper")  # not a run-time parameter
        assert not ok and reason
        assert get_param(client, target, "alpha.f_lim") == 120.0  # the refused value left the old one
    finally:
        node_set.signal("plant", signal.SIGCONT)
    assert flight_end < 0.9e9, "the plant was held too late for this test's flight window"
    run_to_end(client, node_set, n)

    stamps = [stamp_ns(to_stamp(k * cfg.timing.period)) for k in range(n)]
    dds = np.array(series(client.state[c.TOE_FORCE], stamps))
    new_alpha = replace(cfg.alpha, f_lim=120.0)
    switched = offline_with_switch(cfg, n, 650, new_alpha)
    # In flight the force is zero, so where in flight F_lim changes does not matter...
    np.testing.assert_allclose(offline_with_switch(cfg, n, 880, new_alpha), switched, rtol=0, atol=TOL)
    # ...and the DDS run is the offline run with F_lim switched; the second landing differs from F_lim = 60.
    np.testing.assert_allclose(dds, switched, rtol=0, atol=TOL)
    unchanged = simulate(cfg).f_contact
    landing = slice(900, n)
    assert np.abs(dds[landing] - unchanged[landing]).max() > 1.0
    np.testing.assert_allclose(dds[:600], unchanged[:600], rtol=0, atol=TOL)


def wait_until_steady(client, steady_s: float = 0.5, timeout: float = 30.0) -> int:
    """The newest state stamp the client holds once it has not changed for ``steady_s`` (the plant held)."""
    deadline = time.monotonic() + timeout
    seen, since = client.latest_state_stamp(), time.monotonic()
    while time.monotonic() < deadline:
        client.spin_for(0.05)
        if (now := client.latest_state_stamp()) != seen:
            seen, since = now, time.monotonic()
        elif time.monotonic() - since >= steady_s:
            return seen
    raise AssertionError(f"the client's state stream never settled (at {seen} ns)")


def wait_until_caught_up(client, cfg, steady_s: float = 4.0, timeout: float = 60.0) -> int:
    """With the controller gone the plant re-sends the sample it waits for: wait until the client holds
    every applied force before it, unchanged for ``steady_s`` (longer than Fast DDS's 3 s heartbeat, after
    which a reader that was too busy to take samples gets its repairs; a fixed short drain was not enough
    on a loaded machine). Returns the number of applied samples."""
    period_ns = round(cfg.timing.period * 1e9)
    deadline = time.monotonic() + timeout
    seen, since = None, time.monotonic()
    while time.monotonic() < deadline:
        client.spin_for(0.1)
        latest = client.latest_state_stamp()
        now = (latest, len(client.applied))
        complete = latest is not None and set(client.applied) == set(sample_stamps(cfg, round(latest / period_ns)))
        if now != seen or not complete:
            seen, since = now, time.monotonic()
        elif time.monotonic() - since >= steady_s:
            return len(client.applied)
    raise AssertionError(f"the client never caught up with the stalled plant: {seen}")


def test_lockstep_plant_waits_for_a_killed_controller_and_resumes(node_set, client, tmp_path):
    cfg = suite_config("node.mode=lockstep", "sim.duration=0.5", "node.resend_period=0.2")
    n = round(cfg.sim.duration * cfg.timing.control_rate_hz)
    params = start_observed(node_set, client, cfg, tmp_path)
    assert client.spin_until(lambda: len(client.applied) >= 100, RUN_TIMEOUT_S, node_set)
    node_set.signal("controller", signal.SIGKILL)
    assert node_set.wait("controller", 10.0) is not None
    stalled_at = wait_until_caught_up(client, cfg)
    awaited = stamp_ns(to_stamp(stalled_at * cfg.timing.period))
    nan = wrench(awaited * 1e-9, float("nan"))
    for _ in range(3):
        client.publish_command(nan)  # the awaited stamp, but NaN: refused, the plant keeps waiting
    assert client.spin_until(lambda: client.refused >= 3, 20.0)
    client.spin_for(1.0)
    assert len(client.applied) == stalled_at  # no time passed while the controller was gone
    assert client.latest_state_stamp() == awaited  # the plant keeps offering sample k (re-sent)
    start_node(node_set, cfg, params, "controller")
    run_to_end(client, node_set, n)
    assert sorted(client.applied)[:n] == sample_stamps(cfg, n)  # resumed at k, no sample skipped
    assert np.isfinite(list(client.applied.values())).all()
