"""The simulated robot as a backend of the plant node: the core physics behind the robot interface.

:class:`SimulatedRobot` implements :class:`hopper_msgs.robot_interface.RobotInterface` and is
registered under the entry-point group ``hopper.robot_interfaces`` as ``sim`` (``setup.py``), exactly
as a hardware driver registers itself; the plant node never tests a backend by its name. It owns time
(``simulated_time``): each ``write`` holds the force over one control period and steps the physics.
The plant node has already refused NaN/inf and clamped to ``safety.max_motor_force``; the simulated
motor saturates at ``robot.max_motor_force`` on top (physics), and ``applied_force`` says what it held.
"""

from __future__ import annotations

from collections.abc import Mapping

from hopper_controller.params import ReferenceParams
from hopper_msgs.params import ParamGroup, ScenarioParams, TimingParams
from hopper_msgs.robot_interface import RobotInterface, RobotInterfaceError
from hopper_msgs.types import RobotState

from .closed_loop import make_plant
from .config import RunConfig
from .physics.params import RobotParams, SimParams
from .physics.plant import HopperPlant


class SimulatedRobot(RobotInterface):
    """The core plant (:class:`hopper_sim.physics.plant.HopperPlant`, Eq. 11-12)."""

    simulated_time = True
    parameter_groups = (TimingParams, ScenarioParams, SimParams, RobotParams, ReferenceParams)
    """The reference sets the hop scenario's initial state (the toe starts on Eq. 26)."""

    def __init__(self) -> None:
        self.plant: HopperPlant | None = None

    @classmethod
    def from_config(cls, cfg: RunConfig) -> SimulatedRobot:
        """A configured robot from a whole :class:`RunConfig` (offline use, tests)."""
        robot = cls()
        robot.configure({g.PREFIX: getattr(cfg, g.PREFIX) for g in cls.parameter_groups})
        return robot

    def configure(self, params: Mapping[str, ParamGroup]) -> None:
        self.plant = make_plant(RunConfig(**{p: g for p, g in params.items() if p in RunConfig.__dataclass_fields__}))

    def _plant(self) -> HopperPlant:
        if self.plant is None:
            raise RobotInterfaceError("the simulated robot is not configured")
        return self.plant

    def read(self, now: float) -> RobotState:
        return self._plant().sample()

    def write(self, f_motor: float) -> None:
        self._plant().step(f_motor)

    def deactivate(self) -> None:
        """Simulated time stops with the loop: nothing is held after the last period (no extra step)."""

    @property
    def applied_force(self) -> float | None:
        return None if self.plant is None else self.plant.applied_force
