"""Refuse to run beside another run: a second plant, controller or reference on this run's topics.

Two runs on one ROS_DOMAIN_ID and namespace see each other's topics and mix their data. Every
control-loop node publishes its parameters latched on its role's topic (``contract.PARAMETER_TOPICS``)
with ``node.run_id`` and a random instance id (:func:`hopper_msgs.ros.params.publish_parameters`). A
:class:`RunGuard` listens to all of them and calls ``on_conflict`` with one line when

* its own role's topic carries another instance: a second live plant (controller, reference) on
  these topics. Latched messages reach a new subscriber only from live publishers, so a node restarted
  after a crash is not mistaken for a second one (the graph, by contrast, keeps a killed node's
  endpoints until their lease expires);
* any role's topic carries another ``node.run_id`` (both set): a node of another run.
"""

from __future__ import annotations

import json
import uuid
from collections.abc import Callable, Iterable, Mapping

from rclpy.node import Node
from std_msgs.msg import String

from .. import contract as c
from ..params import ParamGroup
from . import qos
from .runtime import EXIT_FAILED, NodeFinished, finish

INSTANCE_KEY = "_instance"
"""Key of the random instance id in a parameters message (not a parameter)."""
HOW_TO_SEPARATE = (
    "two runs share this ROS_DOMAIN_ID and namespace: give each run its own ROS_DOMAIN_ID, or its own "
    "namespace (--ros-args -r __ns:=/hopper2)"
)


class RunGuard:
    def __init__(
        self,
        node: Node,
        own_topic: str | None,
        run_id: str,
        instance: str,
        topics: Iterable[str],
        on_conflict: Callable[[str], None],
    ):
        self.node = node
        self.own_topic = own_topic
        self.run_id = run_id
        self.instance = instance
        self.on_conflict = on_conflict
        self.found: str | None = None
        self._subs = [node.create_subscription(String, t, self._callback(t), qos.LATCHED) for t in topics]

    def _report(self, what: str) -> None:
        if self.found is None:
            self.found = what
            self.on_conflict(f"{what}: {HOW_TO_SEPARATE}")

    def check(self, topic: str, doc: dict) -> None:
        """One parameters message of ``topic``."""
        theirs = doc.get("node.run_id", "")
        name = self.node.resolve_topic_name(topic)
        if topic == self.own_topic and doc.get(INSTANCE_KEY) not in (None, self.instance):
            self._report(f"another node publishes {name} (run '{theirs}')")
        elif self.run_id and theirs and theirs != self.run_id:
            self._report(f"{name} comes from run '{theirs}', this is run '{self.run_id}'")

    def _callback(self, topic: str) -> Callable[[String], None]:
        def on_parameters(msg: String) -> None:
            try:
                doc = json.loads(msg.data)
            except ValueError:
                return
            if isinstance(doc, dict):
                self.check(topic, doc)

        return on_parameters


def publish_parameters(
    node: Node, topic: str, groups: Mapping[str, ParamGroup], instance: str
) -> Callable[..., None]:
    """Publish ``groups`` as JSON on the latched ``topic`` (one of ``contract.PARAMETER_TOPICS``) now, with
    the node's random ``instance`` id (:mod:`hopper_msgs.ros.peers`); returns a function that publishes
    the changed groups again (for :func:`watch_groups`)."""
    current = {k: v for group in groups.values() for k, v in group.as_dict().items()}
    current[INSTANCE_KEY] = instance
    pub = node.create_publisher(String, topic, qos.LATCHED)

    def publish(changed: Mapping[str, ParamGroup] | None = None) -> None:
        for group in (changed or {}).values():
            current.update(group.as_dict())
        pub.publish(String(data=json.dumps(current, sort_keys=True)))

    publish()
    return publish


def join_run(node: Node, role_topic: str, groups: Mapping[str, ParamGroup]) -> Callable[..., None]:
    """What every control-loop node does at start: publish its parameters on ``role_topic`` (one of
    ``contract.PARAMETER_TOPICS``) and guard the run; a conflict ends the node with exit code 1 and
    one error line. Returns the function that publishes changed groups again."""
    instance = uuid.uuid4().hex[:12]
    publish = publish_parameters(node, role_topic, groups, instance)
    node_params = groups.get("node")
    run_id = getattr(node_params, "run_id", "")

    def conflict(line: str) -> None:
        if NodeFinished.raised is not None:
            return  # already ending
        node.get_logger().error(line)
        finish(EXIT_FAILED, line)

    node._hopper_run_guard = RunGuard(node, role_topic, run_id, instance, c.PARAMETER_TOPICS, conflict)  # type: ignore[attr-defined]
    return publish


def readers_matched(node: Node, publishers, least: int = 0) -> bool:
    """Each of ``publishers`` has matched every subscriber the graph shows on its topic, and at least ``least``."""
    return all(
        pub.get_subscription_count() >= max(least, len(node.get_subscriptions_info_by_topic(pub.topic_name)))
        for pub in publishers
    )
