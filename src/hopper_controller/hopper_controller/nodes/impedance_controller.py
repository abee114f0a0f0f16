"""``impedance_controller``: :meth:`HopperController.step` on the topic contract.

Pairs the five state topics and the two reference topics of one sample by their stamp and publishes
the motor command and alpha stamped like the sample.

* ``lockstep``: event-driven; computes sample k as soon as state k and reference k are both in, once
  (a re-sent sample gets the same command again, without stepping the law twice).
* ``realtime``: a wall-clock timer at the control rate steps the law once per new state sample, with
  the newest reference, but only if that reference is at most ``node.command_timeout`` away from the
  state's stamp: a stale reference (its node stopped, or its sim-time clock not synced to /clock yet)
  gives no command, and the plant's watchdog then sets the motor force to zero.
* ``realtime`` in the plant's process (``in_process``; executable ``control_loop``): no state or
  reference subscriptions and no timer; the plant's loop calls :meth:`ControllerNode.step_in_loop`
  with each sample it reads and the reference node's reference of that sample, and the command and
  alpha are still published on their topics (for the bag).

Every group of :class:`ControllerConfig` is declared; its dynamic fields (gains, F_lim, alpha
settings) may change at run time and reach the law through :meth:`HopperController.update`.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import get_type_hints

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Float64

from hopper_msgs import contract as c
from hopper_msgs.params import NodeParams, ParamError, ParamGroup
from hopper_msgs.ros import qos
from hopper_msgs.ros.clock import follow_plant_clock
from hopper_msgs.ros.conversions import (
    alpha_msg,
    reference_from_messages,
    stamp_ns,
    state_from_messages,
    to_stamp,
    wrench,
)
from hopper_msgs.ros.diagnostics import OK, WARN, Status, publish_diagnostics
from hopper_msgs.ros.params import declare_and_read, watch_groups
from hopper_msgs.ros.peers import HOW_TO_SEPARATE, join_run, readers_matched
from hopper_msgs.ros.runtime import EXIT_FAILED, NodeFinished, run_node
from hopper_msgs.types import ControlOutput, RobotState, ToeReference

from ..controller import ControllerConfig, HopperController
from ..stability import preflight

STATE_TYPES = (PoseStamped, TwistStamped, PoseStamped, TwistStamped, WrenchStamped)
REFERENCE_TYPES = (PoseStamped, TwistStamped)


def config_groups() -> dict[str, type[ParamGroup]]:
    """``{ControllerConfig field: group class}``: the groups of the control law."""
    hints = get_type_hints(ControllerConfig)
    return {f.name: hints[f.name] for f in dataclasses.fields(ControllerConfig)}


GROUPS = (*config_groups().values(), NodeParams)
"""The parameter groups the controller declares (all but ``timing`` and ``node`` may change at run time)."""
RESEND_AFTER_TICKS = 10
"""Realtime over topics: ticks without a new sample after which the answer to the held one is sent again."""
RUNTIME = tuple(cls.PREFIX for cls in GROUPS if cls.PREFIX not in ("timing", "node"))


class SampleBuffer:
    """Messages of several topics collected per stamp until every slot of a stamp is filled."""

    def __init__(self, slots: int):
        self.slots = slots
        self.parts: dict[int, list] = {}

    def put(self, ns: int, slot: int, msg: object) -> list | None:
        row = self.parts.setdefault(ns, [None] * self.slots)
        row[slot] = msg
        return row if all(m is not None for m in row) else None

    def drop_before(self, ns: int) -> None:
        for old in [k for k in self.parts if k < ns]:
            del self.parts[old]


class ControllerNode(Node):
    def __init__(self, in_process: bool = False) -> None:
        """``in_process``: stepped by a plant in this process (realtime only; lockstep runs over topics)."""
        super().__init__("impedance_controller", namespace=c.NAMESPACE)
        groups = config_groups()
        values = declare_and_read(self, GROUPS, runtime=RUNTIME)
        self.field_of = {cls.PREFIX: name for name, cls in groups.items()}
        self.controller = HopperController(ControllerConfig(**{n: values[cls.PREFIX] for n, cls in groups.items()}))
        self._publish_params = join_run(self, c.CONTROLLER_PARAMETERS, values)
        watch_groups(self, [cls for cls in GROUPS if cls.PREFIX in RUNTIME], self._on_params)
        self.lockstep = values["node"].mode == "lockstep"
        self.in_process = in_process and not self.lockstep
        self._preflight(values)
        self.max_ref_skew = values["node"].command_timeout
        if not self.in_process:  # in the plant's loop every stamp is the sample's: the node clock plays no part
            follow_plant_clock(self, always=self.lockstep)
        self._cmd_pub = self.create_publisher(WrenchStamped, c.MOTOR_COMMAND, qos.COMMAND)
        self._alpha_pub = self.create_publisher(Float64, c.ALPHA, qos.COMMAND)
        self.states, self.refs = SampleBuffer(5), SampleBuffer(2)
        self.last: ControlOutput | None = None
        self._unpublished: ControlOutput | None = None
        self._held_ticks = 0
        self.last_ns = -1
        self.latest_state: RobotState | None = None
        self.latest_ref: ToeReference | None = None
        reader = qos.SENSOR if self.lockstep else qos.LATEST  # realtime: newest inputs only
        for slot, (topic, kind) in enumerate(zip(c.STATE_TOPICS, STATE_TYPES, strict=True)):
            if not self.in_process:
                self.create_subscription(kind, topic, lambda m, s=slot: self._on_state(s, m), reader)
        for slot, (topic, kind) in enumerate(zip(c.REFERENCE_TOPICS, REFERENCE_TYPES, strict=True)):
            if not self.in_process:
                self.create_subscription(kind, topic, lambda m, s=slot: self._on_ref(s, m), reader)
        if not self.lockstep and not self.in_process:
            period = values["timing"].period
            self.create_timer(period, self._tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._skew_refusals = 0
        publish_diagnostics(self, "controller", self._diagnostics)
        self.get_logger().info(
            f"mode '{values['controller'].mode}', {values['node'].mode}"
            + (", in the plant's loop" if self.in_process else "")
        )

    def _preflight(self, values: dict) -> None:
        """Refuse (or warn about) a rate, delay and gains whose sampled loop is unstable. A realtime loop has
        at least one sample of delay, whatever timing.command_delay_samples says."""
        ctrl, timing = values["controller"], values["timing"]
        self.values_timing = f"{timing.control_rate_hz:g} Hz, delay {timing.command_delay_samples}"
        self.preflight_text = "off"
        if ctrl.preflight == "off":
            return
        # Over topics a realtime loop has at least one sample of delay; in the plant's loop, the configured one.
        exact = self.lockstep or self.in_process
        delay = timing.command_delay_samples if exact else max(1, timing.command_delay_samples)
        check = preflight(values["impedance"], ctrl, ctrl.preflight_m_t, ctrl.preflight_m_b,
                          timing.control_rate_hz, delay)
        self.preflight_text = check.describe()
        if check.stable:
            self.get_logger().info(f"pre-flight: {check.describe()}")
        elif ctrl.preflight == "refuse":
            raise ParamError(
                f"parameter 'timing.control_rate_hz': {check.describe()} (controller.preflight=warn runs it anyway)"
            )
        else:
            self.get_logger().error(f"pre-flight: {check.describe()}: the robot would not be controlled")

    def _on_params(self, changed: dict[str, ParamGroup]) -> None:
        self.controller.update(**{self.field_of[p]: g for p, g in changed.items()})
        self._publish_params(changed)
        self.get_logger().info("parameters changed: " + ", ".join(sorted(changed)))

    def _on_state(self, slot: int, msg) -> None:
        ns = stamp_ns(msg.header.stamp)
        if ns < self.last_ns and self.lockstep:
            # One writer delivers in order, so a lockstep sample older than the one answered is another plant
            # (or a restarted one): answering it would mix two runs' data.
            self._time_went_back(ns)
        if not self.lockstep and ns <= self.last_ns:
            return  # realtime: a sample older than the one already answered
        row = self.states.put(ns, slot, msg)
        if row is None:
            return
        self.latest_state = state_from_messages(*row)
        if self.lockstep:
            self._lockstep(ns)
        else:
            self.states.drop_before(ns + 1)  # older rows can no longer be the newest sample

    def _on_ref(self, slot: int, msg) -> None:
        ns = stamp_ns(msg.header.stamp)
        row = self.refs.put(ns, slot, msg)
        if row is None:
            return
        self.latest_ref = reference_from_messages(*row)
        if self.lockstep:
            self._lockstep(ns)
        else:
            self.refs.drop_before(ns + 1)

    def _lockstep(self, ns: int) -> None:
        if ns == self.last_ns and self.last is not None:
            self._publish(self.last)  # the plant re-sent the sample: same answer, law not stepped
            return
        if ns < self.last_ns or ns not in self.states.parts or ns not in self.refs.parts:
            return
        srow, rrow = self.states.parts[ns], self.refs.parts[ns]
        if None in srow or None in rrow:
            return
        self._compute(state_from_messages(*srow), reference_from_messages(*rrow), ns)
        self.states.drop_before(ns)
        self.refs.drop_before(ns)

    def _diagnostics(self) -> Status:
        """/diagnostics: the law's mode, the pre-flight, samples answered, stale references."""
        values = {
            "mode": self.controller.config.controller.mode,
            "timing": self.values_timing,
            "preflight": self.preflight_text,
            "last_sample_s": f"{self.last_ns * 1e-9:.6f}" if self.last_ns >= 0 else "none",
            "alpha": f"{self.last.alpha:.4f}" if self.last is not None else "none",
            "stale_reference_ticks": self._skew_refusals,
        }
        level = WARN if "UNSTABLE" in self.preflight_text else OK
        return Status(level, self.preflight_text if level == WARN else "running", values)

    def _time_went_back(self, ns: int) -> None:
        reason = (
            f"lockstep state stamped {ns * 1e-9:.6f} s after the sample of {self.last_ns * 1e-9:.6f} s was answered:"
            f" a second plant (or a restarted one) publishes on these topics; {HOW_TO_SEPARATE}"
            " (a restarted plant needs a restarted controller)"
        )
        self.get_logger().error(reason)
        raise NodeFinished(EXIT_FAILED, reason)

    def step_in_loop(self, state: RobotState, ref: ToeReference) -> ControlOutput | None:
        """The plant's loop (in this process) read ``state``; ``ref`` is the reference of that sample. The
        command, or None; it is published by :meth:`publish_in_loop`, once the plant has written it."""
        self.latest_state, self.latest_ref = state, ref
        answered = self.last_ns
        self._tick()
        if self.last_ns == answered:
            return None
        self._unpublished = self.last
        return self.last

    def publish_in_loop(self) -> None:
        """Publish the command and alpha of the last :meth:`step_in_loop` (after the motor got it)."""
        if self._unpublished is not None:
            self._publish(self._unpublished)
            self._unpublished = None

    def outputs_matched(self) -> bool:
        """Every subscriber the graph shows on the command and alpha topics is matched to this node."""
        return readers_matched(self, (self._cmd_pub, self._alpha_pub))

    def _tick(self) -> None:
        """Realtime: step once per new state sample, with the newest reference."""
        st, ref = self.latest_state, self.latest_ref
        if st is None or ref is None:
            return
        ns = stamp_ns(to_stamp(st.t))
        if ns <= self.last_ns:
            self._held_ticks += 1
            if ns == self.last_ns and self._held_ticks % RESEND_AFTER_TICKS == 0 and not self.in_process:
                # the plant holds this sample (waiting for its answer to start time): answer again, in case the
                # answer was lost (realtime readers are best effort); the law is not stepped twice
                self._publish(self.last)
            return
        self._held_ticks = 0
        if abs(st.t - ref.t) > self.max_ref_skew:
            self._skew_refusals += 1
            self.get_logger().warning(
                f"reference at {ref.t:.3f} s is stale for the state at {st.t:.3f} s: no command",
                throttle_duration_sec=1.0,
            )
            return
        self._compute(st, ref, ns)

    def _compute(self, st: RobotState, ref: ToeReference, ns: int) -> None:
        self.last = self.controller.step(st, ref)
        self.last_ns = ns
        if not self.in_process:
            self._publish(self.last)

    def _publish(self, out: ControlOutput) -> None:
        self._cmd_pub.publish(wrench(out.t, out.f_motor))
        self._alpha_pub.publish(alpha_msg(out.alpha))


def main(argv: list[str] | None = None) -> int:
    return run_node("impedance_controller", ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
