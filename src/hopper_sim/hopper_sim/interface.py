"""The robot hardware interface, in the spirit of ros2_control: read the state, write the motor command.

The ``plant`` node talks only to a :class:`RobotInterface`; which one runs is the parameter
``node.backend``. ``sim`` is :class:`SimulatedRobot` (the core physics); a hardware driver is a
class with the same two methods, registered under the entry-point group ``hopper.robot_interfaces``
(``name = package.module:Class``), whose ``from_config(cfg)`` builds it. The controller never knows
which backend runs: it sees only the topic contract.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from importlib.metadata import entry_points

from hopper_msgs.params import ParamError
from hopper_msgs.types import RobotState

from .closed_loop import make_plant
from .config import RunConfig

ENTRY_POINT_GROUP = "hopper.robot_interfaces"


class RobotInterface(ABC):
    """One robot, sampled once per control period."""

    simulated_time: bool = False
    """True if the backend owns time (the node then publishes /clock); hardware runs on wall time."""

    @classmethod
    @abstractmethod
    def from_config(cls, cfg: RunConfig) -> RobotInterface:
        """Build the backend from the run's parameters."""

    @abstractmethod
    def read(self) -> RobotState:
        """The current sample (heights, velocities, force sensor), stamped with the robot's time."""

    @abstractmethod
    def write(self, f_motor: float) -> None:
        """Command the motor force (N, + on the toe) for the next control period."""

    @property
    def applied_force(self) -> float:
        """The motor force actually held over the last period (after saturation)."""
        return 0.0


class SimulatedRobot(RobotInterface):
    """The core plant (:class:`hopper_sim.physics.plant.HopperPlant`): ``write`` holds the force over one period."""

    simulated_time = True

    def __init__(self, cfg: RunConfig):
        self.plant = make_plant(cfg)
        self._limit = cfg.robot.max_motor_force
        self._applied = 0.0

    @classmethod
    def from_config(cls, cfg: RunConfig) -> SimulatedRobot:
        return cls(cfg)

    def read(self) -> RobotState:
        return self.plant.sample()

    def write(self, f_motor: float) -> None:
        self._applied = min(max(f_motor, -self._limit), self._limit)
        self.plant.step(self._applied)

    @property
    def applied_force(self) -> float:
        return self._applied


BUILTIN_BACKENDS: dict[str, type[RobotInterface]] = {"sim": SimulatedRobot}


def backend_class(name: str) -> type[RobotInterface]:
    """The backend registered as ``name`` (built in, or an entry point of ``hopper.robot_interfaces``)."""
    if name in BUILTIN_BACKENDS:
        return BUILTIN_BACKENDS[name]
    found = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    if name not in found:
        known = ", ".join(sorted({*BUILTIN_BACKENDS, *found}))
        raise ParamError(f"parameter 'node.backend': unknown robot interface {name!r} (known: {known})")
    cls = found[name].load()
    if not (isinstance(cls, type) and issubclass(cls, RobotInterface)):
        raise ParamError(f"parameter 'node.backend': {found[name].value} is not a RobotInterface")
    return cls
