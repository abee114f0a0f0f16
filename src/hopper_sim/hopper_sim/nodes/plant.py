"""``plant``: the robot-interface node. Publishes the robot's state, applies the motor command.

Backend: :func:`hopper_sim.interface.backend_class` (``node.backend``, ``sim`` by default).

* ``lockstep``: publishes /clock and the state of sample k (one stamp t_k), waits for the command
  stamped t_k, holds it over [t_k, t_k+1) (after ``timing.command_delay_samples`` samples, as the
  offline loop), publishes k+1. Sample 0 goes out once the controller (and ``node.min_subscribers``
  subscribers in all) are matched. Without the awaited command for ``node.resend_period`` (lost to discovery, a
  restarted controller) it publishes sample k again; no time passes meanwhile. It finishes after
  ``sim.duration`` and exits 0.
* ``realtime``: a wall-clock timer at the control rate holds the newest valid command over one
  period; a command older than ``node.command_timeout`` (by its stamp) gives 0 N and a throttled
  warning until commands return.

NaN/inf commands are refused and counted (``plant/refused_commands``); every applied force is
published on ``plant/applied_force`` (diagnostic).
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import UInt64

from hopper_controller.params import ReferenceParams
from hopper_msgs import contract as c
from hopper_msgs.params import NodeParams, ScenarioParams, TimingParams
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import from_stamp, stamp_ns, state_messages, to_stamp, wrench
from hopper_msgs.ros.params import declare_and_read, publish_parameters
from hopper_msgs.ros.runtime import NodeFinished, run_node

from ..config import RunConfig
from ..interface import RobotInterface, backend_class
from ..physics.params import RobotParams, SimParams
from .command_gate import CommandGate
from .loop_stats import LoopStats

GROUPS = (TimingParams, ScenarioParams, SimParams, RobotParams, ReferenceParams, NodeParams)
"""The parameter groups the plant declares (the reference sets the hop scenario's initial state)."""
LINGER_S = 0.5
"""Lockstep: wall seconds the finished plant keeps spinning so the last messages are delivered."""
WARN_THROTTLE_S = 1.0


def plant_config(node: Node) -> RunConfig:
    """Declare the plant's parameters and read them into a RunConfig (other groups at defaults)."""
    return RunConfig(**declare_and_read(node, GROUPS))


class PlantNode(Node):
    def __init__(self) -> None:
        super().__init__("plant", namespace=c.NAMESPACE)
        self.cfg = plant_config(self)
        publish_parameters(self, c.PLANT_PARAMETERS, {g.PREFIX: getattr(self.cfg, g.PREFIX) for g in GROUPS})
        node: NodeParams = self.cfg.node
        self.robot: RobotInterface = backend_class(node.backend).from_config(self.cfg)
        self.period = self.cfg.timing.period
        self.gate = CommandGate(node.command_timeout)
        self.stats = LoopStats()
        self._state_pubs = [
            self.create_publisher(PoseStamped, c.BODY_POSE, qos.SENSOR),
            self.create_publisher(TwistStamped, c.BODY_TWIST, qos.SENSOR),
            self.create_publisher(PoseStamped, c.TOE_POSE, qos.SENSOR),
            self.create_publisher(TwistStamped, c.TOE_TWIST, qos.SENSOR),
            self.create_publisher(WrenchStamped, c.TOE_FORCE, qos.SENSOR),
        ]
        self._clock_pub = self.create_publisher(ClockMsg, c.CLOCK, qos.CLOCK) if self.robot.simulated_time else None
        self._applied_pub = self.create_publisher(WrenchStamped, c.APPLIED_FORCE, qos.SENSOR)
        self._refused_pub = self.create_publisher(UInt64, c.REFUSED_COMMANDS, qos.LATCHED)
        self._refused_pub.publish(UInt64(data=0))
        self.lockstep = node.mode == "lockstep"
        reader = qos.COMMAND if self.lockstep else qos.LATEST  # realtime: the newest command only
        self.create_subscription(WrenchStamped, c.MOTOR_COMMAND, self._on_command, reader)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.state = self.robot.read()
        if self.lockstep:
            self._samples = int(round(self.cfg.sim.duration * self.cfg.timing.control_rate_hz))
            self._delay = deque([0.0] * self.cfg.timing.command_delay_samples)
            self._k = 0
            self._finished = False
            self._started = False
            self._controller_seen: float | None = None
            self._published_at = time.monotonic()
            self.create_timer(node.resend_period, self._resend, clock=wall)
        else:
            self._stale = True
            self.create_timer(self.period, self._tick, clock=wall)
        self.get_logger().info(
            f"{node.mode} at {self.cfg.timing.control_rate_hz:g} Hz, backend '{node.backend}', "
            f"scenario '{self.cfg.scenario.name}'" + (f", {self._samples} samples" if self.lockstep else "")
        )
        if not self.lockstep:
            self._publish_state()

    def _publish_state(self) -> None:
        s = self.state
        if self._clock_pub is not None:
            self._clock_pub.publish(ClockMsg(clock=to_stamp(s.t)))
        for pub, msg in zip(self._state_pubs, state_messages(s), strict=True):
            pub.publish(msg)

    def _apply(self, f_motor: float) -> None:
        """Hold ``f_motor`` over the period starting at the current sample, then sample again."""
        t = self.state.t
        self.robot.write(f_motor)
        self._applied_pub.publish(wrench(t, self.robot.applied_force))
        self.state = self.robot.read()

    def _on_command(self, msg: WrenchStamped) -> None:
        f, stamp = msg.wrench.force.z, msg.header.stamp
        if not math.isfinite(f):
            self.gate.offer(from_stamp(stamp), f)
            self._refused_pub.publish(UInt64(data=self.gate.refused))
            self.get_logger().warning(f"refused motor command {f} (stamp {from_stamp(stamp):.6f} s)")
            return
        if not self.lockstep:
            self.stats.command_received(stamp_ns(stamp), time.monotonic())
            self.gate.offer(from_stamp(stamp), f)
            return
        if self._finished or stamp_ns(stamp) != stamp_ns(to_stamp(self.state.t)):
            return  # not the command of the awaited sample (a duplicate or a stale one)
        self._delay.append(f)
        self._apply(self._delay.popleft())
        self._k += 1
        if self._k >= self._samples:
            self._finish()
            return
        self._publish_state()
        self._published_at = time.monotonic()

    def _finish(self) -> None:
        self._finished = True
        self.get_logger().info(f"lockstep run complete: {self._k} samples, t = {self.state.t:.6f} s")
        self.create_timer(LINGER_S, self._exit, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _exit(self) -> None:
        raise NodeFinished(0)

    def _resend(self) -> None:
        if not self._started:
            self._start_when_controlled()
        elif not self._finished and time.monotonic() - self._published_at >= self.cfg.node.resend_period:
            self._publish_state()
            self._published_at = time.monotonic()

    def _start_when_controlled(self) -> None:
        """Lockstep: publish sample 0 one resend period after every state topic has
        ``node.min_subscribers`` matched subscribers and a command publisher exists.

        The settling period lets the other endpoints of the same participants match too.
        """
        now = time.monotonic()
        matched = min(pub.get_subscription_count() for pub in self._state_pubs)
        commanded = self.count_publishers(self.resolve_topic_name(c.MOTOR_COMMAND)) > 0
        if matched < self.cfg.node.min_subscribers or not commanded:
            self._controller_seen = None
        elif self._controller_seen is None:
            self._controller_seen = now
            self.get_logger().info(f"{matched} subscriber(s) and a controller matched: starting")
        elif now - self._controller_seen >= self.cfg.node.resend_period:
            self._started = True
            self._publish_state()
            self._published_at = now

    def _tick(self) -> None:
        """Realtime: one control period with the newest valid command (0 N if it is stale)."""
        t = self.state.t
        stale = self.gate.stale(t)
        if stale:
            self.get_logger().warning(
                f"no valid motor command for {self.cfg.node.command_timeout:g} s: motor force 0",
                throttle_duration_sec=WARN_THROTTLE_S,
            )
        elif self._stale:
            self.get_logger().info("motor commands received: control active")
        self._stale = stale
        self.stats.tick(stamp_ns(to_stamp(t)))
        self._apply(self.gate.force_at(t))
        self._publish_state()
        self.stats.sample_published(stamp_ns(to_stamp(self.state.t)), time.monotonic())

    def destroy_node(self) -> None:
        if not self.lockstep:
            self.get_logger().info(self.stats.summary())
        super().destroy_node()


def main(argv: list[str] | None = None) -> int:
    return run_node("plant", PlantNode, argv)


if __name__ == "__main__":
    sys.exit(main())
