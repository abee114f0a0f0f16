"""rclpy QoS profiles of the contract's :class:`~hopper_msgs.contract.QosSpec` entries."""

from __future__ import annotations

from functools import cache

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .. import contract as c


@cache
def profile(spec: c.QosSpec) -> QoSProfile:
    """The rclpy profile of ``spec``."""
    return QoSProfile(
        history=HistoryPolicy[spec.history.upper()],
        depth=spec.depth,
        reliability=ReliabilityPolicy[spec.reliability.upper()],
        durability=DurabilityPolicy[spec.durability.upper()],
    )


SENSOR = profile(c.SENSOR_QOS)
COMMAND = profile(c.COMMAND_QOS)
CLOCK = profile(c.CLOCK_QOS)
LATEST = profile(c.LATEST_QOS)
LATCHED = profile(c.LATCHED_QOS)
