"""Reliable delivery to a reader that was starved of CPU for a moment (both called by ``hopper_msgs.ros.runtime``).

A RELIABLE writer repairs what a reader missed from its history (the contract's deep histories keep it),
when the reader asks, in answer to the writer's heartbeat. A reader that was starved (a recorder or a test
client on a loaded machine; the transport dropped what it could not take meanwhile) holds every later sample
back until then, as a RELIABLE reader delivers in order.

* :func:`use_prompt_repairs`: before ``rclpy.init``, Fast DDS's timings of ``fastdds_profile.xml`` (a
  heartbeat every 20 ms instead of 3 s) unless the user named a profile: measured here with a subscriber
  stopped 0.8 s at 250 Hz, it caught up 0.2-0.3 s after it resumed, against 0.3-3.1 s with the defaults.
* :func:`deliver_pending`: a writer deleted before its readers got their repairs (the end of a lockstep
  run, Ctrl-C) can repair nothing, so before the writers go the node waits, bounded, until every matched
  reliable reader has acknowledged everything.
"""

from __future__ import annotations

import os
import time
from collections.abc import MutableMapping
from pathlib import Path

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy

PROFILE = Path(__file__).with_name("fastdds_profile.xml")
PROFILE_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"


def use_prompt_repairs(env: MutableMapping[str, str] = os.environ) -> bool:
    """Point Fast DDS at :data:`PROFILE` unless a profile is named already or another RMW is chosen; True if
    it did. Call before ``rclpy.init`` (Fast DDS reads the variable when the first participant is made)."""
    rmw = env.get("RMW_IMPLEMENTATION", "") or "rmw_fastrtps_cpp"
    if env.get(PROFILE_ENV) or not rmw.startswith("rmw_fastrtps") or not PROFILE.is_file():
        return False
    env[PROFILE_ENV] = str(PROFILE)
    return True


DELIVER_TIMEOUT_S = 3.5
"""Longest wait, at the end, for the readers' acknowledgments: more than Fast DDS's default 3 s heartbeat
period (with a profile of the user's own), less than the 5 s ``hopper launch`` and ``ros2 launch`` give a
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
