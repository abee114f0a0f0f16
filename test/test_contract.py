"""The topic contract (names, types, QoS, README table), conversions and ROS parameters from ParamGroups."""

from __future__ import annotations

import importlib
import math
import re

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy
from ros_helpers import REPO, ros_context_fixture, ros_domain_fixture  # noqa: F401 (fixtures)

from hopper_controller.params import AlphaParams, ControllerParams
from hopper_msgs import contract as c
from hopper_msgs.params import NodeParams, ParamError, iter_specs
from hopper_msgs.ros.conversions import (
    from_stamp,
    reference_from_messages,
    reference_messages,
    stamp_ns,
    state_from_messages,
    state_messages,
    to_stamp,
)
from hopper_msgs.ros.params import declare_groups, read_groups, watch_groups
from hopper_msgs.ros.qos import profile
from hopper_msgs.types import RobotState, ToeReference
from hopper_sim.physics.params import RobotParams


def message_class(type_name: str):
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def test_every_topic_names_an_importable_standard_message_and_resolves_under_the_namespace():
    for topic in c.TOPICS:
        cls = message_class(topic.type)
        assert cls.__module__.startswith(topic.type.split("/")[0])
        assert topic.name.startswith("/") == (topic.name == c.CLOCK)  # relative, so __ns remaps work
    assert set(c.STATE_TOPICS) | set(c.REFERENCE_TOPICS) <= {t.name for t in c.TOPICS if t.core}
    for name in (*c.STATE_TOPICS, *c.REFERENCE_TOPICS, c.MOTOR_COMMAND, c.CLOCK):
        assert profile(c.TOPIC_BY_NAME[name].qos).reliability == ReliabilityPolicy.RELIABLE  # lockstep loses nothing


def test_readme_table_matches_the_contract():
    text = (REPO / "src" / "hopper_msgs" / "README.md").read_text()
    rows = re.findall(r"^\| `([^`]+)` \| (\S+) \| ([^|]+) \| (\w+) \|", text, flags=re.M)
    table = {name: (kind, qos.strip(), role) for name, kind, qos, role in rows}
    assert set(table) == {t.name for t in c.TOPICS}
    for t in c.TOPICS:
        kind, qos, role = table[t.name]
        assert kind == t.type and role == ("core" if t.core else "diagnostic")
        assert qos.split()[0] == t.qos.reliability.upper() and qos.split()[-1] == t.qos.durability.upper()
        assert f"KEEP_LAST {t.qos.depth}" in qos


def test_stamps_of_control_samples_are_exact_nanoseconds():
    period = 1e-3
    for k in (0, 1, 3, 999, 1000, 123_457, 10_000_000):
        stamp = to_stamp(k * period)
        assert stamp_ns(stamp) == k * 1_000_000
        assert from_stamp(stamp) == pytest.approx(k * period, abs=1e-12)


def test_state_and_reference_round_trip_through_the_messages_with_one_stamp():
    s = RobotState(t=1.234, z_b=0.71, v_b=-0.3, z_t=0.2, v_t=-2.5, f_contact=61.5)
    msgs = state_messages(s)
    assert len({stamp_ns(m.header.stamp) for m in msgs}) == 1
    assert all(m.header.frame_id == c.FRAME_ID for m in msgs)
    back = state_from_messages(*msgs)
    assert back == RobotState(from_stamp(msgs[0].header.stamp), s.z_b, s.v_b, s.z_t, s.v_t, s.f_contact)
    r = ToeReference(0.25, 0.4, 1.1)
    assert reference_from_messages(*reference_messages(r)) == ToeReference(from_stamp(to_stamp(0.25)), 0.4, 1.1)


GROUPS = (AlphaParams, ControllerParams, RobotParams, NodeParams)


def make_node(context, overrides=()):
    return Node("params_probe", context=context, parameter_overrides=[Parameter(n, value=v) for n, v in overrides])


def test_descriptors_carry_description_range_and_read_only_from_the_param_specs(ros_context):
    node = make_node(ros_context)
    try:
        declare_groups(node, GROUPS, runtime=["alpha", "controller"])
        for cls in GROUPS:
            for name, _, spec in iter_specs(cls):
                desc = node.describe_parameter(name)
                assert desc.description.startswith(spec.description)
                assert desc.read_only == (not (spec.dynamic and cls.PREFIX in ("alpha", "controller")))
                if desc.type == ParameterType.PARAMETER_DOUBLE and spec.min is not None:
                    assert desc.floating_point_range[0].from_value == spec.min
                if desc.type == ParameterType.PARAMETER_DOUBLE and spec.max is not None:
                    assert desc.floating_point_range[0].to_value == spec.max
                if spec.choices:
                    assert all(choice in desc.description for choice in spec.choices)
        assert node.describe_parameter("alpha.k_ini").floating_point_range[0].to_value == 1.0
        assert node.describe_parameter("node.min_subscribers").integer_range[0].from_value == 0
        assert read_groups(node, GROUPS) == {cls.PREFIX: cls() for cls in GROUPS}
    finally:
        node.destroy_node()


def test_start_values_are_validated_with_the_offline_messages_and_ints_widen(ros_context):
    node = make_node(ros_context, [("alpha.f_lim", 75), ("robot.m_b", 2)])
    try:
        declare_groups(node, GROUPS)
        values = read_groups(node, GROUPS)
        assert values["alpha"].f_lim == 75.0 and values["robot"].m_b == 2.0
        assert node.get_parameter("alpha.f_lim").type_ == Parameter.Type.DOUBLE
    finally:
        node.destroy_node()
    node = make_node(ros_context, [("robot.k_g", -1.0)])
    try:
        with pytest.raises(ParamError, match=r"parameter 'robot.k_g': must be > 0"):
            declare_groups(node, GROUPS)
    finally:
        node.destroy_node()


