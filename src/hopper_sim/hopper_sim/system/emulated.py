"""``--emulate``: the device emulator as the robot of a launch (``hopper launch``, the launch file).

The emulator (:mod:`hopper_sim.emulator`, ROS-free) serves the simulated robot behind the board's wire
protocol on a pty (or UDP); the plant runs a driver of that protocol (``node.backend: hopper_hw``) pointed
at it. What this module adds is the glue, shared by both launchers:

* :func:`check_emulated`: the combinations that cannot work, refused with one line (a lockstep run:
  the hardware backend runs on the system clock; a backend that does not speak the protocol);
* :func:`emulator_values`: the emulator's own settings for the run (where it writes the ground truth);
* :func:`driver_values`: the ``hardware.*`` parameters that point the driver at the running emulator,
  and the robot's initial state the estimator must start from (the scenario's, as the emulator's physics).
"""

from __future__ import annotations

from typing import Any

from hopper_hardware.driver import HardwareRobot
from hopper_msgs.params import ParamError
from hopper_msgs.robot_interface import backend_class

from ..closed_loop import initial_state
from ..config import RunConfig


def check_emulated(cfg: RunConfig) -> None:
    """Raise a one-line :class:`ParamError` if ``cfg`` cannot run against the emulator."""
    if cfg.node.mode != "realtime":
        raise ParamError(
            f"--emulate needs node.mode realtime, got '{cfg.node.mode}': the hardware backend runs on the system"
            " clock and has no simulated time to run lockstep with"
        )
    cls = backend_class(cfg.node.backend)
    if not (isinstance(cls, type) and issubclass(cls, HardwareRobot)):
        raise ParamError(
            f"--emulate needs a driver of the board's protocol (docs/protocol.md), and node.backend "
            f"'{cfg.node.backend}' is not one: use --backend hopper_hw"
        )


def emulator_values(cfg: RunConfig, truth: str) -> dict[str, Any]:
    """The emulator's settings: the ground truth to ``truth`` unless ``emulator.truth`` names a file."""
    return {"emulator.truth": cfg.emulator.truth or truth}


def driver_values(cfg: RunConfig, hardware_values: dict[str, Any]) -> dict[str, Any]:
    """``hardware_values`` (the emulator's port, :meth:`EmulatorProcess.hardware_values`) and the initial state
    of the emulated robot for the estimator (``hardware.initial_toe_height``/``initial_velocity``: the drop
    height, or the hop's first-impact speed), unless the params set them."""
    values = dict(hardware_values)
    start = initial_state(cfg)
    if cfg.hardware.initial_toe_height == 0.0:
        values["hardware.initial_toe_height"] = start.z_t
    if cfg.hardware.initial_velocity == 0.0:
        values["hardware.initial_velocity"] = start.v_t
    return values
