"""The device emulator's ground truth in a bag: ``/hopper/truth/*`` topics, for analysis only.

The emulator never puts the truth on the link; it writes it to an npz at exit (``emulator.truth``, one
row per sample frame it built). ``hopper launch --emulate --record BAG`` points the recorder at that
file (``bag.truth``): when the run is over (the loop stopped, then the emulator), the recorder adds it to
the bag before closing it, as standard messages on topics of their own that no node publishes or
subscribes to (the controller never sees them):

=============================  ===============================  ==========================================
topic (under the namespace)    type                             value
=============================  ===============================  ==========================================
``truth/body/pose``            geometry_msgs/msg/PoseStamped    position.z: true body height (m)
``truth/body/twist``           geometry_msgs/msg/TwistStamped   linear.z: true body velocity (m/s)
``truth/toe/pose``             geometry_msgs/msg/PoseStamped    position.z: true toe height (m)
``truth/toe/twist``            geometry_msgs/msg/TwistStamped   linear.z: true toe velocity (m/s)
``truth/toe/force``            geometry_msgs/msg/WrenchStamped  force.z: true ground force (N)
``truth/motor/applied_force``  geometry_msgs/msg/WrenchStamped  force.z: the force the drive held (N)
=============================  ===============================  ==========================================

One message per device period after the release, stamped like the driver stamps that period's sample.

**Stamps.** A sample frame carries the device's time ``t_dev``; the driver (``hardware.stamp: host``)
stamps the state it estimates from it ``t_dev + min(rx - t_dev) + (system clock - monotonic clock)``,
rx being the host's monotonic receive time and the minimum taken over the frames it received: device
time shifted onto the system clock by the smallest offset seen. The emulator records, per frame, the
monotonic time it built the frame (``t_sent``) and once the system-minus-monotonic offset of this
machine, so the truth gets the same mapping: ``t_dev + min(t_sent - t_dev) + clock_offset`` (same
machine, same clocks: this is what an emulator can do that a real board cannot). The two minima differ
by how late the host read the frame that set its own: 0.1-0.45 ms in the runs here, nearly constant over a
run. ``hopper analyze`` removes that offset (the median), pairs each estimated sample with the nearest
truth sample, checks the pairing on the force the drive reports (:mod:`hopper_sim.analysis.estimation`)
and reports all three. With ``hardware.stamp: device`` the truth is stamped ``t_dev``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from hopper_msgs.contract import FRAME_ID, SENSOR_QOS, QosSpec

from .errors import BagError

POSE = "geometry_msgs/msg/PoseStamped"
TWIST = "geometry_msgs/msg/TwistStamped"
WRENCH = "geometry_msgs/msg/WrenchStamped"
TRUTH_TOPICS: dict[str, tuple[str, str]] = {
    "truth/body/pose": (POSE, "z_b"),
    "truth/body/twist": (TWIST, "v_b"),
    "truth/toe/pose": (POSE, "z_t"),
    "truth/toe/twist": (TWIST, "v_t"),
    "truth/toe/force": (WRENCH, "f_contact"),
    "truth/motor/applied_force": (WRENCH, "f_applied"),
}
"""Relative topic -> (message type, truth signal)."""
TRUTH_QOS: QosSpec = SENSOR_QOS
TRUTH_KEY = "hopper.truth"
"""custom_data: JSON summary of the truth (source, samples, stamp offset, link and device counters)."""
SIGNALS = tuple(signal for _, signal in TRUTH_TOPICS.values())


def truth_messages(signals: Mapping[str, np.ndarray]) -> Iterator[tuple[str, int, bytes]]:
    """``(relative topic, stamp ns, CDR bytes)`` of every truth message, in stamp order; ``signals``: ``t`` (the
    stamps, s) and :data:`SIGNALS` (:func:`hopper_sim.emulator.truth.truth_samples`)."""
    from .writer import TYPESTORE

    types = TYPESTORE.types
    header_t, time_t = types["std_msgs/msg/Header"], types["builtin_interfaces/msg/Time"]
    point_t, quat_t, pose_t = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"], types[
        "geometry_msgs/msg/Pose"]
    vec_t = types["geometry_msgs/msg/Vector3"]
    twist_t, wrench_t = types["geometry_msgs/msg/Twist"], types["geometry_msgs/msg/Wrench"]
    zero = vec_t(x=0.0, y=0.0, z=0.0)

    def body(msgtype: str, value: float):
        if msgtype == POSE:
            return {"pose": pose_t(position=point_t(x=0.0, y=0.0, z=value), orientation=quat_t(x=0.0, y=0.0, z=0.0,
                                                                                              w=1.0))}
        vec = vec_t(x=0.0, y=0.0, z=value)
        if msgtype == TWIST:
            return {"twist": twist_t(linear=vec, angular=zero)}
        return {"wrench": wrench_t(force=vec, torque=zero)}

    s = signals
    for k, t in enumerate(s["t"]):
        ns = int(round(float(t) * 1e9))
        header = header_t(stamp=time_t(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=FRAME_ID)
        for topic, (msgtype, signal) in TRUTH_TOPICS.items():
            msg = types[msgtype](header=header, **body(msgtype, float(s[signal][k])))
            yield topic, ns, bytes(TYPESTORE.serialize_cdr(msg, msgtype))


def read_truth(path: str | Path) -> tuple[dict[str, np.ndarray], dict] | None:
    """The truth signals of a bag (``t`` and :data:`SIGNALS`, on the stamps every truth topic has) and its
    ``custom_data`` summary, or None if the bag has no truth topics."""
    from .reader import custom_data, iter_messages, open_reader, resolve
    from .writer import TYPESTORE

    reader = open_reader(path)
    names = [c.topic for c in reader.connections]
    summary = json.loads(custom_data(reader).get(TRUTH_KEY) or "{}")
    reader.close()
    wanted = {name: rel for rel in TRUTH_TOPICS if (name := resolve(names, rel)) is not None}
    if not wanted:
        return None
    if len(wanted) != len(TRUTH_TOPICS):
        missing = sorted(set(TRUTH_TOPICS) - set(wanted.values()))
        raise BagError(f"{path}: bag has part of the ground truth only (missing {', '.join(missing)})")
    by_stamp: dict[str, dict[int, float]] = {rel: {} for rel in TRUTH_TOPICS}
    get = {POSE: lambda m: m.pose.position.z, TWIST: lambda m: m.twist.linear.z, WRENCH: lambda m: m.wrench.force.z}
    for m in iter_messages(path, list(wanted)):
        rel = wanted[m.topic]
        msg = TYPESTORE.deserialize_cdr(m.data, m.msgtype)
        by_stamp[rel][msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec] = get[m.msgtype](msg)
    stamps = sorted(set.intersection(*(set(d) for d in by_stamp.values())))
    out = {"t": np.array(stamps, dtype=np.int64) * 1e-9}
    for rel, (_, signal) in TRUTH_TOPICS.items():
        out[signal] = np.array([by_stamp[rel][ns] for ns in stamps])
    return out, summary
