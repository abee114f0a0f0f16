"""The robot interface (ros2_control-style read/write) and the plant's command gate, without ROS."""

from __future__ import annotations

import math

import pytest

from hopper_msgs.params import ParamError
from hopper_sim.closed_loop import make_plant
from hopper_sim.config import RunConfig
from hopper_sim.interface import RobotInterface, SimulatedRobot, backend_class
from hopper_sim.nodes.command_gate import CommandGate


def test_simulated_robot_is_the_core_plant_behind_read_and_write():
    cfg = RunConfig()
    robot, plant = SimulatedRobot.from_config(cfg), make_plant(cfg)
    for f in (0.0, 12.5, -40.0, 300.0):
        assert robot.read() == plant.sample()
        robot.write(f)
        plant.step(f)
        assert robot.applied_force == f
    assert robot.read() == plant.sample() and robot.read().t == pytest.approx(4 * cfg.timing.period)


def test_simulated_robot_saturates_the_motor_force():
    cfg = RunConfig()
    lim = cfg.robot.max_motor_force
    robot, plant = SimulatedRobot(cfg), make_plant(cfg)
    robot.write(10 * lim)
    plant.step(lim)
    assert robot.applied_force == lim and robot.read() == plant.sample()


def test_backends_are_looked_up_by_name():
    assert backend_class("sim") is SimulatedRobot
    assert issubclass(backend_class("sim"), RobotInterface) and SimulatedRobot.simulated_time
    with pytest.raises(ParamError, match=r"parameter 'node.backend': unknown robot interface 'hw'"):
        backend_class("hw")


def test_gate_refuses_and_counts_non_finite_commands_and_keeps_the_last_valid_one():
    gate = CommandGate(timeout=0.02)
    assert gate.offer(0.010, 5.0)
    for bad in (math.nan, math.inf, -math.inf):
        assert not gate.offer(0.011, bad)
    assert gate.refused == 3 and gate.force_at(0.011) == 5.0
    assert not gate.offer(0.005, 7.0)  # older than the held command: ignored, not counted
    assert gate.refused == 3 and gate.force == 5.0


def test_gate_applies_zero_once_the_command_is_older_than_the_timeout():
    gate = CommandGate(timeout=0.02)
    assert gate.force_at(0.0) == 0.0  # nothing received yet
    gate.offer(1.0, -8.0)
    assert gate.force_at(1.0) == -8.0 and gate.force_at(1.02) == -8.0
    assert gate.stale(1.0201) and gate.force_at(1.0201) == 0.0
    gate.offer(1.05, 3.0)  # commands return: control resumes
    assert gate.force_at(1.051) == 3.0
