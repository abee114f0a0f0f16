"""``/diagnostics`` (diagnostic_msgs/DiagnosticArray, about 1 Hz) for the hopper nodes.

A node gives :func:`publish_diagnostics` a function returning its status now: a level (OK, WARN,
ERROR), a one-line message and ``{key: value}`` figures (loop rate, latency p50/p99, late and missed
periods, watchdog trips, refused commands by reason, backend status). rqt_robot_monitor and
``ros2 topic echo /diagnostics`` show them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile

DIAGNOSTICS = "/diagnostics"
PERIOD_S = 1.0
OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


@dataclass
class Status:
    level: bytes = OK
    message: str = "ok"
    values: Mapping[str, object] = field(default_factory=dict)


def publish_diagnostics(node: Node, hardware_id: str, status: Callable[[], Status], period: float = PERIOD_S) -> None:
    """Publish ``status()`` on ``/diagnostics`` every ``period`` wall seconds, named after the node."""
    pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, QoSProfile(depth=10))
    name = f"{node.get_namespace().rstrip('/')}/{node.get_name()}"

    def tick() -> None:
        s = status()
        msg = DiagnosticArray()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.status = [
            DiagnosticStatus(
                level=s.level,
                name=name,
                message=s.message,
                hardware_id=hardware_id,
                values=[KeyValue(key=k, value=str(v)) for k, v in s.values.items()],
            )
        ]
        pub.publish(msg)

    node.create_timer(period, tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
