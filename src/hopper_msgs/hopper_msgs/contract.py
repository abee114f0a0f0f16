"""The topic contract: names, types, QoS and frames every node (and a hardware driver) must meet.

Names are relative, so they resolve under the node namespace (default ``/hopper``; ``__ns`` remaps
work). ``/clock`` is absolute, as ROS 2 expects it.

QoS (the reasons are part of the contract):

* State, force and reference (:data:`SENSOR_QOS`): RELIABLE, KEEP_LAST 100, VOLATILE. A lockstep
  plant waits for the command of every sample, so no sample may be lost; and the recorder must see
  every 1 kHz sample. Depth 100 rides out 100 ms of a slow subscriber. A BEST_EFFORT subscriber
  (e.g. a visualiser with the sensor-data profile) still matches a RELIABLE publisher.
* Motor command and alpha (:data:`COMMAND_QOS`): RELIABLE, KEEP_LAST 100, VOLATILE. A lost command
  would stall lockstep; in realtime mode the plant only uses the newest, the depth is for recorders
  (with 10, a recorder busy for 10 ms lost commands: KEEP_LAST lets the writer overwrite unacked ones).
  VOLATILE: a late-joining plant must never act on a stale command.
* ``/clock`` (:data:`CLOCK_QOS`): RELIABLE, KEEP_LAST 100: in lockstep the reference publishes one
  sample per /clock, so none may be lost; rclpy's sim-time subscriptions (any reliability) match it.
* Realtime subscribers (:data:`LATEST_QOS`, a subscriber-side choice): RELIABLE, KEEP_LAST 5.
  A realtime node acts on the newest inputs only; with a deep reader a node that fell behind once
  works through a backlog of stale samples and never catches up (its commands then trip the
  watchdog). 5, not 1: the five state topics of one sample must all arrive to be paired by stamp.
* Diagnostics of the plant node (not part of what a hardware driver must meet): the applied motor
  force with :data:`SENSOR_QOS` (one per period, for recorders and tests), the count of refused
  commands with :data:`LATCHED_QOS` (TRANSIENT_LOCAL depth 1: a late subscriber gets the current count).
"""

from __future__ import annotations

from dataclasses import dataclass

NAMESPACE = "/hopper"
FRAME_ID = "ground"
"""Frame {A} of the paper: at the ground, z up."""

BODY_POSE = "body/pose"
BODY_TWIST = "body/twist"
TOE_POSE = "toe/pose"
TOE_TWIST = "toe/twist"
TOE_FORCE = "toe/force"
MOTOR_COMMAND = "motor/force_command"
REFERENCE_POSE = "reference/toe_pose"
REFERENCE_TWIST = "reference/toe_twist"
ALPHA = "controller/alpha"
CLOCK = "/clock"
APPLIED_FORCE = "plant/applied_force"
REFUSED_COMMANDS = "plant/refused_commands"
PLANT_PARAMETERS = "plant/parameters"
CONTROLLER_PARAMETERS = "controller/parameters"
REFERENCE_PARAMETERS = "reference/parameters"
PARAMETER_TOPICS = (REFERENCE_PARAMETERS, CONTROLLER_PARAMETERS, PLANT_PARAMETERS)
"""Each control-loop node's parameter values (JSON ``{"group.field": value}``), latched, so a recorder
started at any time stores what the run's nodes actually ran with; later entries take precedence."""


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as data (ROS-free): :mod:`hopper_msgs.ros.qos` makes the rclpy profile of it, the bag
    writer its rosbag2 ``offered_qos_profiles`` entry."""

    depth: int
    reliability: str = "reliable"
    """``reliable`` or ``best_effort``."""
    durability: str = "volatile"
    """``volatile`` or ``transient_local``."""
    history: str = "keep_last"


SENSOR_QOS = QosSpec(100)
COMMAND_QOS = QosSpec(100)
CLOCK_QOS = QosSpec(100)
LATEST_QOS = QosSpec(5)
LATCHED_QOS = QosSpec(1, durability="transient_local")


@dataclass(frozen=True)
class Topic:
    """One row of the contract table."""

    name: str
    type: str
    """ROS 2 type name, as rosbag2 metadata spells it."""
    qos: QosSpec
    meaning: str
    core: bool = True
    """False for diagnostics of the simulated plant node, which a hardware driver need not publish."""


TOPICS: tuple[Topic, ...] = (
    Topic(BODY_POSE, "geometry_msgs/msg/PoseStamped", SENSOR_QOS, "position.z: body height in frame ground (m)"),
    Topic(BODY_TWIST, "geometry_msgs/msg/TwistStamped", SENSOR_QOS, "linear.z: body vertical velocity (m/s)"),
    Topic(TOE_POSE, "geometry_msgs/msg/PoseStamped", SENSOR_QOS, "position.z: toe height in frame ground (m)"),
    Topic(TOE_TWIST, "geometry_msgs/msg/TwistStamped", SENSOR_QOS, "linear.z: toe vertical velocity (m/s)"),
    Topic(
        TOE_FORCE,
        "geometry_msgs/msg/WrenchStamped",
        SENSOR_QOS,
        "force.z: ground reaction on the toe (N, + up), the force sensor",
    ),
    Topic(
        MOTOR_COMMAND,
        "geometry_msgs/msg/WrenchStamped",
        COMMAND_QOS,
        "force.z: motor force on the toe (N, + up); the body gets minus",
    ),
    Topic(REFERENCE_POSE, "geometry_msgs/msg/PoseStamped", SENSOR_QOS, "position.z: toe reference, Eq. 26 (m)"),
    Topic(REFERENCE_TWIST, "geometry_msgs/msg/TwistStamped", SENSOR_QOS, "linear.z: toe velocity command, Eq. 27"),
    Topic(ALPHA, "std_msgs/msg/Float64", COMMAND_QOS, "body-compensation gain alpha (Eq. 25)"),
    Topic(CLOCK, "rosgraph_msgs/msg/Clock", CLOCK_QOS, "simulated time (plant, simulated-time modes)"),
    Topic(
        APPLIED_FORCE,
        "geometry_msgs/msg/WrenchStamped",
        SENSOR_QOS,
        "diagnostic: force.z = motor force the plant held over [stamp, stamp + T) after watchdog and clamp (N)",
        core=False,
    ),
    Topic(
        REFUSED_COMMANDS,
        "std_msgs/msg/UInt64",
        LATCHED_QOS,
        "diagnostic: number of motor commands refused (any reason: nan, foreign, future, stale, ...)",
        core=False,
    ),
    *(
        Topic(name, "std_msgs/msg/String", LATCHED_QOS, "data: JSON of the node's parameters (group.field: value)",
              core=False)
        for name in PARAMETER_TOPICS
    ),
)
TOPIC_BY_NAME = {t.name: t for t in TOPICS}

STATE_TOPICS = (BODY_POSE, BODY_TWIST, TOE_POSE, TOE_TWIST, TOE_FORCE)
"""What a robot interface (simulated or hardware) publishes every sample, all with one stamp."""
REFERENCE_TOPICS = (REFERENCE_POSE, REFERENCE_TWIST)
