"""``reference``: the toe reference of the scenario (Eq. 26-27, or the drop) on the topic contract.

* ``lockstep``: publishes the reference of t_k for every /clock t_k (the plant publishes /clock
  before the state of sample k), stamped t_k, so the controller finds state k and reference k.
* ``realtime``: a wall-clock timer at the control rate publishes the reference of the node clock's
  time: the plant's simulated time once its ``/clock`` arrives (:func:`follow_plant_clock`), else the
  system clock (a hardware robot).

``reference.amplitude`` may change at run time.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from hopper_msgs import contract as c
from hopper_msgs.params import NodeParams, ParamGroup, ScenarioParams, TimingParams
from hopper_msgs.ros import qos
from hopper_msgs.ros.clock import follow_plant_clock
from hopper_msgs.ros.conversions import from_stamp, reference_messages
from hopper_msgs.ros.params import declare_and_read, watch_groups
from hopper_msgs.ros.peers import HOW_TO_SEPARATE, join_run
from hopper_msgs.ros.runtime import EXIT_FAILED, NodeFinished, run_node

from ..params import ReferenceParams
from ..reference import toe_reference

GROUPS = (TimingParams, ScenarioParams, ReferenceParams, NodeParams)
"""The parameter groups the reference declares (``reference`` may change at run time)."""


class ReferenceNode(Node):
    def __init__(self) -> None:
        super().__init__("reference", namespace=c.NAMESPACE)
        values = declare_and_read(self, GROUPS, runtime=[ReferenceParams.PREFIX])
        self.scenario: ScenarioParams = values["scenario"]
        self.reference: ReferenceParams = values["reference"]
        self._publish_params = join_run(self, c.REFERENCE_PARAMETERS, values)
        watch_groups(self, [ReferenceParams], self._on_params)
        self._pose_pub = self.create_publisher(PoseStamped, c.REFERENCE_POSE, qos.SENSOR)
        self._twist_pub = self.create_publisher(TwistStamped, c.REFERENCE_TWIST, qos.SENSOR)
        mode = values["node"].mode
        self._last_clock = float("-inf")
        follow_plant_clock(self, always=mode == "lockstep")
        if mode == "lockstep":
            self.create_subscription(ClockMsg, c.CLOCK, self._on_clock, qos.CLOCK)
        else:
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(values["timing"].period, self._tick, clock=wall)
        self.get_logger().info(f"scenario '{self.scenario.name}', {mode}")

    def _on_params(self, changed: dict[str, ParamGroup]) -> None:
        self.reference = changed[ReferenceParams.PREFIX]  # type: ignore[assignment]
        self._publish_params(changed)
        self.get_logger().info(f"reference changed: amplitude {self.reference.amplitude:g} m")

    def publish_at(self, t: float) -> None:
        pose, twist = reference_messages(toe_reference(t, self.scenario, self.reference))
        self._pose_pub.publish(pose)
        self._twist_pub.publish(twist)

    def _on_clock(self, msg: ClockMsg) -> None:
        t = from_stamp(msg.clock)
        if t < self._last_clock:  # one writer delivers in order: this is a second (or restarted) plant
            reason = f"/clock went back from {self._last_clock:.6f} s to {t:.6f} s: {HOW_TO_SEPARATE}"
            self.get_logger().error(reason)
            raise NodeFinished(EXIT_FAILED, reason)
        self._last_clock = t
        self.publish_at(t)

    def _tick(self) -> None:
        self.publish_at(self.get_clock().now().nanoseconds * 1e-9)


def main(argv: list[str] | None = None) -> int:
    return run_node("reference", ReferenceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
