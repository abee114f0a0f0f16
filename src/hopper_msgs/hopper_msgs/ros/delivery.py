"""Nothing left behind when a node's writers go: :func:`deliver_pending` (called by ``hopper_msgs.ros.runtime``).

A RELIABLE writer repairs what a reader missed from its history, when the reader asks (in answer to the
writer's heartbeat). A reader that was starved of CPU for a moment (a recorder on a loaded machine; the
transport dropped what it could not take meanwhile) gets its repairs some time after it resumes: measured
here with Fast DDS 3.2 (a subscriber SIGSTOPped 1.5 s at 250 Hz), 1-3 s, in order, so its later samples
wait meanwhile. A writer deleted before that (the end of a lockstep run, Ctrl-C) can repair nothing, and
the reader's held-back samples are lost with it. So before the writers go, the node waits, bounded, until
every matched reliable reader has acknowledged everything.
"""

from __future__ import annotations

import time

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy

DELIVER_TIMEOUT_S = 3.5
"""Longest wait, at the end, for the readers' acknowledgments: more than Fast DDS's 3 s heartbeat period
(the latest a reader learns what it misses), less than the 5 s ``hopper launch`` and ``ros2 launch`` give a
node to stop. A dead or stopped subscriber that is still matched never acknowledges: then the full wait."""
DELIVER_POLL_S = 0.05


def _reliable(node: Node) -> list:
    return [p for p in node.publishers if p.qos_profile.reliability == ReliabilityPolicy.RELIABLE]


def deliver_pending(node: Node, timeout: float = DELIVER_TIMEOUT_S) -> list[str]:
    """Wait until every reliable reader matched to ``node``'s writers has acknowledged all their samples,
    at most ``timeout`` wall seconds; returns (and warns about) the topics still unacknowledged.

    The writers are polled in turn (Fast DDS sends a heartbeat on each poll), so one slow reader does not hold
    up the others' checks.
    """
    deadline = time.monotonic() + timeout
    pending = _reliable(node)
    try:
        while pending:
            left = deadline - time.monotonic()
            wait = Duration(nanoseconds=int(max(0.0, min(DELIVER_POLL_S, left)) * 1e9))
            pending = [p for p in pending if not p.wait_for_all_acked(wait)]
            if left <= 0:
                break
    except Exception as exc:  # the clean-up must go on (e.g. the context is already shut down)
        node.get_logger().warning(f"could not wait for the readers' acknowledgments: {type(exc).__name__}: {exc}")
        return []
    topics = sorted(p.topic_name for p in pending)
    if topics:
        node.get_logger().warning(
            f"not acknowledged by every reader within {timeout:g} s (a stopped or dead subscriber?): "
            + ", ".join(topics)
        )
    return topics
