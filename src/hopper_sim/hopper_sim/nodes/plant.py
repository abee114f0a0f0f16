"""``plant``: the robot-interface node. Publishes the robot's state, applies the motor command.

Backend: any :class:`hopper_msgs.robot_interface.RobotInterface` registered by entry point
(``node.backend``; the simulator ``sim`` by default). The plant, not the backend, enforces safety:
NaN/inf and foreign/stale/future commands refused, every command clamped to
``safety.max_motor_force``, the watchdog, the realtime rate guard (``safety.rate_guard``: fewer distinct
commands per second of robot time than the law needs, :mod:`.rate_guard`), and 0 N (``deactivate``) on
every exit path: a stop (SIGINT/SIGTERM), the end of a run, an exception in ``read``/``write``, the
node's destruction. A lockstep run with a backend on the system clock is refused at start.

A ROS 2 managed (lifecycle) node, as hardware drivers are (``rclpy.lifecycle``): its parameters are
declared and validated at start (read-only; a bad value: one line, exit 2), then

* configure: the backend opens the device (``configure``), the publishers and the command
  subscription are created (first time; they are kept over cleanup);
* activate: the backend enables the motor (``activate``), the first sample is read, the publishers
  are enabled and the loop starts (:meth:`PlantNode._start_loop`);
* deactivate: the loop stops (:meth:`PlantNode._stop_loop`), 0 N (``deactivate``), nothing is published;
* cleanup: the backend releases the device (``close``); shutdown (and error processing): 0 N and close,
  and shutdown ends the process (exit 0).

A backend error in configure or activate fails the transition (one error line, 0 N; the node stays
in 'unconfigured' / 'inactive'). ``node.autostart`` (default true) configures and activates the node at
start, so ``ros2 run`` alone runs the loop (then such an error ends the node: exit 1); with
``node.autostart:=false`` it waits in 'unconfigured' for a lifecycle client
(``ros2 lifecycle set /hopper/plant configure``, services ``/hopper/plant/change_state``, ``get_state``).

* ``lockstep``: publishes /clock and the state of sample k (one stamp t_k), waits for the command
  stamped t_k, holds it over [t_k, t_k+1) (after ``timing.command_delay_samples`` samples, as the
  offline loop), publishes k+1. Sample 0 goes out once the controller (and ``node.min_subscribers``
  subscribers in all) are matched. Without the awaited command for ``node.resend_period`` (lost to discovery, a
  restarted controller) it publishes sample k again; no time passes meanwhile. It finishes after
  ``sim.duration`` and exits 0.
* ``realtime``: a deadline-driven wall-clock loop at the control rate (:class:`PacedLoop`, run by
  ``run_node``'s spin loop) holds the newest valid command over one period; a command older than
  ``node.command_timeout`` (by its stamp) gives 0 N and a throttled warning until commands return.
  With a simulated robot, time does not run before the first valid command has come and the state
  topics have their ``node.min_subscribers`` (no uncontrolled start while nodes discover each other).
* ``realtime``, the controller in this process and a robot on the system clock (a hardware driver):
  ``node.autostart`` configures at start and activates (enables the motor: the robot starts) once the
  state topics and the controller's outputs have their subscribers matched (``node.min_subscribers``,
  as the simulated robot's start gate), so a recorder started first records the run from its first sample.
* ``realtime`` with the controller in this process (``node.composition`` ``in_process``, executable
  ``control_loop``): each period reads the robot, publishes the state, calls the controller's step
  (no DDS hop: the way ros2_control's controller manager runs controllers in the hardware loop) and
  writes its command, through the same gate (NaN refusal, clamp, watchdog) and after
  ``timing.command_delay_samples`` samples. Motor commands from other publishers are not subscribed
  to (neither an impostor nor a flood can reach the motor or slow the loop); the graph is checked
  once a second and any other publisher is warned about.

NaN/inf commands are refused and counted (``plant/refused_commands``); every applied force is
published on ``plant/applied_force`` (diagnostic).
"""

from __future__ import annotations

import sys
import time
from collections import deque
from collections.abc import Callable
from typing import Protocol

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import UInt64

