"""A minimal driver: the whole of what a backend of the plant node implements (depends on hopper_msgs only).

It stands for a robot on the system clock whose toe rests on the ground and whose motor drive logs
every set-point it receives: one line per call to a file (``fake.record``), so a test can see, from
outside the plant process, every force that reached the "motor". ``fake.fail_after_reads`` makes the
sensor board "stop answering" after that many reads, ``fake.fail_configure`` / ``fake.fail_activate``
make the device fail to come up / the drive refuse to enable the motor, to exercise the plant's safety
paths and its lifecycle transitions.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar, TextIO

from hopper_msgs.params import ParamGroup, param
from hopper_msgs.robot_interface import RobotInterface, RobotInterfaceError
from hopper_msgs.types import RobotState


@dataclass(frozen=True)
class FakeRobotParams(ParamGroup):
    """Parameters of the driver: declared by the plant node, set from the params file like any other."""

    PREFIX: ClassVar[str] = "fake"
    record: str = param("", "File to append one line per driver call to (write <N>, activate, ...); '': none")
    fail_after_reads: int = param(0, "Raise RobotInterfaceError after this many reads (0: never)", min=0)
    body_height: float = param(0.5, "Body height the sensors report (m)", min=0.0)
    fail_configure: bool = param(False, "Raise RobotInterfaceError in configure, after opening the record")
    fail_activate: bool = param(False, "Raise RobotInterfaceError in activate (the drive refuses to enable)")


class FakeRobot(RobotInterface):
    simulated_time = False  # the system clock: realtime only (the plant refuses lockstep)
    parameter_groups = (FakeRobotParams,)

    def __init__(self) -> None:
        self.params = FakeRobotParams()
        self.reads = 0
        self.out: TextIO | None = None
        self.held = 0.0

    def _log(self, line: str) -> None:
        if self.out is not None:
            self.out.write(line + "\n")
            self.out.flush()

    def configure(self, params: Mapping[str, ParamGroup]) -> None:
        self.params = params[FakeRobotParams.PREFIX]  # type: ignore[assignment]
        try:
            self.out = open(self.params.record, "a") if self.params.record else None  # noqa: SIM115 (until close)
        except OSError as exc:
            raise RobotInterfaceError(f"cannot open {self.params.record}: {exc.strerror}") from None
        self._log("configure")
        if self.params.fail_configure:
            raise RobotInterfaceError("the device did not answer (fake.fail_configure)")

    def activate(self) -> None:
        self._log("activate")
        if self.params.fail_activate:
            raise RobotInterfaceError("the drive refused to enable the motor (fake.fail_activate)")

    def read(self, now: float) -> RobotState:
        self.reads += 1
        if self.params.fail_after_reads and self.reads > self.params.fail_after_reads:
            raise RobotInterfaceError("sensor board stopped answering")
        return RobotState(now, self.params.body_height, 0.0, 0.0, 0.0, 0.0)

    def write(self, f_motor: float) -> None:
        self.held = f_motor
        self._log(f"write {f_motor!r}")

    def deactivate(self) -> None:
        self.write(0.0)
        self._log("deactivate")

    def close(self) -> None:
        self._log("close")
        if self.out is not None:
            self.out.close()
            self.out = None

    @property
    def applied_force(self) -> float | None:
        return self.held
