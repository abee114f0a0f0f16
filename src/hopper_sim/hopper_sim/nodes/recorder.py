"""``recorder``: writes the contract topics into a rosbag2 bag (MCAP by default) with ``rosbags``.

* Subscribes as serialized messages (``raw=True``): the CDR bytes go to the bag untouched.
* QoS per topic from the contract (the publishers' profiles: RELIABLE, and TRANSIENT_LOCAL for the
  latched diagnostics), with KEEP_ALL readers so a busy recorder drops nothing at 1 kHz.
* Receive stamps on the node clock (simulated time when ``use_sim_time`` is set).
* Parameters: group ``bag`` (:class:`~hopper_sim.bag.params.BagParams`); every other group of the
  run is declared too, so the same params file sets them, and recorded as JSON in the bag's
  ``custom_data`` (key ``hopper.params``) for ``hopper analyze --compare-offline``.
* The bag is flushed every ``bag.flush_period`` wall seconds; SIGINT/SIGTERM stop the recording,
  drain what DDS has delivered, close the bag and log received vs written counts (also stored in
  ``custom_data`` ``hopper.recorder``). Exit 0, or 1 if a received message was not written.
* Gaps per stamped topic (missing at the start, inside, and at the end once the run is over) in the log
  and in ``custom_data`` ``hopper.gaps``; lockstep samples lost in the run: exit 1.
* The progress line (``recording: bag time X s``, every second) gives the stamp every checked topic has
  got to (:meth:`RecorderNode.complete_to_ns`), not the newest message: after a stall a topic waits in
  DDS for its repairs, and launchers and tests wait on this.
* ``bag.truth`` (set by ``hopper launch --emulate --record``): the device emulator's ground truth npz,
  added at close as the ``truth/*`` topics (:mod:`hopper_sim.bag.truth`; not counted as received).
"""

from __future__ import annotations

import dataclasses
import json
import re
import signal
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from hopper_msgs import contract as c
from hopper_msgs.params import ParamError
from hopper_msgs.ros import qos
from hopper_msgs.ros.clock import follow_plant_clock
from hopper_msgs.ros.params import declare_and_read
from hopper_msgs.ros.peers import INSTANCE_KEY
from hopper_msgs.ros.runtime import EXIT_BAD_PARAMS, EXIT_FAILED, EXIT_OK, StartError, init_rclpy

from ..bag.gaps import Gaps, GridCoverage
from ..bag.params import BagParams
from ..bag.playback import header_stamp_ns
from ..bag.truth import TRUTH_KEY, TRUTH_QOS, TRUTH_TOPICS, truth_messages
from ..bag.writer import PARAMS_KEY, BagWriter
from ..config import GROUPS as RUN_GROUPS
from ..config import RunConfig
from ..emulator.truth import load_truth, summary_json, truth_samples
from ..system.protocol import RECORDER_CLOSED, RECORDER_MATCHED, RECORDER_PROGRESS
from .message_types import message_class

GROUPS = tuple(RUN_GROUPS.values())
"""The recorder declares every group of the run (the same params file sets them; they go into the bag)."""
MIN_DEPTH = 1000
"""Subscription queue depth: one second of a 1 kHz topic."""
DRAIN_QUIET_S = 0.3
"""On stop: keep taking messages until none arrived for this long (wall seconds)."""
DRAIN_QUIET_LOCKSTEP_S = 1.5
"""The same in a lockstep run of known length, which ends the drain as soon as the run is complete."""
DRAIN_MAX_S = 3.0
COUNTS_KEY = "hopper.recorder"
GAPS_KEY = "hopper.gaps"
"""custom_data: JSON ``{topic: Gaps.as_dict()}`` of the stamped topics."""
MIXED_KEY = "hopper.mixed_runs"
GRID_TOPICS = (*c.STATE_TOPICS, *c.REFERENCE_TOPICS, c.MOTOR_COMMAND, c.APPLIED_FORCE)
"""Topics with one message per control sample, stamped with the sample's time."""
MATCH_CHECK_S = 0.1
PROGRESS_S = 1.0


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


def default_output() -> Path:
    return Path("bags") / datetime.now(UTC).strftime("hopper_%Y%m%d_%H%M%S")


