"""The robot interface (ROS-free): what a backend of the plant node implements, simulated or hardware.

In the spirit of ros2_control's ``SystemInterface``: the plant node owns the loop and the safety
(NaN/inf refusal, the clamp to ``safety.max_motor_force``, the watchdog, 0 N on every exit path); a
backend only talks to its robot. A driver package depends on ``hopper_msgs`` alone.

Life cycle (driven by the plant's lifecycle transitions, ``hopper_sim.nodes.plant``)::

    cls.parameter_groups -> declared by the plant node at start, filled from the params file like any other
    backend = cls()             # on_configure, a new instance each time
    backend.configure(params)   # on_configure: open the device, read calibration
    backend.activate()          # on_activate: enable the motor
    state = backend.read(now)   # every period: the newest sample, stamped with the robot's time
    backend.write(f_motor)      # every period: hold f_motor (N, + on the toe) until the next write
    backend.deactivate()        # on_deactivate (and on every error/stop path, a failed configure or
                                # activate included): leave 0 N
    backend.close()             # on_cleanup / shutdown / error processing: release the device

A :class:`RobotInterfaceError` from ``configure`` or ``activate`` fails that lifecycle transition (the
plant writes 0 N; with ``node.autostart`` the node exits 1); from ``read`` or ``write`` the plant writes
0 N and exits 1.

Backends are registered under the entry-point group :data:`ENTRY_POINT_GROUP`
(``name = package.module:Class``); the simulator is registered there exactly like a third-party
driver, and nothing tests a backend by its name. Every error a backend raises for its robot is a
:class:`RobotInterfaceError` with a one-line message.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from importlib.metadata import entry_points
from typing import ClassVar

from .params import ParamError, ParamGroup
from .types import RobotState

ENTRY_POINT_GROUP = "hopper.robot_interfaces"


class RobotInterfaceError(Exception):
    """The robot cannot be opened, read or commanded; the message is one line for the user."""


class RobotInterface(ABC):
    """One robot, sampled once per control period."""

    simulated_time: ClassVar[bool] = False
    """True if the backend owns time (the plant then publishes /clock and can run lockstep); a hardware
    backend runs on the system clock and stamps its samples with it."""
    parameter_groups: ClassVar[tuple[type[ParamGroup], ...]] = ()
    """Parameter groups the backend needs; the plant node declares them (and validates them) for it."""

    def configure(self, params: Mapping[str, ParamGroup]) -> None:  # noqa: B027 (optional hook)
        """Open the robot with ``{prefix: group}`` of :attr:`parameter_groups` (plus ``timing``)."""

    def activate(self) -> None:  # noqa: B027 (optional hook)
        """Enable the motor (the plant writes only while active)."""

    def deactivate(self) -> None:
        """Leave the motor at 0 N (called on deactivate and on every stop or error path)."""
        self.write(0.0)

    def close(self) -> None:  # noqa: B027 (optional hook)
        """Release the robot (idempotent)."""

    @abstractmethod
    def read(self, now: float) -> RobotState:
        """The newest sample at the plant's time ``now`` (s), stamped with the robot's time."""

    @abstractmethod
    def write(self, f_motor: float) -> None:
        """Hold ``f_motor`` (N, + on the toe, already checked and clamped by the plant) until the next write."""

    @property
    def applied_force(self) -> float | None:
        """The motor force the robot reports it held over the last period, or None if it cannot tell."""
        return None


def backend_class(name: str) -> type[RobotInterface]:
    """The backend registered as ``name`` under :data:`ENTRY_POINT_GROUP`."""
    found = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    if name not in found:
        known = ", ".join(sorted(found)) or "none installed"
        raise ParamError(f"parameter 'node.backend': unknown robot interface {name!r} (known: {known})")
    try:
        cls = found[name].load()
    except Exception as exc:
        raise ParamError(f"parameter 'node.backend': {found[name].value} cannot be loaded: {exc}") from None
    if not (isinstance(cls, type) and issubclass(cls, RobotInterface)):
        raise ParamError(f"parameter 'node.backend': {found[name].value} is not a RobotInterface")
    return cls
