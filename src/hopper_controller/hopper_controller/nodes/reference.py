"""``reference``: the toe reference of the scenario (Eq. 26-27, or the drop) on the topic contract.

* ``lockstep``: publishes the reference of t_k for every /clock t_k (the plant publishes /clock
  before the state of sample k), stamped t_k, so the controller finds state k and reference k.
* ``realtime``: the reference of t_k for every ``/clock`` t_k too when the plant publishes one (a
  simulated robot: one callback per sample, no timer phase between sample and reference); when no
  ``/clock`` has come ``CLOCK_SILENT_PERIODS`` periods after the start (a hardware robot) a wall-clock
  timer at the control rate publishes the reference of the system clock's time.
* in the plant's process (``in_process``; executable ``control_loop``, realtime): no timer and no
  ``/clock``; the plant's loop calls :meth:`ReferenceNode.reference_at` for each sample it reads and
  hands the reference to the controller with no DDS hop; it is still published for the bag. The
  scenario's time is the robot's time since the loop's first sample (a simulated robot starts at 0; a
  robot on the system clock, e.g. hopper_hw, starts where the system clock is: its drop or hop then
  starts at its first sample, not at an arbitrary phase of the wall clock).

``reference.amplitude`` may change at run time.
"""

from __future__ import annotations

import math
import sys
import time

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
from hopper_msgs.ros.peers import HOW_TO_SEPARATE, join_run, readers_matched
from hopper_msgs.ros.runtime import EXIT_FAILED, NodeFinished, run_node
from hopper_msgs.types import ToeReference

from ..params import ReferenceParams
from ..reference import toe_reference

CLOCK_SILENT_PERIODS = 5
"""Realtime: control periods without a /clock after which the wall-clock timer publishes the reference."""
GROUPS = (TimingParams, ScenarioParams, ReferenceParams, NodeParams)
"""The parameter groups the reference declares (``reference`` may change at run time)."""


class ReferenceNode(Node):
    def __init__(self, in_process: bool = False) -> None:
        """``in_process``: called by a plant in this process (realtime only; lockstep runs over topics)."""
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
        self._clock_at = -math.inf
        self._started_at = time.monotonic()
        self._silent = CLOCK_SILENT_PERIODS * values["timing"].period
        self.in_process = in_process and mode == "realtime"
        if mode == "lockstep":
            follow_plant_clock(self, always=True)
        if not self.in_process:
            self.create_subscription(ClockMsg, c.CLOCK, self._on_clock, qos.CLOCK)
        if mode == "realtime" and not self.in_process:
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(values["timing"].period, self._tick, clock=wall)
        self.get_logger().info(f"scenario '{self.scenario.name}', {mode}")

    def _on_params(self, changed: dict[str, ParamGroup]) -> None:
        self.reference = changed[ReferenceParams.PREFIX]  # type: ignore[assignment]
        self._publish_params(changed)
        self.get_logger().info(f"reference changed: amplitude {self.reference.amplitude:g} m")

    def publish_at(self, t: float) -> None:
        self.reference_at(t)

    def reference_at(self, t: float, since: float = 0.0, publish: bool = True) -> ToeReference:
        """The reference of the sample stamped ``t`` (Eq. 26-27, or the drop, at scenario time ``t - since``),
        stamped ``t`` and published on the reference topics (or later, with :meth:`publish`)."""
        ref = toe_reference(t - since, self.scenario, self.reference)
        if since:
            ref = ref._replace(t=t)
        if publish:
            self.publish(ref)
        return ref

    def publish(self, ref: ToeReference) -> None:
        pose, twist = reference_messages(ref)
        self._pose_pub.publish(pose)
        self._twist_pub.publish(twist)

    def outputs_matched(self) -> bool:
        """Every subscriber the graph shows on the reference topics is matched to this node."""
        return readers_matched(self, (self._pose_pub, self._twist_pub))

    def _on_clock(self, msg: ClockMsg) -> None:
        t = from_stamp(msg.clock)
        if t < self._last_clock:  # one writer delivers in order: this is a second (or restarted) plant
            reason = f"/clock went back from {self._last_clock:.6f} s to {t:.6f} s: {HOW_TO_SEPARATE}"
            self.get_logger().error(reason)
            raise NodeFinished(EXIT_FAILED, reason)
        self._last_clock = t
        self._clock_at = time.monotonic()
        self.publish_at(t)

    def _tick(self) -> None:
        """Realtime without a plant /clock (a hardware robot): the reference of the system clock's time. Once a
        /clock has come the robot is simulated: its silence is a delay or a stop, never a switch of clocks."""
        if self._clock_at == -math.inf and time.monotonic() - self._started_at > self._silent:
            self.publish_at(self.get_clock().now().nanoseconds * 1e-9)


def main(argv: list[str] | None = None) -> int:
    return run_node("reference", ReferenceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