class RecorderNode(Node):
    def __init__(self, **node_kwargs) -> None:
        """``node_kwargs``: passed to :class:`rclpy.node.Node` (a context and parameter overrides in tests)."""
        super().__init__("recorder", namespace=c.NAMESPACE, **node_kwargs)
        self.cfg = RunConfig(**declare_and_read(self, GROUPS))
        follow_plant_clock(self, always=self.cfg.node.mode == "lockstep")  # receive stamps in the plant's time
        p: BagParams = self.cfg.bag
        topics = selected_topics(p, self.resolve_topic_name)
        out = Path(p.output) if p.output else default_output()
        if out.exists():
            raise ParamError(f"parameter 'bag.output': {out} exists already (a bag is never overwritten)")
        out.parent.mkdir(parents=True, exist_ok=True)
        self.writer = BagWriter(out, p.storage, {PARAMS_KEY: json.dumps(self.cfg.as_dict())})
        self.received: dict[str, int] = {}
        self.node_params: dict[str, dict] = {}
        """The first parameters message of each control-loop node (what it started with)."""
        self.instances: dict[str, set] = {}
        self.run_ids: set[str] = set()
        self.coverage: dict[str, GridCoverage] = {}
        """Grid samples received per stamped topic (gaps are reported at close and in the bag)."""
        self.last_message = time.monotonic()
        self.last_stamp = 0
        self._reported = 0
        self.subs = {}
        for t in topics:
            name = self.resolve_topic_name(t.name)
            self.writer.add_topic(name, t.type, t.qos)
            self.received[name] = 0
            self.subs[t.name] = self.create_subscription(
                message_class(t.type), name, self._callback(name, t.name, t.type), self._qos(t.qos), raw=True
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
            self.get_logger().info(f"{RECORDER_MATCHED} {','.join(sorted(now))}")

    def _progress(self) -> None:
        n = sum(self.received.values())
        if n and n != self._reported and (t := self.complete_to_ns()) is not None:
            self._reported = n
            self.get_logger().info(f"{RECORDER_PROGRESS} {t * 1e-9:.3f} s, {n} messages")

    def _checked_topics(self) -> tuple[str, ...]:
        """Grid topics that must go on to the run's end together: in lockstep all of them (one message per
        sample each), in realtime the plant's state topics (published together every period)."""
        topics = GRID_TOPICS if self.cfg.node.mode == "lockstep" else c.STATE_TOPICS
        return tuple(t for t in topics if t in self.subs)

    def lockstep_last_k(self) -> int | None:
        """The last sample of a lockstep run, from the parameters the plant published (None if unknown)."""
        plant = self.node_params.get(c.PLANT_PARAMETERS)
        if self.cfg.node.mode != "lockstep" or not plant:
            return None
        try:
            return int(round(float(plant["sim.duration"]) * float(plant["timing.control_rate_hz"]))) - 1
        except (KeyError, TypeError, ValueError):
            return None

    def complete_to_ns(self) -> int | None:
        """Stamp every checked topic has got to (and, in lockstep, alpha, which has one message per sample but
        no stamp); the last receive time if no checked topic is recorded; None while one has nothing yet.
        A RELIABLE reader delivers in order, so everything up to it is in the bag, or lost for good and
        counted as a gap. Launchers and tests wait on this, not on the newest message: after a stall a
        topic waits in DDS for its repairs and is behind the others."""
        topics = self._checked_topics()
        if not topics:
            return self.last_stamp
        ends = [cov.last_k() if (cov := self.coverage.get(t)) else None for t in topics]
        if None in ends:
            return None
        period = round(self.cfg.timing.period * 1e9)
        k = min(ends)
        if self.cfg.node.mode == "lockstep" and c.ALPHA in self.subs:
            alphas = self.received[self.resolve_topic_name(c.ALPHA)]
            if not alphas:
                return None
            k = min(k, alphas - 1)
        return k * period

    @staticmethod
    def _qos(spec: c.QosSpec) -> QoSProfile:
        """The publisher's profile with a KEEP_ALL reader: DDS acknowledges every sample as it arrives, however
        far this Python process is behind (up to Fast DDS's default 5000 unread samples per topic; beyond
        that it stops acknowledging and the writer keeps them). A KEEP_LAST reader (depth 1000, as before)
        overwrites the oldest unprocessed samples when the recorder is starved for more than its depth.
        What the transport drops while the whole process is starved (its DDS threads too) comes back as
        repairs from the writers' histories, which the contract makes 10000 samples deep (at depth 100
        they were lost: ``test/test_recorder_starved.py``); whatever still goes missing is counted as gaps."""
        return qos.profile(dataclasses.replace(spec, history="keep_all", depth=max(spec.depth, MIN_DEPTH)))

    def _callback(self, name: str, relative: str, msgtype: str):
        parameters = relative in c.PARAMETER_TOPICS
        on_grid = relative in GRID_TOPICS

        def on_message(data: bytes) -> None:
            if parameters:
                self._on_parameters(relative, data)
            elif on_grid and (stamp := header_stamp_ns(msgtype, data)) is not None:
                self._coverage(relative).add(stamp)
            self.received[name] += 1
            self.last_message = time.monotonic()
            self.last_stamp = self.get_clock().now().nanoseconds
            self.writer.write(name, self.last_stamp, data)

        return on_message

    def _coverage(self, relative: str) -> GridCoverage:
        cov = self.coverage.get(relative)
        if cov is None:  # the grid starts at 0 in the plant's simulated time, at the first sample otherwise
            from_zero = bool(self.get_parameter("use_sim_time").value)
            cov = self.coverage[relative] = GridCoverage(round(self.cfg.timing.period * 1e9), from_zero)
        return cov

    def _on_parameters(self, relative: str, data: bytes) -> None:
        doc = json.loads(deserialize_message(data, String).data)
        self.node_params.setdefault(relative, doc)
        self.instances.setdefault(relative, set()).add(doc.get(INSTANCE_KEY))
        if doc.get("node.run_id"):
            self.run_ids.add(doc["node.run_id"])

    def mixed_runs(self) -> str | None:
        """Why the bag holds data of more than one run, if it does (two plants, two run ids)."""
        plants = self.instances.get(c.PLANT_PARAMETERS, set())
        if len(plants) > 1:
            return f"{len(plants)} plants published on {self.resolve_topic_name(c.PLANT_PARAMETERS)}"
        if len(self.run_ids) > 1:
            return f"nodes of {len(self.run_ids)} runs ({', '.join(sorted(self.run_ids))})"
        return None

    def gaps(self) -> dict[str, Gaps]:
        """Per stamped topic. Once the run is over (no publisher left on the checked topics,
        :meth:`_checked_topics`, or, in lockstep, one of them got the run's last sample: the graph can lag
        a departed writer), a checked topic that stopped before the others also counts the samples after its
        last one as ``missing_end`` (they were still waiting for repairs when their writer went); a recorder
        stopped while the run goes on just ends the bag there."""
        checked = self._checked_topics()
        ends = [k for t in checked if (cov := self.coverage.get(t)) and (k := cov.last_k()) is not None]
        last = self.lockstep_last_k()
        over = all(self.subs[t].get_publisher_count() == 0 for t in checked) or (
            last is not None and bool(ends) and max(ends) >= last
        )
        end_k = max(ends) if ends and over else None
        if over and last is not None:
            end_k = last
        return {
            topic: cov.gaps(end_k if topic in checked else None) for topic, cov in sorted(self.coverage.items())
        }

    def alpha_mismatch(self) -> str | None:
        """Lockstep: why the unstamped ``controller/alpha`` cannot be matched to the motor commands by order
        (the controller publishes one alpha with every command, re-sent answers included), if it cannot."""
        if self.cfg.node.mode != "lockstep" or c.ALPHA not in self.subs or c.MOTOR_COMMAND not in self.subs:
            return None
        alphas = self.received[self.resolve_topic_name(c.ALPHA)]
        commands = self.received[self.resolve_topic_name(c.MOTOR_COMMAND)]
        if alphas == commands:
            return None
        return f"{alphas} alpha messages for {commands} motor commands (alpha is matched to the commands by order)"

    def lockstep_complete(self) -> bool:
        """Lockstep, run length known: every checked topic got the run's last sample and alpha is complete
        (the recorder's drain at stop waits for this, bounded, rather than for a quiet moment)."""
        last = self.lockstep_last_k()
        if last is None:
            return False
        for t in self._checked_topics():
            cov = self.coverage.get(t)
            if cov is None or cov.last_k() is None or cov.last_k() < last:
                return False
        return self.alpha_mismatch() is None

    def run_parameters(self) -> dict:
        """The run's parameters: the recorder's own, overridden by what the plant, controller and
        reference published they run with (``contract.PARAMETER_TOPICS``, in that precedence)."""
        params = self.cfg.as_dict()
        for topic in c.PARAMETER_TOPICS:
            params.update({k: v for k, v in self.node_params.get(topic, {}).items() if k in params})
        missing = [t for t in c.PARAMETER_TOPICS if t not in self.node_params]
        if missing:
            self.get_logger().warning(
                f"no parameters received from {', '.join(missing)}: the bag stores the recorder's values for them"
            )
        return params

    def add_truth(self) -> None:
        """``bag.truth``: the emulator's ground truth as the truth/* topics (a missing or unreadable file is
        warned about: the bag then has no truth)."""
        path = self.cfg.bag.truth
        if not path:
            return
        log = self.get_logger()
        try:
            samples = truth_samples(load_truth(path), self.cfg.hardware.stamp)
        except (OSError, ValueError, KeyError) as exc:
            log.warning(f"no ground truth added: {path}: {exc}")
            return
        names = {}
        for rel, (msgtype, _) in TRUTH_TOPICS.items():
            names[rel] = self.resolve_topic_name(rel)
            self.writer.add_topic(names[rel], msgtype, TRUTH_QOS)
        for rel, ns, data in truth_messages(samples.signals):
            self.writer.write(names[rel], ns, data)
        self.writer.set_custom_data(TRUTH_KEY, summary_json(samples))
        log.info(
            f"ground truth added: {samples.summary['samples']} samples from {path} on "
            f"{self.resolve_topic_name('truth')}/* (stamp offset {samples.summary['stamp_offset_s']:.6f} s)"
        )

    def close(self) -> int:
        """Close the bag; log and return the exit code (1 if something received was not written)."""
        self.add_truth()
        counts = {k: v for k, v in self.writer.counts().items() if k in self.received}
        received, written = sum(self.received.values()), sum(counts.values())
        self.writer.set_custom_data(COUNTS_KEY, json.dumps({"received": received, "written": written}))
        self.writer.set_custom_data(PARAMS_KEY, json.dumps(self.run_parameters()))
        gaps = self.gaps()
        self.writer.set_custom_data(GAPS_KEY, json.dumps({t: g.as_dict() for t, g in gaps.items()}))
        mixed = self.mixed_runs()
        if mixed:
            self.writer.set_custom_data(MIXED_KEY, mixed)
        self.writer.close()
        lost = {k: v - counts.get(k, 0) for k, v in self.received.items() if v != counts.get(k, 0)}
        log = self.get_logger()
        code = EXIT_OK
        for topic, g in gaps.items():
            if g.missing:
                log.warning(f"gaps: {topic}: {g.describe(self.cfg.timing.period)} (of {g.received + g.missing})")
        lockstep_loss = self.cfg.node.mode == "lockstep" and any(
            gaps[t].missing_inside or gaps[t].missing_end for t in self._checked_topics() if t in gaps
        )
        if alpha := self.alpha_mismatch():
            log.warning(f"gaps: {c.ALPHA}: {alpha}")
            lockstep_loss = True
        if lockstep_loss:
            log.error("lockstep samples lost inside the run or at its end (see the gaps above): the bag is incomplete")
            code = EXIT_FAILED
        if mixed:
            log.error(f"the bag mixes runs: {mixed}; do not analyze it")
            code = EXIT_FAILED
        log.info(f"bag closed: {self.writer.path}: " + RECORDER_CLOSED.format(received=received, written=written))
        if lost:
            log.error(f"not written: {lost}")
            return EXIT_FAILED
        return code


def _drain(executor: Executor, node: RecorderNode) -> None:
    """Take what DDS has already delivered (the publishers may have sent their last samples): until nothing
    came for ``DRAIN_QUIET_S``; in a lockstep run of known length, until every checked topic and alpha are
    complete or nothing came for ``DRAIN_QUIET_LOCKSTEP_S`` (a loaded recorder can be quiet for 0.3 s with
    the last samples still in its readers); at most ``DRAIN_MAX_S``."""
    start = time.monotonic()
    lockstep = node.lockstep_last_k() is not None
    quiet = DRAIN_QUIET_LOCKSTEP_S if lockstep else DRAIN_QUIET_S

    def pending() -> bool:
        return time.monotonic() - node.last_message < quiet and not (lockstep and node.lockstep_complete())

    while pending() and time.monotonic() - start < DRAIN_MAX_S:
        executor.spin_once(timeout_sec=0.05)
    executor.spin_once(timeout_sec=0.0)


def main(argv: list[str] | None = None) -> int:
    """Own SIGINT/SIGTERM handling (not rclpy's) so the context is still alive to drain and close."""
    try:
        init_rclpy("recorder", list(sys.argv if argv is None else argv), signal_handler_options=SignalHandlerOptions.NO)
    except StartError as exc:
        print(exc, file=sys.stderr)
        return EXIT_BAD_PARAMS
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
        executor = EventsExecutor()  # half the CPU of the SingleThreadedExecutor for 1 kHz topics (bench/nodes.py)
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
