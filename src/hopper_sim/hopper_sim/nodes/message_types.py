"""rclpy message classes from rosbag2 / contract type names (``geometry_msgs/msg/PoseStamped``)."""

from __future__ import annotations

import importlib
from functools import cache


@cache
def message_class(type_name: str) -> type:
    """``geometry_msgs/msg/PoseStamped`` -> the rclpy message class."""
    pkg, sub, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)
