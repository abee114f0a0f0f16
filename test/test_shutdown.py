"""Ctrl-C at any moment, start-up included: every node ends without a traceback and with exit code 0,
and its last log lines (the plant's summary) are written while its context is alive."""

from __future__ import annotations

import signal
import time

import pytest
from ros_helpers import node_set_fixture, ros_domain_fixture, suite_config  # noqa: F401 (fixtures)

from hopper_sim.system.node_table import BY_NAME, ros_args, write_params_file
from hopper_sim.system.processes import node_command

DELAYS_S = (0.02, 0.3, 1.0, 2.5)
"""From inside the interpreter's start-up (imports), through rclpy.init, to a running node."""
BAD = ("Traceback", "RuntimeError", "Failed to publish log message", "Exception ignored")


@pytest.mark.parametrize("name", ["plant", "controller", "reference", "recorder"])
def test_sigint_at_any_moment_is_a_clean_stop(node_set, tmp_path, name):
    for i, delay in enumerate(DELAYS_S):
        mode = "realtime" if i % 2 else "lockstep"
        cfg = suite_config(f"node.mode={mode}").with_values({"bag.output": str(tmp_path / f"bag{i}")})
        params = write_params_file(cfg, tmp_path / f"p{i}.yaml")
        spec = BY_NAME[name]
        child = node_set.start(f"{name}{i}", node_command(spec.package, spec.executable, ros_args(params)))
        time.sleep(delay)
        node_set.signal(child.name, signal.SIGINT)
        rc = node_set.wait(child.name, 20.0)
        out = "\n".join(child.lines)
        assert rc == 0, f"{name} after {delay} s ({mode}): exit {rc}\n{out}"
        assert not [b for b in BAD if b in out], f"{name} after {delay} s ({mode}):\n{out}"
        if name == "plant" and delay >= 1.0:
            assert "no motor command refused" in out  # the summary, logged before the context went
