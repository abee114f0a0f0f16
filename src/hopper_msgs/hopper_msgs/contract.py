"""The topic contract: names, types, QoS and frames every node (and a hardware driver) must meet.

Names are relative, so they resolve under the node namespace (default ``/hopper``; ``__ns`` remaps
work). ``/clock`` is absolute, as ROS 2 expects it.

QoS (the reasons are part of the contract):

* Writers of every per-sample topic (:data:`SENSOR_QOS`, :data:`COMMAND_QOS`, :data:`CLOCK_QOS`):
  RELIABLE, KEEP_LAST :data:`WRITER_DEPTH` (10000: 10 s at the paper's 1 kHz), VOLATILE. A lockstep
  plant waits for the command of every sample, and recorders must get every sample. A RELIABLE writer
  repairs a sample only while it is in its history, and a KEEP_LAST writer drops its oldest sample
  when the history is full *whether or not every reader has acknowledged it*. A reader whose process
  is starved of CPU for a moment (a loaded machine; SIGSTOP in ``test/test_recorder_starved.py``)
  takes and acknowledges nothing meanwhile, the transport drops what does not fit, and the samples
  must be repaired from the writer's history afterwards, at the writer's next heartbeat (every 20 ms
  with the timings the nodes use, ``hopper_msgs.ros.delivery``; 3 s by Fast DDS's default, and the
  reader's later samples wait for the repair in order). With the former depth 100 a recorder stopped for
  1.5 s lost 446 of 2000 samples per topic in lockstep (the plant paces on the controller, not on
  the recorder) and 251 at 250 Hz in realtime; under load the suite lost samples to the recorder and
  to its test client that way. 10000 covers a stall of several seconds at 1 kHz and far more in
  lockstep (100-400 samples per wall second here). KEEP_LAST, not KEEP_ALL: a writer never blocks,
  so neither a realtime loop nor a lockstep run waits for a slow or dead subscriber; whatever a reader
  still loses the recorder reports as gaps. Memory: a VOLATILE writer keeps only what some reader has
  not acknowledged (the simulated plant at 1 kHz: 82 MB resident instead of 76 MB; 121 MB after a
  recorder had been stopped for 10 s, about the bound). Before a node's writers go (the end of a run,
  Ctrl-C) it waits, bounded, for its readers' acknowledgments (``hopper_msgs.ros.delivery``). A
  BEST_EFFORT subscriber (e.g. a visualiser with the sensor-data profile) still matches.
* Motor command and alpha (:data:`COMMAND_QOS`): a lost command would stall lockstep. VOLATILE: a
  late-joining plant must never act on a stale command.
* ``/clock`` (:data:`CLOCK_QOS`): in lockstep the reference publishes one sample per /clock, so none
  may be lost; rclpy's sim-time subscriptions (any reliability) match it.
* Realtime subscribers (:data:`LATEST_QOS`, a subscriber-side choice): BEST_EFFORT, KEEP_LAST 5.
  A realtime node acts on the newest inputs only. A RELIABLE reader delivers in order, so one sample
  the transport dropped (the node was starved) holds back every later one until the writer repairs
  it: with the deep writer histories above the loop took 0.8 s to get control back after the
  controller had been stopped 0.5 s at 250 Hz (0.02 s with the former depth 100, which repaired or
  gave up lost samples sooner); a BEST_EFFORT reader skips a lost sample and has the newest at once
  (0.01 s).
  A BEST_EFFORT reader matches the RELIABLE writers. With a deep reader a node that fell behind once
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


WRITER_DEPTH = 10_000
"""History of every per-sample writer: 10 s at the paper's 1 kHz (see the QoS notes above)."""
SENSOR_QOS = QosSpec(WRITER_DEPTH)
COMMAND_QOS = QosSpec(WRITER_DEPTH)
CLOCK_QOS = QosSpec(WRITER_DEPTH)
LATEST_QOS = QosSpec(5, reliability="best_effort")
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