from hopper_msgs import contract as c
from hopper_msgs.params import NodeParams, ParamError, ParamGroup, SafetyParams, TimingParams
from hopper_msgs.robot_interface import RobotInterface, RobotInterfaceError, backend_class
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import from_stamp, stamp_ns, state_messages, to_stamp, wrench
from hopper_msgs.ros.diagnostics import OK, WARN, Status, publish_diagnostics
from hopper_msgs.ros.pacing import PacedLoop
from hopper_msgs.ros.params import declare_and_read
from hopper_msgs.ros.peers import HOW_TO_SEPARATE, join_run, readers_matched
from hopper_msgs.ros.runtime import EXIT_FAILED, NodeFinished, finish, run_node
from hopper_msgs.types import ControlOutput, RobotState

from ..config import RunConfig
from ..system.protocol import ROBOT_RUNNING
from .command_gate import QUIET, CommandGate, FloodMeter, Refusal, Throttle
from .command_sources import CommandSources, gid_of
from .loop_stats import LoopStats
from .rate_guard import RateGuard

GROUPS = (NodeParams, TimingParams, SafetyParams)
"""The plant's own parameter groups; its backend adds the groups it needs (``parameter_groups``)."""
LINGER_S = 0.5
"""Lockstep: wall seconds the finished plant keeps spinning so the last messages are delivered."""
WARN_THROTTLE_S = 1.0
STALL_WARN_S = 5.0
"""Lockstep: wall seconds without the awaited command before the plant says so (then every few seconds)."""
SUCCESS, FAILURE, ERROR_RETURN = (
    TransitionCallbackReturn.SUCCESS,
    TransitionCallbackReturn.FAILURE,
    TransitionCallbackReturn.ERROR,
)
LOCAL = b"in-process controller"
"""The command gate's source key of the controller stepped in the plant's loop."""
START_SETTLE_S = 0.2
"""Realtime, simulated robot: wall seconds the start conditions must hold (the other endpoints of the
participants just matched get time to match too) before simulated time runs."""
GRAPH_CHECK_S = 1.0
"""In-process loop: wall seconds between looks at the graph for other publishers of motor commands."""
ACTIVATION_CHECK_S = 0.05
"""In-process loop with a robot on the system clock: wall seconds between looks at the matching before the
autostart's activate."""


class LocalController(Protocol):
    """A controller stepped in the plant's loop (reference and controller nodes in ``control_loop``)."""

    def step_in_loop(self, state: RobotState) -> ControlOutput | None:
        """The command for the sample ``state`` (published by the controller), or None (no command)."""

    def outputs_matched(self) -> bool:
        """Every discovered subscriber of the controller's outputs is matched (nothing recorded is lost)."""

    def publish(self) -> None:
        """Publish what the last step computed (reference, command, alpha), after the motor got it."""


SEPARATE_RUNS = (
    "Two runs on one ROS_DOMAIN_ID and namespace mix their data: give each its own ROS_DOMAIN_ID, or its own"
    " namespace (--ros-args -r __ns:=/hopper2)."
)


def plant_parameters(node: Node) -> tuple[type[RobotInterface], dict[str, ParamGroup]]:
    """Declare the plant's own groups, then those of its backend (``node.backend``); their values."""
    values = declare_and_read(node, (NodeParams,))
    backend = backend_class(values["node"].backend)
    rest = [g for g in dict.fromkeys((*GROUPS, *backend.parameter_groups)) if g is not NodeParams]
    values |= declare_and_read(node, rest)
    if values["node"].mode == "lockstep" and not backend.simulated_time:
        raise ParamError(
            f"parameter 'node.mode': lockstep needs a robot that owns simulated time, and backend "
            f"'{values['node'].backend}' runs on the system clock: use node.mode realtime"
        )
    return backend, values


