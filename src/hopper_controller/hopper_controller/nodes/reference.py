"""``reference``: the toe reference of the scenario (Eq. 26-27, or the drop) on the topic contract.

* ``lockstep``: publishes the reference of t_k for every /clock t_k (the plant publishes /clock
  before the state of sample k), stamped t_k, so the controller finds state k and reference k.
* ``realtime``: a wall-clock timer at the control rate publishes the reference of the node clock's
  time (simulated time from /clock when ``use_sim_time`` is set, as ``hopper launch`` does).

``reference.amplitude`` may change at run time.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg

from hopper_msgs import contract as c
from hopper_msgs.conversions import from_stamp, reference_messages
from hopper_msgs.node_runtime import run_node
from hopper_msgs.params import NodeParams, ParamGroup, ScenarioParams, TimingParams
from hopper_msgs.ros_params import declare_groups, read_groups, watch_groups

from ..params import ReferenceParams
from ..reference import toe_reference

GROUPS = (TimingParams, ScenarioParams, ReferenceParams, NodeParams)


class ReferenceNode(Node):
    def __init__(self) -> None:
        super().__init__("reference", namespace=c.NAMESPACE)
        declare_groups(self, GROUPS, runtime=[ReferenceParams.PREFIX])
        values = read_groups(self, GROUPS)
        self.scenario: ScenarioParams = values["scenario"]
        self.reference: ReferenceParams = values["reference"]
        watch_groups(self, [ReferenceParams], self._on_params)
        self._pose_pub = self.create_publisher(PoseStamped, c.REFERENCE_POSE, c.SENSOR_QOS)
        self._twist_pub = self.create_publisher(TwistStamped, c.REFERENCE_TWIST, c.SENSOR_QOS)
        mode = values["node"].mode
        if mode == "lockstep":
            self.set_parameters([Parameter("use_sim_time", value=True)])
            self.create_subscription(ClockMsg, c.CLOCK, self._on_clock, c.CLOCK_QOS)
        else:
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(values["timing"].period, self._tick, clock=wall)
        self.get_logger().info(f"scenario '{self.scenario.name}', {mode}")

    def _on_params(self, changed: dict[str, ParamGroup]) -> None:
        self.reference = changed[ReferenceParams.PREFIX]  # type: ignore[assignment]
        self.get_logger().info(f"reference changed: amplitude {self.reference.amplitude:g} m")

    def publish_at(self, t: float) -> None:
        pose, twist = reference_messages(toe_reference(t, self.scenario, self.reference))
        self._pose_pub.publish(pose)
        self._twist_pub.publish(twist)

    def _on_clock(self, msg: ClockMsg) -> None:
        self.publish_at(from_stamp(msg.clock))

    def _tick(self) -> None:
        self.publish_at(self.get_clock().now().nanoseconds * 1e-9)


def main(argv: list[str] | None = None) -> int:
    return run_node("reference", ReferenceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
