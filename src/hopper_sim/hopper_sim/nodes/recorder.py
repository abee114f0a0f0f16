"""``recorder``: writes the contract topics into a rosbag2 bag (MCAP by default) with ``rosbags``.

* Subscribes as serialized messages (``raw=True``): the CDR bytes go to the bag untouched.
* QoS per topic from the contract (the publishers' profiles: RELIABLE, and TRANSIENT_LOCAL for the
  latched diagnostics), with a deep queue (:data:`MIN_DEPTH`) so a busy recorder drops nothing at 1 kHz.
* Receive stamps on the node clock (simulated time when ``use_sim_time`` is set).
* Parameters: group ``bag`` (:class:`~hopper_sim.bag.params.BagParams`); every other group of the
  run is declared too, so the same params file sets them, and recorded as JSON in the bag's
  ``custom_data`` (key ``hopper.params``) for ``hopper analyze --compare-offline``.
* The bag is flushed every ``bag.flush_period`` wall seconds; SIGINT/SIGTERM stop the recording,
  drain what DDS has delivered, close the bag and log received vs written counts (also stored in
  ``custom_data`` ``hopper.recorder``). Exit 0, or 1 if a received message was not written.
"""

from __future__ import annotations

import importlib
import json
import re
import signal
import sys
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import get_type_hints

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile
from rclpy.signals import SignalHandlerOptions

from hopper_msgs import contract as c
from hopper_msgs.node_runtime import EXIT_BAD_PARAMS, EXIT_FAILED, EXIT_OK
from hopper_msgs.params import ParamError
from hopper_msgs.ros_params import declare_groups, read_groups

from ..bag.params import BagParams
from ..bag.writer import PARAMS_KEY, BagWriter, QosSpec
from ..config import RunConfig

MIN_DEPTH = 1000
"""Subscription queue depth: one second of a 1 kHz topic."""
DRAIN_QUIET_S = 0.3
"""On stop: keep taking messages until none arrived for this long (wall seconds)."""
DRAIN_MAX_S = 3.0
COUNTS_KEY = "hopper.recorder"
MATCH_CHECK_S = 0.1
PROGRESS_S = 1.0
MATCHED_PREFIX = "publishers matched on:"
"""Log line (then the comma-separated relative topic names) a launcher can wait for."""
PROGRESS_PREFIX = "recording: bag time"


def message_class(type_name: str) -> type:
    """``geometry_msgs/msg/PoseStamped`` -> the rclpy message class."""
    pkg, sub, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)


def selected_topics(p: BagParams, resolve) -> list[c.Topic]:
    """The contract topics chosen by ``bag.topics`` and ``bag.topics_regex`` (``resolve``: relative -> full)."""
    wanted = p.topic_list()
    unknown = [t for t in wanted if t not in c.TOPIC_BY_NAME]
    if unknown:
        raise ParamError(
            f"parameter 'bag.topics': unknown topic(s) {', '.join(unknown)} (contract: "
            f"{', '.join(t.name for t in c.TOPICS)})"
        )
    rx = re.compile(p.topics_regex) if p.topics_regex else None
    chosen = [t for t in c.TOPICS if (not wanted or t.name in wanted) and (rx is None or rx.search(resolve(t.name)))]
    if not chosen:
        raise ParamError("parameters 'bag.topics'/'bag.topics_regex' select no topic")
    return chosen


def qos_spec(q: QoSProfile) -> QosSpec:
    return QosSpec(q.reliability.name.lower(), q.durability.name.lower(), q.history.name.lower(), q.depth)


def default_output() -> Path:
    return Path("bags") / datetime.now(UTC).strftime("hopper_%Y%m%d_%H%M%S")


