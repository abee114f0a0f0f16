"""``player``: publishes a bag's messages again (``hopper bag play``), as ``ros2 bag play`` does.

Usage: ``player BAG [--rate R] [--loop] [--start-offset S] [--topics T ...] [--clock]
[--lockstep REPLY_TOPIC] [--ros-args ...]`` (remap topics with ``-r /hopper/toe/force:=/x``).

* Timed (default): original bag timing scaled by ``--rate``; ``--clock`` publishes /clock with the
  bag time of each message before it, so sim-time nodes follow the bag.
* ``--lockstep REPLY_TOPIC``: exact replay into a controller. Samples (the messages of one
  ``header.stamp``) are published one by one; the next one goes out when REPLY_TOPIC (e.g.
  ``motor/force_command``) has answered with the same stamp. A sample without answer after
  ``RESEND_S`` is published again (the controller answers a re-sent stamp without stepping twice).
  The player first waits for a subscriber on every played topic and a publisher on REPLY_TOPIC.
Exit codes: 0 done (or Ctrl-C), 1 no answer / no subscriber in time, 2 bad arguments or bag.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock as ClockMsg

from hopper_msgs import contract as c
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import to_stamp
from hopper_msgs.ros.runtime import StartError, init_rclpy

from ..bag.errors import BagError
from ..bag.playback import header_stamp_ns, samples, schedule
from ..bag.reader import bag_duration, iter_messages, resolve, topic_types
from .message_types import message_class

RESEND_S = 0.5
ANSWER_TIMEOUT_S = 10.0
MATCH_TIMEOUT_S = 15.0


def build_parser(prog: str = "player") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description="Publish the messages of a rosbag2 bag again.")
    add_play_args(p)
    return p


def add_play_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", help="bag directory")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed factor (timed mode)")
    p.add_argument("--loop", action="store_true", help="play again from the start when done")
    p.add_argument("--start-offset", type=float, default=0.0, metavar="S", help="skip the first S bag seconds")
    p.add_argument("--topics", nargs="+", metavar="T", help="topics to play (full or contract names); default all")
    p.add_argument("--clock", action="store_true", help="publish /clock from the bag time")
    p.add_argument(
        "--lockstep", metavar="REPLY_TOPIC", help="publish sample by sample, each after REPLY_TOPIC answered the last"
    )


def _qos(profiles: list) -> QoSProfile:
    if not profiles:
        return qos.SENSOR
    q = profiles[0]
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(q.depth, 1),
        reliability=ReliabilityPolicy.RELIABLE if q.reliability.name == "RELIABLE" else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL
        if q.durability.name == "TRANSIENT_LOCAL"
        else DurabilityPolicy.VOLATILE,
    )


def chosen_topics(bag_topics: list[str], wanted: list[str] | None) -> list[str]:
    if not wanted:
        return [t for t in bag_topics if t != c.CLOCK]
    out = []
    for w in wanted:
        hit = w if w in bag_topics else resolve(bag_topics, w.lstrip("/"))
        if hit is None:
            raise BagError(f"topic {w!r} is not in the bag (has: {', '.join(sorted(bag_topics))})")
        out.append(hit)
    return out


class PlayerNode(Node):
    def __init__(self, args: argparse.Namespace) -> None:
        super().__init__("player", namespace=c.NAMESPACE)
        self.args = args
        types = topic_types(args.bag)
        self.topics = chosen_topics(list(types), args.topics)
        self.pubs = {t: self.create_publisher(message_class(types[t][0]), t, _qos(types[t][1])) for t in self.topics}
        self.clock_pub = self.create_publisher(ClockMsg, c.CLOCK, qos.CLOCK) if args.clock else None
        self.answered: set[int] = set()
        self.reply_sub = None
        if args.lockstep:
            name = self.resolve_topic_name(args.lockstep)
            contract_topic = c.TOPIC_BY_NAME.get(args.lockstep.lstrip("/"))
            msgtype = types[name][0] if name in types else contract_topic.type if contract_topic else None
            if msgtype is None:
                raise BagError(f"--lockstep {args.lockstep}: unknown topic type (not in the bag nor the contract)")
            self.reply_type = msgtype
            self.reply_sub = self.create_subscription(
                message_class(msgtype), name, self._on_reply, qos.COMMAND, raw=True
            )
        self.published = 0

    def _on_reply(self, data: bytes) -> None:
        stamp = header_stamp_ns(self.reply_type, data)
        if stamp is not None:
            self.answered.add(stamp)

    def publish_clock(self, ns: int) -> None:
        if self.clock_pub is not None:
            self.clock_pub.publish(ClockMsg(clock=to_stamp(ns * 1e-9)))

    def matched(self) -> bool:
        subs = all(p.get_subscription_count() > 0 for p in self.pubs.values())
        return subs and (self.reply_sub is None or self.reply_sub.get_publisher_count() > 0)


def _wait_matched(ex: SingleThreadedExecutor, node: PlayerNode) -> bool:
    end = time.monotonic() + MATCH_TIMEOUT_S
    while not node.matched():
        if time.monotonic() > end:
            return False
        ex.spin_once(timeout_sec=0.05)
    return True


def play_lockstep(ex: SingleThreadedExecutor, node: PlayerNode) -> int:
    log = node.get_logger()
    if not _wait_matched(ex, node):
        log.error(f"no subscriber on every played topic / no publisher on {node.args.lockstep} in time")
        return 1
    msgs = [m for m in iter_messages(node.args.bag, node.topics)]
    start = msgs[0].timestamp_ns + int(node.args.start_offset * 1e9) if msgs else 0
    todo = [s for s in samples(msgs) if s.stamp_ns >= start]
    for sample in todo:
        deadline = time.monotonic() + ANSWER_TIMEOUT_S
        while sample.stamp_ns not in node.answered:
            node.publish_clock(sample.stamp_ns)
            for m in sample.messages:
                node.pubs[m.topic].publish(m.data)
                node.published += 1
            sent = time.monotonic()
            while sample.stamp_ns not in node.answered and time.monotonic() - sent < RESEND_S:
                ex.spin_once(timeout_sec=0.01)
            if time.monotonic() > deadline:
                log.error(f"no answer on {node.args.lockstep} for stamp {sample.stamp_ns * 1e-9:.6f} s")
                return 1
    log.info(f"lockstep replay: {len(todo)} samples answered, {node.published} messages published")
    return 0


def play_timed(ex: SingleThreadedExecutor, node: PlayerNode) -> int:
    args = node.args
    t0 = time.monotonic()
    last_clock = None
    for due, m in schedule(iter_messages(args.bag, node.topics), args.rate, args.start_offset):
        while (wait := t0 + due - time.monotonic()) > 0:
            ex.spin_once(timeout_sec=min(wait, 0.05))
        if m.timestamp_ns != last_clock:
            node.publish_clock(m.timestamp_ns)
            last_clock = m.timestamp_ns
        node.pubs[m.topic].publish(m.data)
        node.published += 1
    node.get_logger().info(f"played {node.published} messages")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    return play(args, argv)


def play(args: argparse.Namespace, ros_argv: list[str]) -> int:
    """Run the player with parsed options (``ros_argv``: the process arguments, for --ros-args)."""
    if not (math.isfinite(args.rate) and args.rate > 0):
        print(f"player: error: --rate must be a positive number, got {args.rate:g}", file=sys.stderr)
        return 2
    if not (math.isfinite(args.start_offset) and args.start_offset >= 0):
        print(f"player: error: --start-offset must be >= 0 s, got {args.start_offset:g}", file=sys.stderr)
        return 2
    if not Path(args.bag).exists():
        print(f"player: error: {args.bag}: no such bag", file=sys.stderr)
        return 2
    try:
        length = bag_duration(args.bag)
    except BagError as exc:
        print(f"player: error: {exc}", file=sys.stderr)
        return 2
    if args.start_offset > length:
        print(f"player: error: --start-offset {args.start_offset:g} s is past the end of the bag ({length:.3f} s)",
              file=sys.stderr)
        return 2
    try:
        init_rclpy("player", ros_argv)
    except StartError as exc:
        print(exc, file=sys.stderr)
        return 2
    node = None
    try:
        node = PlayerNode(args)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        while True:
            code = play_lockstep(ex, node) if args.lockstep else play_timed(ex, node)
            if code or not args.loop:
                return code
            node.answered.clear()
    except BagError as exc:
        print(f"player: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
