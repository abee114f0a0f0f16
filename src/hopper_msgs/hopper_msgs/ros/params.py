"""ROS 2 parameters from the ParamGroup dataclasses: declare, read back, validate run-time changes.

The ROS side of :mod:`hopper_msgs.params`: every field becomes a parameter ``<group>.<field>`` with
a :class:`ParameterDescriptor` built from its :class:`ParamSpec` (description, range, choices,
``read_only`` unless the field is ``dynamic`` and its group may change at run time). Start-up values
(params file, ``-p``) are checked by the same :func:`coerce` as the offline tools, so the messages
match; a change through the parameter services is checked by rebuilding the whole group (cross-field
checks included) and refused with that reason, the old value kept.
"""

from __future__ import annotations

import dataclasses
import difflib
import sys
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..params import ParamError, ParamGroup, ParamSpec, coerce, iter_specs
from .overrides import start_overrides

INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1


def _kind(field: dataclasses.Field) -> str:
    return field.type if isinstance(field.type, str) else field.type.__name__


def descriptor(name: str, field: dataclasses.Field, spec: ParamSpec, writable: bool) -> ParameterDescriptor:
    """The ROS descriptor of one field: description (+ choices), range, read_only."""
    text = spec.description
    if spec.choices:
        text += f" [one of: {', '.join(spec.choices)}]"
    desc = ParameterDescriptor(name=name, description=text, read_only=not writable)
    kind = _kind(field)
    if spec.min is None and spec.max is None:
        return desc
    if kind == "float":
        lo = -sys.float_info.max if spec.min is None else float(spec.min)
        hi = sys.float_info.max if spec.max is None else float(spec.max)
        desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
        if spec.min_exclusive:
            desc.additional_constraints = f"> {spec.min:g}"
    elif kind == "int":
        lo = INT64_MIN if spec.min is None else int(spec.min)
        hi = INT64_MAX if spec.max is None else int(spec.max)
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    return desc


def declare_groups(node: Node, groups: Iterable[type[ParamGroup]], runtime: Iterable[str] = ()) -> None:
    """Declare every field of ``groups`` on ``node``; only dynamic fields of the ``runtime`` groups are writable.

    Overrides from the params file and ``-p`` are validated here (:class:`ParamError` naming the key);
    ints given for float fields are widened, as the offline loader does.
    """
    groups = list(groups)
    runtime = set(runtime)
    overrides = start_overrides(node)
    for cls in groups:
        defaults = cls()
        for name, field, spec in iter_specs(cls):
            value = getattr(defaults, field.name)
            if name in overrides:
                value = coerce(cls, field, overrides[name])
            writable = spec.dynamic and cls.PREFIX in runtime
            node.declare_parameter(name, value, descriptor(name, field, spec, writable), ignore_override=True)
    warn_unknown(node, groups, overrides)


ROS_STANDARD = ("use_sim_time", "start_type_description_service", "qos_overrides.")


def warn_unknown(node: Node, groups: Iterable[type[ParamGroup]], overrides: Mapping[str, Any]) -> list[str]:
    """Warn for each start-up value (``-p``, params file) that names no parameter of a group this node
    declares, e.g. ``alpha.f_limit``: a typo would otherwise leave the default in force silently.
    (Other groups of a shared params file are another node's and are not warned for.)"""
    prefixes = {cls.PREFIX for cls in groups}
    known = {name for cls in groups for name, _, _ in iter_specs(cls)}
    unknown = [
        name
        for name in overrides
        if name not in known
        and not name.startswith(ROS_STANDARD)
        and (name.partition(".")[0] in prefixes or "." not in name)
    ]
    for name in unknown:
        close = difflib.get_close_matches(name, sorted(known), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        node.get_logger().warning(f"unknown parameter '{name}' ignored{hint}")
    return unknown


def _widened(p: Parameter) -> Parameter:
    """An integer or a numeric string (``1e3``) for a float parameter, as the float it is."""
    if p.type_ == Parameter.Type.INTEGER:
        return Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
    if p.type_ == Parameter.Type.STRING:
        try:
            return Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
        except ValueError:
            return p
    return p


def declare_and_read(
    node: Node, groups: Iterable[type[ParamGroup]], runtime: Iterable[str] = ()
) -> dict[str, ParamGroup]:
    """What every node does with its ``GROUPS``: declare them (:func:`declare_groups`) and read them back."""
    groups = list(groups)
    declare_groups(node, groups, runtime)
    return read_groups(node, groups)


def read_group(node: Node, cls: type[ParamGroup], changes: Mapping[str, Any] | None = None) -> ParamGroup:
    """The group's dataclass from the node's current parameters, with ``changes`` (dotted names) applied."""
    changes = changes or {}
    kwargs = {}
    for name, field, _ in iter_specs(cls):
        kwargs[field.name] = changes[name] if name in changes else node.get_parameter(name).value
    return cls(**kwargs)


def read_groups(node: Node, groups: Iterable[type[ParamGroup]]) -> dict[str, ParamGroup]:
    """``{prefix: group}`` of the node's current parameters (validated)."""
    return {cls.PREFIX: read_group(node, cls) for cls in groups}


GroupsChanged = Callable[[dict[str, ParamGroup]], None]


def watch_groups(node: Node, groups: Iterable[type[ParamGroup]], on_change: GroupsChanged) -> None:
    """Validate run-time changes of the groups' parameters and report the rebuilt groups.

    A change set is refused (``SetParametersResult(successful=False, reason=...)``, the old values
    kept) if any rebuilt group fails its checks; after a successful set, ``on_change`` gets the
    changed groups (``{prefix: new group}``).
    """
    groups = list(groups)
    by_prefix = {cls.PREFIX: cls for cls in groups}

    def touched(params: list[Parameter]) -> dict[str, dict[str, Any]]:
        out: dict[str, dict[str, Any]] = {}
        for p in params:
            prefix = p.name.partition(".")[0]
            if prefix in by_prefix:
                out.setdefault(prefix, {})[p.name] = p.value
        return out

    def validate(params: list[Parameter]) -> SetParametersResult:
        try:
            for prefix, changes in touched(params).items():
                read_group(node, by_prefix[prefix], changes)
        except ParamError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply(params: list[Parameter]) -> None:
        changed = {prefix: read_group(node, by_prefix[prefix]) for prefix in touched(params)}
        if changed:
            on_change(changed)

    floats = {name for cls in groups for name, field, _ in iter_specs(cls) if _kind(field) == "float"}

    def widen(params: list[Parameter]) -> list[Parameter]:
        """``ros2 param set <node> alpha.f_lim 50``: an integer for a float parameter is taken as 50.0
        (as at start-up and offline), instead of rclpy's 'Wrong parameter type'."""
        return [_widened(p) if p.name in floats else p for p in params]

    node.add_pre_set_parameters_callback(widen)
    node.add_on_set_parameters_callback(validate)
    node.add_post_set_parameters_callback(apply)
