"""rclpy's start-up parameter overrides (params file, ``-p``), read through one private attribute.

rclpy has no public way to read an override before declaring the parameter, and declaring with the
override applied refuses an integer for a float parameter (``-p alpha.f_lim:=50``), which the offline
tools accept. So the overrides are read from ``Node._parameter_overrides``, here only. A rename in a
future rclpy must not silently drop every params-file value: :func:`start_overrides` raises instead,
and a release outside :data:`TESTED` is reported once at import. ``test/test_ros_overrides.py`` tests it.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from rclpy.node import Node

ATTRIBUTE = "_parameter_overrides"
TESTED = ("9.",)
"""rclpy releases (prefixes) whose private attribute this module was checked against (Kilted: 9.x)."""


def installed_version() -> str | None:
    """rclpy's version: the PyPI wheel (``ros-rclpy``) or a ROS 2 install (``rclpy``), if known."""
    for dist in ("ros-rclpy", "rclpy"):
        try:
            return version(dist)
        except PackageNotFoundError:
            continue
    return None


INSTALLED = installed_version()
if INSTALLED is not None and not INSTALLED.startswith(TESTED):
    warnings.warn(
        f"rclpy {INSTALLED} is untested with hopper's parameter overrides (tested: {', '.join(TESTED)}x)",
        RuntimeWarning,
        stacklevel=1,
    )


class OverridesUnavailable(RuntimeError):
    """This rclpy keeps its start-up parameter overrides elsewhere; hopper must be updated."""


def start_overrides(node: Node) -> Mapping[str, Any]:
    """``{name: value}`` of every start-up override of ``node`` (params files and ``-p``)."""
    try:
        overrides = getattr(node, ATTRIBUTE)
    except AttributeError:
        raise OverridesUnavailable(
            f"rclpy {INSTALLED or '(unknown version)'} has no Node.{ATTRIBUTE}: the params file cannot be read "
            "safely; use the rclpy of requirements.lock"
        ) from None
    return {name: p.value for name, p in overrides.items()}
