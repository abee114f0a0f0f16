"""Conversions between the contract's standard messages and the core's dataclasses."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from std_msgs.msg import Float64, Header

from ..contract import FRAME_ID
from ..types import RobotState, ToeReference


def to_stamp(t: float) -> Time:
    """Seconds to a stamp, rounded to the nanosecond (t >= 0)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def from_stamp(stamp: Time) -> float:
    return stamp_ns(stamp) * 1e-9


def header(t: float) -> Header:
    return Header(stamp=to_stamp(t), frame_id=FRAME_ID)


def pose(t: float, z: float) -> PoseStamped:
    msg = PoseStamped(header=header(t))
    msg.pose.position.z = float(z)
    msg.pose.orientation.w = 1.0
    return msg


def twist(t: float, v: float) -> TwistStamped:
    msg = TwistStamped(header=header(t))
    msg.twist.linear.z = float(v)
    return msg


def wrench(t: float, f: float) -> WrenchStamped:
    msg = WrenchStamped(header=header(t))
    msg.wrench.force.z = float(f)
    return msg


def alpha_msg(alpha: float) -> Float64:
    return Float64(data=float(alpha))


def state_messages(s: RobotState) -> tuple[PoseStamped, TwistStamped, PoseStamped, TwistStamped, WrenchStamped]:
    """Messages for :data:`~hopper_msgs.contract.STATE_TOPICS`, in that order, with one stamp."""
    return pose(s.t, s.z_b), twist(s.t, s.v_b), pose(s.t, s.z_t), twist(s.t, s.v_t), wrench(s.t, s.f_contact)


def state_from_messages(
    body_pose: PoseStamped,
    body_twist: TwistStamped,
    toe_pose: PoseStamped,
    toe_twist: TwistStamped,
    toe_force: WrenchStamped,
) -> RobotState:
    """The inverse of :func:`state_messages` (time from the toe force stamp)."""
    return RobotState(
        t=from_stamp(toe_force.header.stamp),
        z_b=body_pose.pose.position.z,
        v_b=body_twist.twist.linear.z,
        z_t=toe_pose.pose.position.z,
        v_t=toe_twist.twist.linear.z,
        f_contact=toe_force.wrench.force.z,
    )


def reference_messages(r: ToeReference) -> tuple[PoseStamped, TwistStamped]:
    return pose(r.t, r.z), twist(r.t, r.v)


def reference_from_messages(p: PoseStamped, tw: TwistStamped) -> ToeReference:
    return ToeReference(from_stamp(p.header.stamp), p.pose.position.z, tw.twist.linear.z)