def test_run_time_changes_are_validated_refused_with_a_reason_and_reported(ros_context):
    node = make_node(ros_context)
    changes = []
    try:
        declare_groups(node, GROUPS, runtime=["alpha", "controller"])
        watch_groups(node, [AlphaParams, ControllerParams], changes.append)
        ok = node.set_parameters([Parameter("alpha.f_lim", value=90.0)])[0]
        assert ok.successful and changes[-1] == {"alpha": AlphaParams(f_lim=90.0)}
        bad = node.set_parameters([Parameter("alpha.f_lim", value=-1.0)])[0]
        assert not bad.successful and "alpha.f_lim" in bad.reason
        bad = node.set_parameters([Parameter("alpha.integrator", value="sometimes")])[0]
        assert not bad.successful and "alpha.integrator" in bad.reason
        for name, value in (("controller.mode", "alpha_fixed"), ("robot.m_b", 3.0)):  # not run-time parameters
            assert not node.set_parameters([Parameter(name, value=value)])[0].successful
        assert node.get_parameter("alpha.f_lim").value == 90.0 and len(changes) == 1
        assert read_groups(node, [AlphaParams])["alpha"] == AlphaParams(f_lim=90.0)
        nan = node.set_parameters([Parameter("controller.alpha_fixed", value=math.nan)])[0]
        assert not nan.successful
    finally:
        node.destroy_node()


def test_an_integer_for_a_float_parameter_is_accepted_at_run_time_as_the_service_sets_it(ros_context):
    """``ros2 param set /hopper/impedance_controller alpha.f_lim 50``: the parameter service passes an
    INTEGER parameter to set_parameters_atomically; it is widened to 50.0 (rclpy alone refuses it)."""
    node = make_node(ros_context)
    changes = []
    try:
        declare_groups(node, GROUPS, runtime=["alpha"])
        plain = node.set_parameters_atomically([Parameter("alpha.f_lim", Parameter.Type.INTEGER, 50)])
        assert not plain.successful and "Wrong parameter type" in plain.reason  # without watch_groups
        watch_groups(node, [AlphaParams], changes.append)
        ok = node.set_parameters_atomically([Parameter("alpha.f_lim", Parameter.Type.INTEGER, 50)])
        assert ok.successful, ok.reason
        value = node.get_parameter("alpha.f_lim")
        assert value.type_ == Parameter.Type.DOUBLE and value.value == 50.0
        assert changes[-1] == {"alpha": AlphaParams(f_lim=50.0)}
        bad = node.set_parameters_atomically([Parameter("alpha.f_lim", Parameter.Type.INTEGER, -5)])
        assert not bad.successful and "alpha.f_lim out of range" in bad.reason  # the descriptor's range
        counts = node.set_parameters_atomically([Parameter("alpha.integrator", Parameter.Type.INTEGER, 3)])
        assert not counts.successful  # an integer for a string parameter is still refused
    finally:
        node.destroy_node()


def test_per_sample_writers_ride_out_a_starved_reader_and_never_block():
    """Issue 9: with KEEP_LAST 100 a recorder starved of CPU for a moment lost samples the writers had already
    dropped (test_recorder_starved); KEEP_ALL would make a slow subscriber block the loop. Realtime readers
    take the newest sample and must not wait for the repair of an older one."""
    per_sample = (*c.STATE_TOPICS, *c.REFERENCE_TOPICS, c.MOTOR_COMMAND, c.ALPHA, c.CLOCK, c.APPLIED_FORCE)
    for name in per_sample:
        spec = c.TOPIC_BY_NAME[name].qos
        assert (spec.reliability, spec.durability, spec.history) == ("reliable", "volatile", "keep_last"), name
        assert spec.depth >= 5 * 1000, f"{name}: {spec.depth} samples are less than 5 s at 1 kHz"
    assert c.LATEST_QOS.reliability == "best_effort" and c.LATEST_QOS.history == "keep_last"
    assert profile(c.LATEST_QOS).reliability == ReliabilityPolicy.BEST_EFFORT


def test_nodes_start_with_prompt_repair_timings_unless_a_profile_is_named():
    """A starved reader's repairs come at the writer's next heartbeat: 20 ms in the nodes' profile, not Fast
    DDS's 3 s (hopper_msgs.ros.delivery); a profile of the user's own, or another RMW, is left alone."""
    import xml.etree.ElementTree as ET

    from hopper_msgs.ros.delivery import PROFILE, PROFILE_ENV, use_prompt_repairs

    env: dict[str, str] = {}
    assert use_prompt_repairs(env) and env == {PROFILE_ENV: str(PROFILE)}
    own = {PROFILE_ENV: "/home/me/my_profile.xml"}
    assert not use_prompt_repairs(own) and own == {PROFILE_ENV: "/home/me/my_profile.xml"}
    other = {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}
    assert not use_prompt_repairs(other) and PROFILE_ENV not in other
    ns = {"dds": "http://www.eprosima.com"}
    period = ET.parse(PROFILE).getroot().find(".//dds:data_writer/dds:times/dds:heartbeat_period", ns)
    assert (int(period.find("dds:sec", ns).text), int(period.find("dds:nanosec", ns).text)) == (0, 20_000_000)
