"""Shared helpers for tests over real DDS: a private ROS_DOMAIN_ID, node processes, a client node.

* :func:`reserve_domain_id`: a domain id no other cooperating test run on this host holds (an
  exclusive ``flock`` on ``/tmp/hopper-ros-domain-<id>.lock``, released when the process ends).
* fixtures ``ros_domain`` (session: the id, exported to this process for rclpy), ``ros_context``
  (session: an rclpy context on that domain), ``node_set`` (a :class:`NodeSet` whose processes are
  stopped by their PIDs even when the test fails).
* :func:`start_suite`: the three nodes from one resolved params file, as ``hopper launch`` does.
* :class:`ContractClient`: a test node that records every contract topic by stamp, from outside.

Import the fixtures into a test module: ``from ros_helpers import client_fixture, ...  # noqa: F401``
(the functions are named ``*_fixture``; tests ask for ``ros_domain``, ``ros_context``, ``node_set``, ``client``).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import pytest
import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64, UInt64

from hopper_msgs import contract as c
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import stamp_ns
from hopper_sim.config import RunConfig, load_config
from hopper_sim.system.node_table import BY_NAME, CONTROL_LOOP, ros_args, write_params_file
from hopper_sim.system.processes import NodeSet, node_command, reserve_domains, ros_env

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "hopper.yaml"
DOMAIN_IDS = range(30, 101)
"""Candidate ids (below 101: Fast DDS port mapping stays clear of the Linux ephemeral range)."""
RECORDER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
"""The client's readers: KEEP_ALL, so DDS acknowledges every sample at once even while this Python
process is behind (a KEEP_LAST reader that falls 100 samples behind loses them for good)."""


def reserve_domain_id() -> int:
    """Lock and return a free domain id (searched from one derived from the PID)."""
    return reserve_domains(1, first=os.getpid() % len(DOMAIN_IDS), candidates=DOMAIN_IDS)[0]


@pytest.fixture(scope="session", name="ros_domain")
def ros_domain_fixture() -> int:
    domain = reserve_domain_id()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return domain


@pytest.fixture(scope="session", name="ros_context")
def ros_context_fixture(ros_domain: int):
    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


@pytest.fixture(name="node_set")
def node_set_fixture(ros_domain: int):
    """Node processes of one test; all stopped (SIGINT, SIGTERM, SIGKILL) when the test ends."""
    nodes = NodeSet(env=ros_env(ros_domain), out=None)
    try:
        yield nodes
    finally:
        nodes.stop_all(timeout=3.0)


def suite_config(*assignments: str) -> RunConfig:
    """config/hopper.yaml with ``name=value`` overrides (a lockstep plant starts 0.5 s after it sees
    the controller, time for a test client to match the controller's publishers too)."""
    return load_config(CONFIG, ["node.resend_period=0.5", *assignments])


def start_suite(nodes: NodeSet, cfg: RunConfig, tmp: Path, names: Iterable[str] = ("plant", "reference", "controller")):
    """Start the named nodes of ``hopper launch`` from one resolved params file; returns its path."""
    params = write_params_file(cfg, tmp / "params.yaml")
    for spec in CONTROL_LOOP:
        if spec.name in names:
            start_node(nodes, cfg, params, spec.name)
    return params


def start_observed(nodes: NodeSet, client: ContractClient, cfg: RunConfig, tmp: Path) -> Path:
    """Start the suite so that ``client`` sees every message from sample 0 on.

    Reference and controller first; once the client's readers are matched to their writers, the
    plant, told to wait for two subscribers per state topic (the controller and this client, if it
    reads the state).
    """
    if cfg.node.mode == "lockstep" and all(t in client.subscriptions for t in c.STATE_TOPICS):
        cfg = cfg.with_values({"node.min_subscribers": 2})
    params = start_suite(nodes, cfg, tmp, names=("reference", "controller"))
    early = (c.MOTOR_COMMAND, c.ALPHA, *c.REFERENCE_TOPICS)
    subs = [client.subscriptions[t] for t in early if t in client.subscriptions]
    matched = client.spin_until(lambda: all(s.get_publisher_count() > 0 for s in subs), 60.0, nodes)
    assert matched, "controller/reference writers not matched\n" + node_log(nodes, "controller")
    start_node(nodes, cfg, params, "plant")
    return params


def start_node(nodes: NodeSet, cfg: RunConfig, params: Path, name: str) -> None:
    """(Re)start one node of the suite with the suite's params file."""
    spec = BY_NAME[name]
    nodes.start(name, node_command(spec.package, spec.executable, ros_args(params)))


def node_log(nodes: NodeSet, name: str) -> str:
    return "\n".join(nodes.children[name].lines) if name in nodes.children else ""


class ContractClient:
    """A test node on the contract: records every topic by stamp (ns) and can wait for conditions."""

    def __init__(self, context: Context, name: str = "contract_client", topics: Iterable[str] | None = None):
        """Subscribe to ``topics`` (default: every topic of the contract). Fewer topics keep this
        Python process from lagging the 1 kHz nodes."""
        wanted = None if topics is None else set(topics)
        self.node = Node(name, namespace=c.NAMESPACE, context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.state: dict[str, dict[int, float]] = {t: {} for t in c.STATE_TOPICS}
        self.reference: dict[str, dict[int, float]] = {t: {} for t in c.REFERENCE_TOPICS}
        self.command: dict[int, float] = {}
        self.alpha: list[float] = []
        self.applied: dict[int, float] = {}
        self.clock: list[int] = []
        self.refused = 0
        self.arrivals: dict[str, dict[int, float]] = {c.TOE_FORCE: {}, c.MOTOR_COMMAND: {}}
        """Wall (monotonic) receive times of the first message per stamp, for the benchmark."""
        self.subscriptions: dict = {}
        rec = RECORDER_QOS

        def sub(kind, topic, callback, qos):
            if wanted is None or topic in wanted:
                self.subscriptions[topic] = self.node.create_subscription(kind, topic, callback, qos)

        value = {
            PoseStamped: lambda m: m.pose.position.z,
            TwistStamped: lambda m: m.twist.linear.z,
            WrenchStamped: lambda m: m.wrench.force.z,
        }
        kinds = (PoseStamped, TwistStamped, PoseStamped, TwistStamped, WrenchStamped)
        for topic, kind in zip(c.STATE_TOPICS, kinds, strict=True):
            sub(kind, topic, self._recorder(self.state[topic], value[kind], topic), rec)
        for topic, kind in zip(c.REFERENCE_TOPICS, (PoseStamped, TwistStamped), strict=True):
            sub(kind, topic, self._recorder(self.reference[topic], value[kind], topic), rec)
        sub(WrenchStamped, c.MOTOR_COMMAND, self._recorder(self.command, value[WrenchStamped], c.MOTOR_COMMAND), rec)
        sub(WrenchStamped, c.APPLIED_FORCE, self._recorder(self.applied, value[WrenchStamped], ""), rec)
        sub(Float64, c.ALPHA, lambda m: self.alpha.append(m.data), rec)
        sub(ClockMsg, c.CLOCK, lambda m: self.clock.append(stamp_ns(m.clock)), rec)
        sub(UInt64, c.REFUSED_COMMANDS, self._on_refused, qos.LATCHED)
        self._command_pub = None

    def command_publisher(self):
        """The motor command publisher, created on first use and matched to the plant (a lockstep plant
        starts when it sees a command publisher, which must be the controller)."""
        if self._command_pub is None:
            self._command_pub = self.node.create_publisher(WrenchStamped, c.MOTOR_COMMAND, qos.COMMAND)
            self.spin_until(lambda: self._command_pub.get_subscription_count() > 0, 10.0)
            self.spin_for(0.5)  # matched on this side; give the plant's reader time to match too
        return self._command_pub

    def publish_command(self, msg: WrenchStamped) -> None:
        """Publish on the motor command topic."""
        self.command_publisher().publish(msg)

    def _recorder(self, store: dict[int, float], get: Callable, topic: str) -> Callable:
        arrivals = self.arrivals.get(topic)

        def record(msg) -> None:
            ns = stamp_ns(msg.header.stamp)
            if arrivals is not None and ns not in arrivals:
                arrivals[ns] = time.monotonic()
            store[ns] = get(msg)

        return record

    def _on_refused(self, msg: UInt64) -> None:
        self.refused = msg.data

    def spin_until(self, done: Callable[[], bool], timeout: float, nodes: NodeSet | None = None) -> bool:
        """Spin until ``done()`` (True), ``timeout`` wall seconds (False) or a node process died (False)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
            if done():
                return True
            if nodes is not None and any(
                ch.returncode not in (None, 0) and not ch.stopping for ch in nodes.children.values()
            ):
                return False
        return done()

    def spin_until_quiet(self, store: dict, quiet: float = 0.5, timeout: float = 30.0) -> None:
        """Spin until ``store`` got nothing new for ``quiet`` seconds (this process may lag the nodes)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            before = len(store)
            self.spin_for(quiet)
            if len(store) == before:
                return

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def latest_state_stamp(self) -> int | None:
        force = self.state[c.TOE_FORCE]
        return max(force) if force else None

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


@pytest.fixture(name="client")
def client_fixture(ros_context: Context):
    cl = ContractClient(ros_context)
    try:
        yield cl
    finally:
        cl.close()


def series(store: dict[int, float], stamps: list[int]) -> list[float]:
    return [store.get(ns, math.nan) for ns in stamps]


def seconds(ns: int) -> float:
    return ns * 1e-9

