"""One parameter model for the whole suite (ROS-free).

Every parameter group is a frozen dataclass whose fields carry their ROS 2 descriptor data
(description, range, choices, whether it may change at run time) in the field metadata. The same
dataclasses are filled from ``config/*.yaml`` (ROS 2 params-file format) by the offline tools and
declared as ROS parameters by the nodes, so names, defaults and validation exist once.

Names are dotted, ``<group>.<field>`` (``robot.m_b``, ``alpha.f_lim``), exactly as the params file
nests them. Every error is a :class:`ParamError` whose message names the key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any, ClassVar

import yaml


class ParamError(ValueError):
    """A parameter value, name or file is invalid; the message names the key."""


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """Descriptor data of one parameter field."""

    description: str
    min: float | None = None
    max: float | None = None
    min_exclusive: bool = False
    choices: tuple[str, ...] | None = None
    dynamic: bool = False


def param(
    default: Any,
    description: str,
    *,
    min: float | None = None,
    max: float | None = None,
    min_exclusive: bool = False,
    choices: Iterable[str] | None = None,
    dynamic: bool = False,
) -> Any:
    """A dataclass field carrying a :class:`ParamSpec` (``dynamic``: may change at run time)."""
    spec = ParamSpec(description, min, max, min_exclusive, tuple(choices) if choices else None, dynamic)
    return dataclasses.field(default=default, metadata={"param": spec})


class ParamGroup:
    """Mixin for parameter dataclasses: ``PREFIX`` names the group, fields are checked on creation."""

    PREFIX: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            object.__setattr__(self, f.name, coerce(self, f, getattr(self, f.name)))
        self.check()

    def check(self) -> None:
        """Cross-field checks; override and raise :class:`ParamError` naming the key."""

    def key(self, name: str) -> str:
        return f"{self.PREFIX}.{name}"

    def as_dict(self) -> dict[str, Any]:
        """Flat ``{"group.field": value}`` of this group."""
        return {self.key(f.name): getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]


def spec_of(field: dataclasses.Field) -> ParamSpec:
    return field.metadata["param"]


def iter_specs(cls: type[ParamGroup]) -> Iterator[tuple[str, dataclasses.Field, ParamSpec]]:
    """``(dotted_name, field, spec)`` for every field of a group class."""
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        yield f"{cls.PREFIX}.{f.name}", f, spec_of(f)


def _type_name(field: dataclasses.Field) -> str:
    return field.type if isinstance(field.type, str) else field.type.__name__


def coerce(group: ParamGroup | type[ParamGroup], field: dataclasses.Field, value: Any) -> Any:
    """Check ``value`` against the field's type and range; return it with ints widened to float."""
    key = f"{group.PREFIX}.{field.name}"
    spec = spec_of(field)
    kind = _type_name(field)
    value = _number_from_text(value, kind)
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError(f"parameter '{key}': expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ParamError(f"parameter '{key}': must be finite, got {value!r}")
    elif kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f"parameter '{key}': expected an integer, got {value!r}")
    elif kind == "bool":
        if not isinstance(value, bool):
            raise ParamError(f"parameter '{key}': expected true or false, got {value!r}")
    elif kind == "str":
        if not isinstance(value, str):
            raise ParamError(f"parameter '{key}': expected a string, got {value!r}")
        if spec.choices and value not in spec.choices:
            raise ParamError(f"parameter '{key}': {value!r} is not one of {', '.join(spec.choices)}")
    if spec.min is not None and (value < spec.min or (spec.min_exclusive and value == spec.min)):
        rel = ">" if spec.min_exclusive else ">="
        raise ParamError(f"parameter '{key}': must be {rel} {spec.min:g}, got {value!r}")
    if spec.max is not None and value > spec.max:
        raise ParamError(f"parameter '{key}': must be <= {spec.max:g}, got {value!r}")
    return value


def _number_from_text(value: Any, kind: str) -> Any:
    """``"1e3"``: YAML 1.1 (PyYAML, ROS params files) reads an exponent without a dot as a string; a number
    field takes it as the number it spells (an integer field only if it is whole)."""
    if kind not in ("float", "int") or not isinstance(value, str):
        return value
    try:
        number = float(value.strip())
    except ValueError:
        return value
    if kind == "int":
        return int(number) if number.is_integer() and abs(number) < 2**63 else value
    return number


