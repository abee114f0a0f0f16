"""The player's schedule (ROS-free): header stamps from CDR bytes, timed schedule, lockstep samples."""

from __future__ import annotations

import pytest
from rclpy.serialization import serialize_message

from hopper_msgs.ros.conversions import alpha_msg, pose, wrench
from hopper_sim.bag.playback import header_stamp_ns, samples, schedule
from hopper_sim.bag.reader import BagMessage


def msg(topic: str, ros_msg, ts_ns: int) -> BagMessage:
    kind = {"PoseStamped": "geometry_msgs/msg/PoseStamped", "WrenchStamped": "geometry_msgs/msg/WrenchStamped",
            "Float64": "std_msgs/msg/Float64"}[type(ros_msg).__name__]
    return BagMessage(topic, kind, ts_ns, serialize_message(ros_msg))


@pytest.mark.parametrize("t", [0.0, 0.001, 1.5, 12345.000000007])
def test_header_stamp_from_cdr_bytes(t):
    m = msg("/a", pose(t, 0.3), 0)
    expected = int(round(t * 1e9))
    assert header_stamp_ns(m.msgtype, m.data) == expected
    assert header_stamp_ns("std_msgs/msg/Float64", serialize_message(alpha_msg(0.5))) is None


def test_schedule_scales_by_rate_and_skips_the_offset():
    msgs = [msg("/a", pose(0.0, 0.0), ts) for ts in (1_000_000_000, 1_500_000_000, 2_000_000_000, 3_000_000_000)]
    assert [d for d, _ in schedule(msgs, rate=1.0)] == [0.0, 0.5, 1.0, 2.0]
    assert [d for d, _ in schedule(msgs, rate=2.0)] == [0.0, 0.25, 0.5, 1.0]
    due = list(schedule(msgs, rate=1.0, start_offset=0.7))
    assert [m.timestamp_ns for _, m in due] == [2_000_000_000, 3_000_000_000] and due[0][0] == 0.0


def test_samples_group_by_stamp_not_by_arrival_and_drop_resends():
    # sample 1's reference arrives after sample 2's force (different publishers); sample 1 re-sent once
    order = [
        msg("/f", wrench(0.001, 1.0), 10), msg("/p", pose(0.001, 0.1), 11),
        msg("/f", wrench(0.001, 1.0), 12),  # re-sent by a lockstep plant
        msg("/f", wrench(0.002, 2.0), 13), msg("/r", pose(0.001, 0.5), 14),
        msg("/alpha", alpha_msg(0.9), 15), msg("/r", pose(0.002, 0.6), 16),
    ]
    got = samples(order)
    assert [s.stamp_ns for s in got] == [1_000_000, 2_000_000]
    assert [m.topic for m in got[0].messages] == ["/f", "/p", "/r"]
    assert [m.timestamp_ns for m in got[0].messages] == [10, 11, 14]
    assert [m.topic for m in got[1].messages] == ["/f", "/r"]
