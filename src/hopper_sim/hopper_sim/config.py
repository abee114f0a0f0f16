"""The full parameter set of a run: every group of every package, loaded and validated once."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from hopper_controller.controller import ControllerConfig
from hopper_controller.params import AlphaParams, ControllerParams, ForceLimitParams, ImpedanceParams, ReferenceParams
from hopper_hardware.params import HardwareParams
from hopper_msgs.params import (
    NodeParams,
    ParamError,
    ParamGroup,
    SafetyParams,
    ScenarioParams,
    Schema,
    TimingParams,
    parse_assignment,
    read_params_file,
)

from .bag.params import BagParams
from .emulator.params import EmulatorParams
from .physics.params import BallParams, RobotParams, SimParams


@dataclass(frozen=True)
class RunConfig:
    """All parameter groups of one run (names as in ``config/hopper.yaml``)."""

    timing: TimingParams = TimingParams()
    scenario: ScenarioParams = ScenarioParams()
    sim: SimParams = SimParams()
    robot: RobotParams = RobotParams()
    ball: BallParams = BallParams()
    controller: ControllerParams = ControllerParams()
    impedance: ImpedanceParams = ImpedanceParams()
    alpha: AlphaParams = AlphaParams()
    reference: ReferenceParams = ReferenceParams()
    force_limit: ForceLimitParams = ForceLimitParams()
    node: NodeParams = NodeParams()
    safety: SafetyParams = SafetyParams()
    bag: BagParams = BagParams()
    hardware: HardwareParams = HardwareParams()
    emulator: EmulatorParams = EmulatorParams()

    def __post_init__(self) -> None:
        """Cross-group checks: the robot must start inside its limiters."""
        if self.scenario.name == "drop":
            h, r = self.scenario.drop_height, self.robot
            if h >= r.z_tus:
                raise ParamError(
                    f"parameter 'scenario.drop_height': the toe would start at {h:g} m, at or above its upper"
                    f" limiter robot.z_tus = {r.z_tus:g} m"
                )
            if h + r.l_b >= r.z_bus:
                raise ParamError(
                    f"parameter 'scenario.drop_height': the body would start at {h + r.l_b:g} m (drop height +"
                    f" robot.l_b), at or above its upper limiter robot.z_bus = {r.z_bus:g} m"
                )

    def controller_config(self) -> ControllerConfig:
        return ControllerConfig(self.timing, self.controller, self.impedance, self.alpha, self.force_limit)

    def as_dict(self) -> dict[str, Any]:
        """Flat ``{"group.field": value}`` of every parameter."""
        out: dict[str, Any] = {}
        for f in fields(self):
            out.update(getattr(self, f.name).as_dict())
        return out

    def with_values(self, values: dict[str, Any]) -> RunConfig:
        """A copy with some dotted parameters changed (validated)."""
        merged = self.as_dict() | dict(values)
        return RunConfig(**SCHEMA.build(merged))


SCHEMA = Schema(type(f.default) for f in fields(RunConfig))  # type: ignore[misc]
GROUPS: dict[str, type[ParamGroup]] = SCHEMA.groups

SOURCE_PARAMS_FILE = Path(__file__).resolve().parents[3] / "config" / "hopper.yaml"
"""``config/hopper.yaml`` of the source tree (editable installs and the repository checkout)."""


def installed_params_file(prefixes: str | None = None) -> Path | None:
    """``share/hopper_sim/config/hopper.yaml`` of the first ``AMENT_PREFIX_PATH`` prefix that has the
    package registered in its ament index (a colcon install), as ament_index_python would find it."""
    prefixes = os.environ.get("AMENT_PREFIX_PATH", "") if prefixes is None else prefixes
    for prefix in filter(None, prefixes.split(os.pathsep)):
        base = Path(prefix) / "share"
        candidate = base / "hopper_sim" / "config" / "hopper.yaml"
        if (base / "ament_index" / "resource_index" / "packages" / "hopper_sim").is_file() and candidate.is_file():
            return candidate
    return None


DEFAULT_PARAMS_FILE = installed_params_file() or SOURCE_PARAMS_FILE
"""The package's params file: from its share directory in a colcon install, else the source tree."""


def load_config(
    params_file: str | Path | None = None, assignments: Iterable[str] = (), values: Mapping[str, Any] | None = None
) -> RunConfig:
    """Defaults, then ``params_file`` (ROS 2 params-file format), ``values`` (dotted names), then
    ``name=value`` assignments (``--set``); validated once, every error naming its key."""
    values = dict(values or {})
    if params_file is not None:
        values = read_params_file(params_file) | values
    for text in assignments:
        name, value = parse_assignment(text)
        values[name] = value
    return RunConfig(**SCHEMA.build(values))