def flatten(nested: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested params-file mapping to dotted names (``{"robot": {"m_b": 1}}`` -> ``robot.m_b``)."""
    flat: dict[str, Any] = {}
    for name, value in nested.items():
        key = f"{prefix}{name}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, key + "."))
        else:
            flat[key] = value
    return flat


def read_params_file(path: str | Path) -> dict[str, Any]:
    """Read a ROS 2 params file into flat dotted names, merging every node section in file order.

    The file maps node names (``/**``, ``/hopper/plant``, ...) to ``{ros__parameters: {...}}``, as
    ``ros2 run ... --ros-args --params-file`` expects it.
    """
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ParamError(f"cannot read parameter file {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ParamError(f"parameter file {path} is not valid YAML: {exc}") from None
    if not isinstance(doc, Mapping):
        raise ParamError(f"parameter file {path}: expected '<node>: {{ros__parameters: ...}}' at the top")
    flat: dict[str, Any] = {}
    for node, section in doc.items():
        if not isinstance(section, Mapping) or set(section) != {"ros__parameters"}:
            raise ParamError(f"parameter file {path}: section '{node}' must hold only 'ros__parameters'")
        body = section["ros__parameters"] or {}
        if not isinstance(body, Mapping):
            raise ParamError(f"parameter file {path}: '{node}.ros__parameters' must be a mapping")
        flat.update(flatten(body))
    return flat


def parse_assignment(text: str) -> tuple[str, Any]:
    """``name=value`` from the command line; the value is parsed as YAML (``1e3``, ``true``, ``paper``)."""
    name, sep, raw = text.partition("=")
    if not sep or not name.strip():
        raise ParamError(f"--set expects name=value, got {text!r}")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError:
        value = raw
    if isinstance(value, str) and value.lower() in {"nan", "inf", "-inf", ".nan", ".inf", "-.inf"}:
        value = float(value.strip("."))
    return name.strip(), value


class Schema:
    """A set of parameter groups (``{prefix: dataclass}``) that can be filled and validated together."""

    def __init__(self, groups: Iterable[type[ParamGroup]]):
        self.groups = {g.PREFIX: g for g in groups}

    def names(self) -> list[str]:
        return [name for g in self.groups.values() for name, _, _ in iter_specs(g)]

    def build(self, values: Mapping[str, Any]) -> dict[str, ParamGroup]:
        """Group instances from flat dotted values (defaults for missing keys; unknown keys refused)."""
        known = set(self.names())
        for key in values:
            if key not in known:
                raise ParamError(f"unknown parameter '{key}'" + _did_you_mean(key, known))
        built = {}
        for prefix, cls in self.groups.items():
            kwargs = {f.name: values[name] for name, f, _ in iter_specs(cls) if name in values}
            built[prefix] = cls(**kwargs)
        return built


def _did_you_mean(key: str, known: set[str]) -> str:
    import difflib

    close = difflib.get_close_matches(key, sorted(known), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


@dataclasses.dataclass(frozen=True)
class TimingParams(ParamGroup):
    """The sampling model shared by the offline loop and the nodes.

    The controller samples the plant every ``1/control_rate_hz`` seconds; the motor force it computes
    from sample k is applied (zero-order hold) over period ``k + command_delay_samples``. Lockstep
    runs use 0 (the plant waits for the command); a real-time loop has at least 1.
    """

    PREFIX: ClassVar[str] = "timing"
    control_rate_hz: float = param(1000.0, "Controller sampling rate (Hz)", min=0.0, min_exclusive=True, max=1e6)
    command_delay_samples: int = param(
        0, "Samples between a state sample and the period its command is applied in", min=0, max=1000
    )

    @property
    def period(self) -> float:
        """Control period T (s)."""
        return 1.0 / self.control_rate_hz


SCENARIOS = ("hop", "drop", "ball")


@dataclasses.dataclass(frozen=True)
class ScenarioParams(ParamGroup):
    """What is run, shared by the plant and the reference: periodic hopping, a drop, or the ball."""

    PREFIX: ClassVar[str] = "scenario"
    name: str = param(
        "hop",
        "'hop': toe starts on the Eq. 26 reference (first impact at t=0); 'drop': the robot at rest falls"
        " from drop_height (toe height), body L_b above the toe; 'ball': the ball of Section 3",
        choices=SCENARIOS,
    )
    drop_height: float = param(0.08, "Drop scenario: initial toe height above the ground (m)", min=0.0)
    g: float = param(9.81, "Gravity (m/s^2)", min=0.0)


TIMING_MODES = ("lockstep", "realtime")
COMPOSITIONS = ("in_process", "separate")
RATE_GUARD_ACTIONS = ("stop", "warn", "off")


@dataclasses.dataclass(frozen=True)
class NodeParams(ParamGroup):
    """How the nodes run over DDS: timing mode, the plant's command watchdog, its robot backend and lifecycle."""

    PREFIX: ClassVar[str] = "node"
    mode: str = param(
        "lockstep",
        "'lockstep': the plant owns simulated time and waits for the command of every sample (deterministic);"
        " 'realtime': every node on its own wall-clock timer at timing.control_rate_hz",
        choices=TIMING_MODES,
    )
    composition: str = param(
        "in_process",
        "How hopper launch and the launch file run plant and controller: 'in_process': one process"
        " (executable control_loop), the controller stepped in the plant's realtime loop with no DDS hop, as"
        " ros2_control runs controllers in the hardware loop (what keeps 1 kHz); 'separate': their own"
        " processes over topics. Lockstep talks over topics either way",
        choices=COMPOSITIONS,
    )
    command_timeout: float = param(
        0.02,
        "Realtime watchdog (s): a command older than this (by its stamp) is stale; the plant applies 0 N",
        min=0.0,
        min_exclusive=True,
        max=10.0,
    )
    backend: str = param(
        "sim", "Robot interface behind the plant node: 'sim' or a 'hopper.robot_interfaces' entry point name"
    )
    min_subscribers: int = param(
        1,
        "The plant publishes sample 0 (lockstep), or lets simulated time run (realtime), once every state topic"
        " has this many matched subscribers: the controller (in the plant's process it counts without"
        " subscribing), plus recorders that must see sample 0",
        min=0,
        max=100,
    )
    resend_period: float = param(
        0.2,
        "Lockstep: wall-clock seconds without the awaited command before the plant publishes sample k again",
        min=0.0,
        min_exclusive=True,
        max=60.0,
    )
    command_source: str = param(
        "impedance_controller",
        "Name of the node (in the plant's namespace) whose motor commands the plant applies; other publishers"
        " of motor/force_command are refused",
    )
    run_id: str = param(
        "",
        "Identity of the run (hopper launch sets one); a node that sees a peer of another run id refuses to"
        " go on. Empty: not checked",
    )
    autostart: bool = param(
        True,
        "Plant (a lifecycle node): configure and activate itself at start, so ros2 run alone runs the loop;"
        " false: wait in 'unconfigured' for a lifecycle client (ros2 lifecycle set /hopper/plant configure)",
    )


@dataclasses.dataclass(frozen=True)
class SafetyParams(ParamGroup):
    """What the plant node enforces for every robot backend (simulated or hardware), before ``write``."""

    PREFIX: ClassVar[str] = "safety"
    max_motor_force: float = param(
        5000.0,
        "The plant node clamps every motor command to +/- this (N) before any backend sees it",
        min=0.0,
        min_exclusive=True,
    )
    rate_guard: str = param(
        "warn",
        "Realtime: when the loop applies fewer distinct motor commands per second of robot time than"
        " safety.min_command_share of timing.control_rate_hz (control at a lower rate, unstable at the paper's"
        " gains), 'stop' sets 0 N and ends the plant (exit 1), 'warn' logs it and reports it in /diagnostics,"
        " 'off' does nothing. Use 'stop' on a real robot",
        choices=RATE_GUARD_ACTIONS,
    )
    min_command_share: float = param(
        0.75,
        "Share of timing.control_rate_hz below which safety.rate_guard acts (0.75 at 1 kHz: 750 Hz, just above"
        " the pre-flight's 737 Hz minimum stable rate with one sample of delay)",
        min=0.0,
        max=1.0,
        min_exclusive=True,
    )
    rate_window: float = param(
        0.1, "Seconds of robot time over which safety.rate_guard measures the command rate", min=0.0,
        min_exclusive=True, max=10.0,
    )
