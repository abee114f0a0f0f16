"""Shared by the test_hardware_* files: an emulator child process and the driver pointed at it."""

from __future__ import annotations

import contextlib
import math
import os
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from hopper_hardware.driver import HardwareRobot
from hopper_hardware.params import HardwareParams
from hopper_sim.config import RunConfig, load_config
from hopper_sim.emulator.loop import run_interface_loop, truth_log
from hopper_sim.emulator.process import EmulatorProcess, start_emulator

SAFE_WATCHDOG = 2.0
"""Device watchdog (s) for the tests that are not about it: a loaded machine may stall the host."""
SAFE_READ_TIMEOUT = 1.0
"""Read timeout (s) for the tests that are not about it: a loaded machine may stall the emulator."""


@contextlib.contextmanager
def emulator(tmp_path: Path, values: dict[str, Any]) -> Iterator[EmulatorProcess]:
    """The emulator with these parameters (truth to tmp_path/truth.npz); stopped (by PID) on exit."""
    emu = start_emulator({"emulator.truth": str(tmp_path / "truth.npz"), **values})
    try:
        yield emu
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(emu.pid, signal.SIGCONT)  # a test may have stopped it
        emu.stop(timeout=10.0)


@contextlib.contextmanager
def driver(emu: EmulatorProcess, **hardware: Any) -> Iterator[HardwareRobot]:
    """hopper_hw configured for ``emu``; closed on exit."""
    values = {k.split(".", 1)[1]: v for k, v in emu.hardware_values().items()}
    defaults = {"stamp": "device", "device_watchdog_timeout": SAFE_WATCHDOG, "connect_timeout": 10.0,
                "read_timeout": SAFE_READ_TIMEOUT}
    params = HardwareParams(**(defaults | values | hardware))
    robot = HardwareRobot()
    try:
        robot.configure({"hardware": params})
        yield robot
    finally:
        robot.close()


def run_through_emulator(tmp_path: Path, values: dict[str, Any], seconds: float, **hardware: Any):
    """The closed loop (controller + reference + hopper_hw + emulator): (cfg, estimated log, truth log, stats)."""
    cfg: RunConfig = load_config(None, values=values)
    if cfg.scenario.name == "drop":
        hardware.setdefault("initial_toe_height", cfg.scenario.drop_height)
    else:  # the paper's hop starts at its first impact, on the Eq. 26 reference
        hardware.setdefault("initial_velocity", -4 * math.pi * cfg.reference.amplitude * cfg.reference.frequency_hz)
    with emulator(tmp_path, values) as emu, driver(emu, **hardware) as robot:
        log = run_interface_loop(cfg, robot, seconds)
        stats = robot.stats
    with np.load(tmp_path / "truth.npz") as data:
        truth = {k: data[k] for k in data.files}
    return cfg, log, truth_log(truth), stats, truth
