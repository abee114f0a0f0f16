"""``CommandSources`` (who publishes a motor command) against a stand-in graph: no DDS needed."""

from __future__ import annotations

from types import SimpleNamespace

from hopper_sim.nodes import command_sources
from hopper_sim.nodes.command_sources import UNKNOWN_NODE, CommandSources


class FakeGraph:
    """The three node methods :class:`CommandSources` uses; ``endpoints`` is what the graph knows now."""

    def __init__(self) -> None:
        self.endpoints: list[SimpleNamespace] = []

    def resolve_topic_name(self, topic: str) -> str:
        return f"/hopper/{topic}"

    def get_namespace(self) -> str:
        return "/hopper"

    def get_publishers_info_by_topic(self, topic: str) -> list[SimpleNamespace]:
        return list(self.endpoints)


def endpoint(gid: bytes, name: str, ns: str = "/hopper") -> SimpleNamespace:
    return SimpleNamespace(endpoint_gid=list(gid), node_name=name, node_namespace=ns)


def test_a_publisher_whose_node_the_graph_learns_late_is_named_once_it_is_known(monkeypatch):
    """Across hosts the endpoint is discovered before its node's name (ros_discovery_info): the first
    lookup sees _NODE_NAME_UNKNOWN_. That must not stick: the controller would be refused for good."""
    monkeypatch.setattr(command_sources, "LOOKUP_PERIOD_S", 0.0)
    graph = FakeGraph()
    sources = CommandSources(graph, "motor/force_command", "impedance_controller")  # type: ignore[arg-type]
    gid = b"\x01" * 16
    graph.endpoints = [endpoint(gid, UNKNOWN_NODE, "_NODE_NAMESPACE_UNKNOWN_")]
    assert not sources.is_controller(gid)  # unknown: refused meanwhile
    assert not sources.is_known(gid)  # and not taken for another node (a lockstep plant would end the run)
    assert sources.describe(gid) == "an unknown publisher"
    graph.endpoints = [endpoint(gid, "impedance_controller")]
    assert sources.is_controller(gid) and sources.is_known(gid)
    assert sources.describe(gid) == "/hopper/impedance_controller"


def test_another_node_is_not_the_controller():
    graph = FakeGraph()
    sources = CommandSources(graph, "motor/force_command", "impedance_controller")  # type: ignore[arg-type]
    graph.endpoints = [endpoint(b"\x02" * 16, "intruder")]
    assert not sources.is_controller(b"\x02" * 16) and sources.is_known(b"\x02" * 16)
    assert sources.describe(b"\x02" * 16) == "/hopper/intruder"
    assert sources.is_controller(None)  # no GID from the middleware: the gate's other checks still apply
