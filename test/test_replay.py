"""Replay: a recorded lockstep run's sensor and reference topics played into a fresh controller
(no plant) give back the recorded motor commands, exactly.

Pacing: ``player --lockstep motor/force_command`` publishes the messages of one header stamp, then
waits for the controller's command of that stamp before the next sample, so the controller sees the
samples one by one in order, as in the recorded run (DDS timing cannot reorder or merge them).
"""

from __future__ import annotations

import numpy as np
from ros_helpers import (  # noqa: F401 (fixtures)
    client_fixture,
    node_set_fixture,
    ros_context_fixture,
    ros_domain_fixture,
    suite_config,
)

from hopper_msgs import contract as c
from hopper_sim.bag.reader import read_run
from hopper_sim.system.node_table import ros_args, write_params_file
from hopper_sim.system.processes import node_command
from hopper_sim.system.session import record_lockstep


def test_replay_into_a_fresh_controller_reproduces_the_commands(node_set, client, tmp_path):
    cfg = suite_config("sim.duration=0.4", "controller.mode=paper")
    bag = tmp_path / "bag"
    record_lockstep(node_set, cfg, bag, tmp_path)
    node_set.stop_all()
    recorded = read_run(bag)
    n = len(recorded.signals["t"])
    assert n == 400

    params = write_params_file(cfg, tmp_path / "replay.yaml")
    node_set.start("controller", node_command("hopper_controller", "impedance_controller", ros_args(params)))
    sensors = [*c.STATE_TOPICS, *c.REFERENCE_TOPICS]
    player = node_command("hopper_sim", "player", [str(bag), "--lockstep", c.MOTOR_COMMAND, "--topics", *sensors])
    node_set.start("player", player)
    assert node_set.wait("player", 120) == 0, "\n".join(node_set.children["player"].lines)
    client.spin_until(lambda: len(client.command) >= n, 10.0)
    stamps = np.rint(recorded.signals["t"] * 1e9).astype(np.int64)
    replayed = np.array([client.command.get(int(s), np.nan) for s in stamps])
    np.testing.assert_array_equal(replayed, recorded.signals["f_motor"])
    assert np.ptp(replayed) > 1.0  # a run with real control action, not a constant