class RecorderNode(Node):
    def __init__(self) -> None:
        super().__init__("recorder", namespace=c.NAMESPACE)
        hints = get_type_hints(RunConfig)
        groups = [hints[name] for name in RunConfig.__dataclass_fields__]
        declare_groups(self, groups)
        self.cfg = RunConfig(**read_groups(self, groups))
        if self.cfg.node.mode == "lockstep" and self.cfg.node.backend == "sim":
            self.set_parameters([Parameter("use_sim_time", value=True)])  # receive stamps in simulated time
        p: BagParams = self.cfg.bag
        topics = selected_topics(p, self.resolve_topic_name)
        out = Path(p.output) if p.output else default_output()
        if out.exists():
            raise ParamError(f"parameter 'bag.output': {out} exists already (a bag is never overwritten)")
        out.parent.mkdir(parents=True, exist_ok=True)
        self.writer = BagWriter(out, p.storage, {PARAMS_KEY: json.dumps(self.cfg.as_dict())})
        self.received: dict[str, int] = {}
        self.last_message = time.monotonic()
        self.last_stamp = 0
        self._reported = 0
        self.subs = {}
        for t in topics:
            name = self.resolve_topic_name(t.name)
            self.writer.add_topic(name, t.type, qos_spec(t.qos))
            self.received[name] = 0
            self.subs[t.name] = self.create_subscription(
                message_class(t.type), name, self._callback(name), self._qos(t.qos), raw=True
            )
        self.writer.flush()  # topics and definitions on disk before the first message
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p.flush_period, self.writer.flush, clock=wall)
        self.matched: set[str] = set()
        self.create_timer(MATCH_CHECK_S, self._check_matched, clock=wall)
        self.create_timer(PROGRESS_S, self._progress, clock=wall)
        self.get_logger().info(f"recording {len(topics)} topics to {out} ({p.storage})")

    def _check_matched(self) -> None:
        """Log the topics with matched publishers whenever that set changes (launchers wait for it)."""
        now = {name for name, sub in self.subs.items() if sub.get_publisher_count() > 0}
        if now != self.matched:
            self.matched = now
            self.get_logger().info(f"{MATCHED_PREFIX} {','.join(sorted(now))}")

    def _progress(self) -> None:
        n = sum(self.received.values())
        if n and n != self._reported:
            self._reported = n
            self.get_logger().info(f"{PROGRESS_PREFIX} {self.last_stamp * 1e-9:.3f} s, {n} messages")

    @staticmethod
    def _qos(q: QoSProfile) -> QoSProfile:
        durability = DurabilityPolicy.TRANSIENT_LOCAL if q.durability == DurabilityPolicy.TRANSIENT_LOCAL else (
            DurabilityPolicy.VOLATILE)
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=max(q.depth, MIN_DEPTH), reliability=q.reliability,
            durability=durability,
        )

    def _callback(self, name: str):
        def on_message(data: bytes) -> None:
            self.received[name] += 1
            self.last_message = time.monotonic()
            self.last_stamp = self.get_clock().now().nanoseconds
            self.writer.write(name, self.last_stamp, data)

        return on_message

    def close(self) -> int:
        """Close the bag; log and return the exit code (1 if something received was not written)."""
        counts = self.writer.counts()
        received, written = sum(self.received.values()), sum(counts.values())
        self.writer.set_custom_data(COUNTS_KEY, json.dumps({"received": received, "written": written}))
        self.writer.close()
        lost = {k: v - counts.get(k, 0) for k, v in self.received.items() if v != counts.get(k, 0)}
        log = self.get_logger()
        log.info(f"bag closed: {self.writer.path}: received {received}, written {written} messages")
        if lost:
            log.error(f"not written: {lost}")
            return EXIT_FAILED
        return EXIT_OK


def _drain(executor: SingleThreadedExecutor, node: RecorderNode) -> None:
    """Take what DDS has already delivered (the publishers may have sent their last samples)."""
    start = time.monotonic()
    while time.monotonic() - node.last_message < DRAIN_QUIET_S and time.monotonic() - start < DRAIN_MAX_S:
        executor.spin_once(timeout_sec=0.05)
    executor.spin_once(timeout_sec=0.0)


def main(argv: list[str] | None = None) -> int:
    """Own SIGINT/SIGTERM handling (not rclpy's) so the context is still alive to drain and close."""
    rclpy.init(args=list(sys.argv if argv is None else argv), signal_handler_options=SignalHandlerOptions.NO)
    stop = {"flag": False}

    def on_signal(_sig, _frame) -> None:
        stop["flag"] = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node = None
    try:
        try:
            node = RecorderNode()
        except (ParamError, ParameterException, OSError) as exc:
            rclpy.logging.get_logger("recorder").fatal(f"invalid parameters: {exc}")
            return EXIT_BAD_PARAMS
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop["flag"]:
            executor.spin_once(timeout_sec=0.1)
        node.last_message = time.monotonic()
        _drain(executor, node)
        return node.close()
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
