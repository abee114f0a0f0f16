"""``control_loop``: the plant, the reference and the impedance controller in one process, stepped in the
plant's loop (``node.composition`` ``in_process``).

The way ros2_control's controller manager runs controllers in the hardware loop: each realtime period
reads the robot, computes the reference of that sample, steps the controller on both and writes its
command, with no DDS hop in between. The three nodes keep their names, parameters and topics
(``/hopper/plant``, ``/hopper/reference``, ``/hopper/impedance_controller``: state, reference, command
and alpha are published as with separate processes, so bags, ``ros2 param`` and the recorder see the
same system). In lockstep the nodes share the process but talk over their topics, as separate
processes do.

Reference and controller are made first, so the controller's stability pre-flight refuses a bad rate
before the robot is activated.
"""

from __future__ import annotations

import sys

from rclpy.node import Node

from hopper_controller.nodes.impedance_controller import ControllerNode
from hopper_controller.nodes.reference import ReferenceNode
from hopper_msgs.ros.runtime import run_node
from hopper_msgs.types import ControlOutput, RobotState, ToeReference

from .plant import PlantNode


class InProcessController:
    """What the plant's loop calls each period: the reference of the sample, then the controller's step.

    The scenario's time starts at the loop's first sample (``origin``): 0 for a simulated robot, and for
    a robot on the system clock the wall time of its first sample, so a hardware drop's reference falls
    with the robot from the release (the motor's enable) instead of lying on the ground since 1970.
    """

    def __init__(self, reference: ReferenceNode, controller: ControllerNode):
        self.reference = reference
        self.controller = controller
        self._ref: ToeReference | None = None
        self.origin: float | None = None

    def step_in_loop(self, state: RobotState) -> ControlOutput | None:
        if self.origin is None or state.t < self.origin:  # first sample, or a simulated robot started again
            self.origin = state.t
            if self.origin:
                self.reference.get_logger().info(f"scenario time 0 at the robot's first sample, t = {state.t:.6f} s")
        self._ref = self.reference.reference_at(state.t, self.origin, publish=False)
        return self.controller.step_in_loop(state, self._ref)

    def publish(self) -> None:
        """Publish the reference, command and alpha of the last step (the plant calls it after its write)."""
        if self._ref is not None:
            self.reference.publish(self._ref)
            self._ref = None
        self.controller.publish_in_loop()

    def outputs_matched(self) -> bool:
        return self.reference.outputs_matched() and self.controller.outputs_matched()


def make_nodes() -> list[Node]:
    """Reference, controller, plant (in that order; each made only if the previous ones were)."""
    made: list[Node] = []
    try:
        made.append(ReferenceNode(in_process=True))
        made.append(ControllerNode(in_process=True))
        made.append(PlantNode(local_controller=InProcessController(*made)))
    except BaseException:
        for node in reversed(made):
            node.destroy_node()
        raise
    return made


def in_the_loop(nodes: list[Node]) -> bool:
    """Realtime: the controller is stepped in the plant's loop and nothing takes message info, so the
    EventsExecutor serves the rest (parameters, diagnostics) cheaply; lockstep subscribes over topics."""
    return all(getattr(node, "in_process", True) for node in nodes[:2])


def main(argv: list[str] | None = None) -> int:
    return run_node("control_loop", make_nodes, argv, events=in_the_loop)


if __name__ == "__main__":
    sys.exit(main())