class PlantNode(LifecycleNode):
    def __init__(self, local_controller: LocalController | None = None) -> None:
        """``local_controller``: a controller in this process, stepped in the realtime loop (lockstep ignores
        it: the controller node answers over topics then)."""
        super().__init__("plant", namespace=c.NAMESPACE)
        self._backend, self.values = plant_parameters(self)  # read-only; ParamError: one line, exit 2 (run_node)
        self.cfg = RunConfig(**{p: g for p, g in self.values.items() if p in RunConfig.__dataclass_fields__})
        node: NodeParams = self.cfg.node
        self.max_force = self.cfg.safety.max_motor_force
        self.robot: RobotInterface | None = None
        self._open = False  # robot.close() owed: from configure until cleanup
        self._active = False  # robot.deactivate() (0 N) owed: from configure until deactivate
        self._loop = None  # the loop's timer, while the node is active
        self._interfaces = False  # publishers, subscription, diagnostics: created on the first configure
        self._failure: Exception | None = None  # what failed the last transition
        self._autostarting = False
        self.state = None
        self._applied = None
        self.period = self.cfg.timing.period
        self.gate = CommandGate(node.command_timeout)
        self._warn = Throttle(WARN_THROTTLE_S)
        self.flood = FloodMeter(self.cfg.timing.control_rate_hz, self._on_flood)
        self.stats = LoopStats()
        self.lockstep = node.mode == "lockstep"
        self._local = None if self.lockstep else local_controller
        self._stale = True
        self._watchdog_trips = 0
        safety = self.cfg.safety
        self._rate_guard = None if self.lockstep or safety.rate_guard == "off" else RateGuard(
            self.cfg.timing.control_rate_hz, safety.min_command_share, safety.rate_window)
        if not self.lockstep:
            self.paced = PacedLoop(self.period, self._tick if self._local is None else self._tick_local)
            self._running = False  # simulated time runs (the realtime start gate is passed)
            self._ready_since: float | None = None
            self._delay = deque([(0.0, None)] * (self.cfg.timing.command_delay_samples if self._local else 0))
        self._activation_gate = None  # the timer of the autostart's deferred activate, while it waits
        if node.autostart:
            self._autostart()

    # -- lifecycle --------------------------------------------------------------------------------
    def _autostart(self) -> None:
        """``node.autostart``: configure and activate now. A failure raises what failed, for run_node's one
        line and exit code (a RobotInterfaceError: 1), after 0 N and close."""
        deferred = not self.lockstep and self._local is not None and not self._backend.simulated_time
        self._autostarting = True
        try:
            for trigger in (self.trigger_configure,) if deferred else (self.trigger_configure, self.trigger_activate):
                if trigger() != SUCCESS:
                    self._stop_robot()
                    raise self._failure or RuntimeError("lifecycle transition refused")
        finally:
            self._autostarting = False
        if deferred:
            self._ready_since = None
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self._activation_gate = self.create_timer(ACTIVATION_CHECK_S, self._activate_when_matched, clock=wall)
            least = max(self.cfg.node.min_subscribers - 1, 0)
            self.get_logger().info(
                f"motor off until the state topics have {least} subscriber(s) besides the controller in this"
                " process (node.min_subscribers), and every one the graph shows, matched: then activate"
            )

    def _activate_when_matched(self) -> None:
        """Autostart of the in-process loop with a robot on the system clock: activate once the subscribers are
        matched (held for ``START_SETTLE_S``). A failure ends the node (exit 1) with one line, as at start."""
        if self._lifecycle_state() != "inactive":  # a lifecycle client took over (or the robot was closed)
            self._cancel_activation_gate()
            return
        now = time.monotonic()
        if not self._outputs_matched():
            self._ready_since = None
            return
        if self._ready_since is None:
            self._ready_since = now
        if now - self._ready_since < START_SETTLE_S:
            return
        self._cancel_activation_gate()
        self._autostarting = True
        try:
            ok = self.trigger_activate() == SUCCESS
        finally:
            self._autostarting = False
        if not ok:
            self._stop_robot()
            exc = self._failure
            what = "robot" if isinstance(exc, RobotInterfaceError) else type(exc).__name__
            reason = f"{what}: {exc}"
            self.get_logger().fatal(reason)
            finish(EXIT_FAILED, reason)

    def _cancel_activation_gate(self) -> None:
        if self._activation_gate is not None:
            self.destroy_timer(self._activation_gate)
            self._activation_gate = None

    def _transition(self, name: str, state: LifecycleState, step: Callable[[], None]) -> TransitionCallbackReturn:
        """Run one transition's work: a backend error fails it (FAILURE: back to the state it started
        from; configure closes the device again), anything else is an ERROR (then :meth:`on_error`);
        either way one error line (run_node's instead, when autostarting) and 0 N."""
        self._failure = None
        try:
            step()
        except Exception as exc:
            self._failure = exc
            self._stop_loop()
            super().on_deactivate(state)  # the lifecycle publishers: off again
            self._zero_robot()
            if name == "configure":
                self._close_robot()
            if not self._autostarting:
                what = "robot" if isinstance(exc, RobotInterfaceError) else type(exc).__name__
                self.get_logger().error(f"lifecycle {name} failed: {what}: {exc}; motor at 0 N")
            return FAILURE if isinstance(exc, RobotInterfaceError) else ERROR_RETURN
        return SUCCESS

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Open the device with the node's parameters; create the publishers (disabled until activate)."""
        return self._transition("configure", state, self._configure)

    def _configure(self) -> None:
        node: NodeParams = self.cfg.node
        self.robot = self._backend()
        self._open = self._active = True  # a failing configure still gets 0 N and close
        self.robot.configure(self.values)
        if not self._interfaces:
            self._create_interfaces()
        if self.lockstep:  # a configured robot starts at sample 0
            self._samples = int(round(self.cfg.sim.duration * self.cfg.timing.control_rate_hz))
            self._delay = deque([0.0] * self.cfg.timing.command_delay_samples)
            self._k = 0
            self._finished = False
            self._started = False
        self.get_logger().info(f"configured: backend '{node.backend}' open, motor off until activate")

    def _create_interfaces(self) -> None:
        node: NodeParams = self.cfg.node
        join_run(self, c.PLANT_PARAMETERS, self.values)
        self.sources = CommandSources(self, c.MOTOR_COMMAND, node.command_source)
        self._state_pubs = [
            self.create_lifecycle_publisher(PoseStamped, c.BODY_POSE, qos.SENSOR),
            self.create_lifecycle_publisher(TwistStamped, c.BODY_TWIST, qos.SENSOR),
            self.create_lifecycle_publisher(PoseStamped, c.TOE_POSE, qos.SENSOR),
            self.create_lifecycle_publisher(TwistStamped, c.TOE_TWIST, qos.SENSOR),
            self.create_lifecycle_publisher(WrenchStamped, c.TOE_FORCE, qos.SENSOR),
        ]
        self._clock_pub = (
            self.create_lifecycle_publisher(ClockMsg, c.CLOCK, qos.CLOCK) if self._backend.simulated_time else None
        )
        self._applied_pub = self.create_lifecycle_publisher(WrenchStamped, c.APPLIED_FORCE, qos.SENSOR)
        self._refused_pub = self.create_lifecycle_publisher(UInt64, c.REFUSED_COMMANDS, qos.LATCHED)
        if self._local is None:
            reader = qos.COMMAND if self.lockstep else qos.LATEST  # realtime: the newest command only
            self.create_subscription(WrenchStamped, c.MOTOR_COMMAND, self._on_command_when_active, reader)
        else:
            self._others: list[str] = []
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(GRAPH_CHECK_S, self._check_command_publishers, clock=wall)
        publish_diagnostics(self, node.backend, self._diagnostics)
        self._interfaces = True

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Enable the motor, read the first sample, enable the publishers, start the loop."""
        return self._transition("activate", state, lambda: self._activate(state))

    def _activate(self, state: LifecycleState) -> None:
        node: NodeParams = self.cfg.node
        self._active = True
        self.robot.activate()
        self.state = self.robot.read(self.get_clock().now().nanoseconds * 1e-9)
        super().on_activate(state)  # the lifecycle publishers
        self._refused_pub.publish(UInt64(data=self.gate.refused_total))
        self._start_loop()
        self.get_logger().info(
            f"{node.mode} at {self.cfg.timing.control_rate_hz:g} Hz, backend '{node.backend}'"
            + (f", scenario '{self.cfg.scenario.name}'" if "scenario" in self.values else "")
            + (f", {self._samples} samples" if self.lockstep else "")
            + (", controller in this process" if self._local else "")
        )
        if not self.lockstep and self._local is None:
            self._publish_state()

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the loop, 0 N (the backend's ``deactivate``), publish nothing more."""
        self._stop_loop()
        self._zero_robot()
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Release the device (the backend's ``close``); a later configure opens it again."""
        self._stop_robot()
        self.get_logger().info("cleaned up: robot closed")
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """0 N and close from any state, then end the process (exit 0) once the answer is out."""
        self._stop_loop()
        self._stop_robot()
        super().on_deactivate(state)
        self.create_timer(LINGER_S, self._exit, clock=Clock(clock_type=ClockType.STEADY_TIME))
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Error processing (a transition's unexpected exception): 0 N and close, back to 'unconfigured'."""
        self._stop_loop()
        self._stop_robot()
        super().on_deactivate(state)
        return SUCCESS

    def _lifecycle_state(self) -> str:
        if self._loop is not None:
            return "active"
        return "inactive" if self._open else "unconfigured"

    def _start_loop(self) -> None:
        """Start the control loop (on_activate): the realtime periods (``paced``, run by run_node's spin loop at
        its deadlines), or lockstep's start gate and resends."""
        if self.lockstep:
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self._controller_seen: float | None = None
            self._published_at = self._accepted_at = time.monotonic()
            self._loop = self.create_timer(self.cfg.node.resend_period, self._resend, clock=wall)
        else:
            self._stale = True
            self.paced.start()
            self._loop = self.paced

    def _stop_loop(self) -> None:
        """Stop the control loop (on_deactivate and the error paths): no period runs, no command is
        awaited; lockstep resumes at the same sample after the next activate."""
        if self._loop is None:
            return
        if self.lockstep:
            self.destroy_timer(self._loop)
            self._started = False
        else:
            self.paced.stop()
        self._loop = None

    def _on_command_when_active(self, msg: WrenchStamped, info: dict) -> None:
        if self._loop is not None:  # no sample awaits a command while the node is not active
            self._on_command(msg, info)

    def _publish_state(self) -> None:
        s = self.state
        if self._clock_pub is not None:
            self._clock_pub.publish(ClockMsg(clock=to_stamp(s.t)))
        for pub, msg in zip(self._state_pubs, state_messages(s), strict=True):
            pub.publish(msg)

    def _apply(self, f_motor: float) -> None:
        """Hold ``f_motor`` over the period starting at the current sample, then sample again."""
        self._write(f_motor)
        self.state = self._read()

    def _write(self, f_motor: float, publish: bool = True) -> None:
        """Write ``f_motor``, clamped to ``safety.max_motor_force``, for the period starting at the current
        sample. The clamp is here, for every backend; NaN never gets this far. ``plant/applied_force`` is
        published now, or by :meth:`_flush_applied`."""
        f = min(max(f_motor, -self.max_force), self.max_force)
        try:
            self.robot.write(f)
        except Exception as exc:
            self._robot_failed("write", exc)
        held = self.robot.applied_force
        self._applied = wrench(self.state.t, f if held is None else held)  # what the robot held, or was told
        if publish:
            self._flush_applied()

    def _flush_applied(self) -> None:
        if self._applied is not None:
            self._applied_pub.publish(self._applied)
            self._applied = None

    def _read(self):
        try:
            return self.robot.read(self.get_clock().now().nanoseconds * 1e-9)
        except Exception as exc:
            self._robot_failed("read", exc)

    def _robot_failed(self, what: str, exc: Exception) -> None:
        """A backend error: 0 N (deactivate), one error line, exit 1."""
        self._stop_robot()
        self._fail(f"robot {what} failed: {type(exc).__name__}: {exc}; motor set to 0 N")

    def _stop_robot(self) -> None:
        """0 N and the device released, once, whatever ends the node (a stop, an error, destruction)."""
        self._zero_robot()
        self._close_robot()

    def _zero_robot(self) -> None:
        """0 N (the backend's ``deactivate``), once per configure/activate."""
        if not getattr(self, "_active", False):
            return
        self._active = False
        try:
            self.robot.deactivate()
            self.get_logger().info("robot deactivated: motor at 0 N")
        except Exception as exc:
            self.get_logger().error(f"robot deactivate failed: {type(exc).__name__}: {exc}")

    def _close_robot(self) -> None:
        """The device released (the backend's ``close``), once per configure."""
        if not getattr(self, "_open", False):
            return
        self._open = False
        try:
            self.robot.close()
        except Exception as exc:
            self.get_logger().error(f"robot close failed: {type(exc).__name__}: {exc}")

    def _on_command(self, msg: WrenchStamped, info: dict) -> None:
        f, stamp = msg.wrench.force.z, msg.header.stamp
        gid = gid_of(info)
        controller = self.sources.is_controller(gid)
        self.flood.count()
        if self.lockstep:
            self._lockstep_command(stamp_ns(stamp), f, gid, controller)
            return
        reason = self.gate.offer_realtime(from_stamp(stamp), f, self.state.t, gid, controller)
        if reason is None:
            self.stats.command_received(stamp_ns(stamp), time.monotonic())
        else:
            self._refused(reason, from_stamp(stamp), f, gid)

    def _lockstep_command(self, ns: int, f: float, gid: bytes | None, controller: bool) -> None:
        if self._finished or not self._started:
            return  # no sample is awaited
        silent = time.monotonic() - self._accepted_at > self.cfg.node.resend_period
        reason = self.gate.offer_lockstep(ns, f, stamp_ns(to_stamp(self.state.t)), gid, controller, silent)
        if reason is not None:
            self._refused(reason, ns * 1e-9, f, gid)
            if reason == Refusal.FOREIGN and self.sources.is_known(gid):  # unknown yet: refused, asked again
                self._fail(
                    f"motor commands from {self.sources.describe(gid)}, not the run's controller "
                    f"{self.sources.controller}: lockstep refuses to run with two command sources. "
                    f"{SEPARATE_RUNS}"
                )
            return
        self._accepted_at = time.monotonic()
        self._delay.append(f)
        self._apply(self._delay.popleft())
        self._k += 1
        if self._k >= self._samples:
            self._finish()
            return
        self._publish_state()
        self._published_at = time.monotonic()

    def _refused(self, reason: Refusal, stamp: float, f: float, gid: bytes | None) -> None:
        """Count (``plant/refused_commands``) and warn, throttled per reason; the motor never sees it."""
        self._refused_pub.publish(UInt64(data=self.gate.refused_total))
        if reason in QUIET or not self._warn(reason, time.monotonic()):
            return
        self.get_logger().warning(
            f"refused motor command ({reason}): {f:g} N stamped {stamp:.6f} s from "
            f"{'the controller in this process' if gid == LOCAL else self.sources.describe(gid)}"
            f" at plant time {self.state.t:.6f} s [{self.gate.summary()}]"
        )

    def _on_flood(self, rate: float) -> None:
        if self._warn("flood", time.monotonic()):
            self.get_logger().warning(
                f"command flood: {rate:.0f} motor commands/s at a {self.cfg.timing.control_rate_hz:g} Hz loop, from "
                f"{', '.join(self.sources.publishers())}; only the controller's are applied"
            )

    def _diagnostics(self) -> Status:
        """/diagnostics: loop rate, latency, late and missed periods, watchdog trips, refusals by reason."""
        values: dict[str, object] = {
            "mode": self.cfg.node.mode,
            "control_rate_hz": self.cfg.timing.control_rate_hz,
            "backend": self.cfg.node.backend,
            "backend_active": self._loop is not None,
            "lifecycle_state": self._lifecycle_state(),
            "robot_time_s": "" if self.state is None else f"{self.state.t:.6f}",
            "refused_total": self.gate.refused_total,
            **{f"refused_{reason}": n for reason, n in sorted(self.gate.refused.items())},
        }
        level, message = OK, "running"
        if not self.lockstep:
            values |= {"periods": self.stats.periods, "late": self.stats.late, "missed": self.stats.missed,
                       "watchdog_trips": self._watchdog_trips, "deadlines_skipped": self.paced.skipped}
            if self._rate_guard is not None:
                values["command_rate_low_periods"] = self._rate_guard.low
            if (lat := self.stats.latency_ms()) is not None:
                values |= {"latency_p50_ms": f"{lat[0]:.3f}", "latency_p99_ms": f"{lat[1]:.3f}"}
            if self._stale:
                level, message = WARN, f"no valid motor command for {self.cfg.node.command_timeout:g} s: 0 N"
        if self._loop is None:
            level, message = WARN, f"lifecycle state '{self._lifecycle_state()}': motor at 0 N"
        return Status(level, message, values)

    def _fail(self, reason: str) -> None:
        """End the run with an error (exit 1): one line that says what was found and what to do."""
        self.get_logger().error(reason)
        raise NodeFinished(EXIT_FAILED, reason)

    def _finish(self) -> None:
        self._finished = True
        self.get_logger().info(f"lockstep run complete: {self._k} samples, t = {self.state.t:.6f} s")
        self.create_timer(LINGER_S, self._exit, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _exit(self) -> None:
        finish(0)

    def _resend(self) -> None:
        if not self._started:
            self._start_when_controlled()
        elif not self._finished and time.monotonic() - self._published_at >= self.cfg.node.resend_period:
            self._publish_state()
            self._published_at = time.monotonic()
            waiting = self._published_at - self._accepted_at
            if waiting >= STALL_WARN_S and self._warn("stall", self._published_at):
                self.get_logger().warning(
                    f"no command for sample {self._k} (t = {self.state.t:.6f} s) for {waiting:.0f} s; publishers of "
                    f"{self.sources.topic}: {', '.join(self.sources.publishers()) or 'none'}"
                )

    def _start_when_controlled(self) -> None:
        """Lockstep: publish sample 0 one resend period after every state topic has matched all the
        subscribers the graph shows on it (recorders started before the plant included), at least
        ``node.min_subscribers``, and a command publisher exists.

        The settling period lets the other endpoints of the same participants match too.
        """
        now = time.monotonic()
        least = self.cfg.node.min_subscribers
        counts = [(pub.get_subscription_count(), len(self.get_subscriptions_info_by_topic(pub.topic_name)))
                  for pub in self._state_pubs]
        ready = all(matched >= max(least, discovered) for matched, discovered in counts)
        matched = min(m for m, _ in counts)
        commanded = self.count_publishers(self.resolve_topic_name(c.MOTOR_COMMAND)) > 0
        plants = self.get_publishers_info_by_topic(self.resolve_topic_name(c.PLANT_PARAMETERS))
        if len(plants) > 1:  # another plant is (or just was) on these topics: wait until this run is alone
            if self._warn("another plant", now):
                self.get_logger().warning(f"waiting: {len(plants)} plants publish on these topics; {HOW_TO_SEPARATE}")
            ready = False
        if not ready or not commanded:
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
        if not self._armed(t):
            self._publish_state()
            return
        self._watchdog(t)
        self._guard_rate(t)
        self.stats.tick(stamp_ns(to_stamp(t)))
        self.stats.applied(self.gate.age(t, self.period))
        self._apply(self.gate.force_at(t))
        self._publish_state()
        self.stats.sample_published(stamp_ns(to_stamp(self.state.t)), time.monotonic())

    def _tick_local(self) -> None:
        """Realtime, controller in this process: read sample k, step the controller on it and write its
        command (after ``timing.command_delay_samples``), then publish the sample and what was computed
        from it: the state-to-command latency holds no publishing."""
        start = time.monotonic()
        self.state = self._read()
        self._step_local(start)
        self._publish_state()
        if self._running:  # before, the readers of the outputs may not be matched yet: sample 0's wait
            self._local.publish()
        self._flush_applied()

    def _step_local(self, start: float) -> None:
        t = self.state.t
        out = self._local.step_in_loop(self.state)
        if out is not None:
            reason = self.gate.offer_realtime(out.t, out.f_motor, t, LOCAL)
            if reason is not None:
                self._refused(reason, out.t, out.f_motor, LOCAL)
        if not self._armed(t):
            return
        self._watchdog(t)
        self._guard_rate(t)
        self.stats.periods += 1
        age = self.gate.age(t, self.period)
        self._delay.append((self.gate.force_at(t), age))
        f, age = self._delay.popleft()
        self.stats.applied(None if age is None else age + len(self._delay))
        self._write(f, publish=False)
        self.stats.latencies.append(time.monotonic() - start)

    def _armed(self, t: float) -> bool:
        """Realtime with a simulated robot: time does not start before the first valid command, so the run
        does not begin with the robot falling uncontrolled while the nodes discover each other (a
        wall-clock robot runs from the start, at 0 N until then)."""
        if self._running:
            return True
        if self.robot.simulated_time:
            now = time.monotonic()
            if self.gate.stale(t) or not self._outputs_matched():
                self._ready_since = None
                return False
            if self._ready_since is None:
                self._ready_since = now
            if now - self._ready_since < START_SETTLE_S:
                return False
            self.get_logger().info(f"{ROBOT_RUNNING} first motor command for t = {t:.6f} s: simulated time runs")
        else:
            self.get_logger().info(f"{ROBOT_RUNNING} on the system clock from t = {t:.6f} s")
        self._running = True
        return True

    def _outputs_matched(self) -> bool:
        """Realtime start gate (lockstep has its own): every state topic has matched all the subscribers the
        graph shows on it, at least ``node.min_subscribers`` (of which the controller, when it is in this
        process), and so have the in-process controller's outputs: a recorder started first gets sample 0."""
        least = self.cfg.node.min_subscribers - (1 if self._local is not None else 0)
        if not readers_matched(self, self._state_pubs, least):
            return False
        return self._local is None or self._local.outputs_matched()

    def _check_command_publishers(self) -> None:
        """In-process loop: other publishers of motor commands are never listened to; say so once per change."""
        me = self.sources.controller
        others = [name for name in self.sources.publishers() if name != me]
        if others and others != self._others:
            self.get_logger().warning(
                f"motor commands published by {', '.join(others)} are ignored: this loop applies only the "
                f"controller in its process ({me}). {SEPARATE_RUNS}"
            )
        self._others = others

    def _watchdog(self, t: float) -> None:
        """Warn (throttled) while the held command is stale, count the trips."""
        stale = self.gate.stale(t)
        if stale:
            self.get_logger().warning(
                f"no valid motor command for {self.cfg.node.command_timeout:g} s: motor force 0",
                throttle_duration_sec=WARN_THROTTLE_S,
            )
        elif self._stale:
            self.get_logger().info("motor commands received: control active")
        if stale and not self._stale:
            self._watchdog_trips += 1
        self._stale = stale

    def _guard_rate(self, t: float) -> None:
        """``safety.rate_guard``: the distinct commands applied per second of robot time (:class:`RateGuard`)."""
        guard = self._rate_guard
        if guard is None:
            return
        rate = guard.observe(t, None if self.gate.stale(t) else self.gate.stamp)
        if rate is None:
            return
        reason = (
            f"the loop applied {rate:.0f} distinct motor commands per second of robot time over the last "
            f"{guard.window:g} s, below {guard.min_rate_hz:g} Hz (safety.min_command_share "
            f"{guard.min_share:g} of {guard.rate_hz:g} Hz): that is control at a lower rate, unstable at the "
            "paper's gains (hopper_controller.stability); the machine does not keep up"
        )
        if self.cfg.safety.rate_guard == "stop":
            self._stop_robot()
            self._fail(f"{reason}; motor set to 0 N (safety.rate_guard: stop)")
        self.get_logger().warning(reason, throttle_duration_sec=WARN_THROTTLE_S)

    def on_stop(self, code: int) -> None:
        """Last words, while the context is alive (run_node): 0 N, what was refused, the loop's statistics."""
        self._stop_robot()
        log = self.get_logger()
        log.info(self.gate.summary())
        if not self.lockstep:
            log.info(f"{self.stats.summary()}, watchdog trips {self._watchdog_trips}, "
                     f"deadlines skipped {self.paced.skipped}")

    def destroy_node(self) -> None:
        self._stop_robot()  # also when the node is destroyed without a stop (an exception in a caller)
        super().destroy_node()


def main(argv: list[str] | None = None) -> int:
    return run_node("plant", PlantNode, argv)


if __name__ == "__main__":
    sys.exit(main())
