"""Bags written without DDS: an offline run's samples serialized as the nodes publish them."""

from __future__ import annotations

import json
from pathlib import Path

from rclpy.serialization import serialize_message

from hopper_msgs import contract
from hopper_msgs.ros.conversions import alpha_msg, pose, twist, wrench
from hopper_sim.bag.writer import PARAMS_KEY, BagWriter
from hopper_sim.closed_loop import RunLog
from hopper_sim.config import RunConfig


def sample_messages(log: RunLog, k: int) -> list[tuple[str, object]]:
    """The contract messages of sample k (relative topic names)."""
    t = float(log.t[k])
    return [
        (contract.BODY_POSE, pose(t, log.z_b[k])),
        (contract.BODY_TWIST, twist(t, log.v_b[k])),
        (contract.TOE_POSE, pose(t, log.z_t[k])),
        (contract.TOE_TWIST, twist(t, log.v_t[k])),
        (contract.TOE_FORCE, wrench(t, log.f_contact[k])),
        (contract.REFERENCE_POSE, pose(t, log.z_ref[k])),
        (contract.REFERENCE_TWIST, twist(t, log.v_ref[k])),
        (contract.MOTOR_COMMAND, wrench(t, log.f_motor[k])),
        (contract.ALPHA, alpha_msg(log.alpha[k])),
    ]


def write_log_bag(
    path: Path, log: RunLog, cfg: RunConfig, storage: str = "mcap", skip: tuple[str, ...] = (), flush_every: int = 0,
    skip_first: dict[str, int] | None = None, skip_last: dict[str, int] | None = None,
) -> BagWriter:
    """Write ``log`` as a recorder would (names under /hopper); returns the closed writer.

    ``skip_first``: topic -> how many of its first messages are left out (a recorder that matched late);
    ``skip_last``: of its last (a recorder killed between two writes).

    ``flush_every`` > 0: flush every that many samples and leave the bag open (a crash simulation).
    """
    w = BagWriter(path, storage, {PARAMS_KEY: json.dumps(cfg.as_dict())})
    for t in contract.TOPICS:
        if t.name != contract.CLOCK and t.name not in skip:
            w.add_topic(f"{contract.NAMESPACE}/{t.name}", t.type, t.qos)
    for k in range(len(log.t)):
        stamp = int(round(float(log.t[k]) * 1e9))
        for name, msg in sample_messages(log, k):
            if name not in skip and (skip_first or {}).get(name, 0) <= k < len(log.t) - (skip_last or {}).get(name, 0):
                w.write(f"{contract.NAMESPACE}/{name}", stamp, serialize_message(msg))
        if flush_every and (k + 1) % flush_every == 0:
            w.flush()
    if not flush_every:
        w.close()
    return w
