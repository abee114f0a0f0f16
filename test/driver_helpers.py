"""Helpers of the tests that run the example driver (examples/minimal_driver) under the real plant: start
it as the "fake" backend, read what reached its "motor", and command it as the controller would."""

from __future__ import annotations

import time
from pathlib import Path

from ros_helpers import ContractClient, suite_config

from hopper_msgs import contract as c
from hopper_msgs.ros.conversions import wrench
from hopper_sim.system.node_table import BY_NAME, ros_args, write_params_file
from hopper_sim.system.processes import node_command

WAIT_S = 60.0


def fake_plant(node_set, tmp_path: Path, *assignments: str, mode: str = "realtime") -> Path:
    record = tmp_path / "driver.log"
    cfg = suite_config(f"node.mode={mode}", "node.backend=fake", "timing.control_rate_hz=250")
    params = write_params_file(cfg, tmp_path / "params.yaml")
    extra = tmp_path / "driver.yaml"
    groups: dict[str, list[str]] = {"fake": [f"      record: {record}"]}
    for a in assignments:
        (group, field), value = a.split("=")[0].split("."), a.split("=")[1]
        groups.setdefault(group, []).append(f"      {field}: {value}")
    body = "".join(f"    {g}:\n" + "\n".join(lines) + "\n" for g, lines in groups.items())
    extra.write_text("/**:\n  ros__parameters:\n" + body)
    spec = BY_NAME["plant"]
    args = [*ros_args(params), "--params-file", str(extra)]  # the driver's own group, as a user's second file
    node_set.start("plant", node_command(spec.package, spec.executable, args))
    return record


def driver_calls(record: Path) -> list[str]:
    return record.read_text().splitlines() if record.exists() else []


def driver_writes(record: Path) -> list[float]:
    return [float(line.split()[1]) for line in driver_calls(record) if line.startswith("write ")]


def wait_for(pred, timeout: float = WAIT_S) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.05)
    return pred()


def command_for(cl: ContractClient, force: float, seconds: float, until=None, most_s: float = 30.0) -> None:
    """Command ``force`` for ``seconds`` (and on, at most ``most_s``, until ``until()``): on a loaded machine
    this client's newest sample can be older than the command timeout for a while, and its commands are
    then refused as stale."""
    cl.command_publisher()
    start = time.monotonic()
    while True:
        if cl.state[c.TOE_FORCE]:
            cl.publish_command(wrench(max(cl.state[c.TOE_FORCE]) * 1e-9, force))
        cl.spin_for(0.004)
        elapsed = time.monotonic() - start
        if elapsed >= most_s or (elapsed >= seconds and (until is None or until())):
            return
