"""Who publishes a motor command: the publisher GID of a message, resolved to its node through the graph."""

from __future__ import annotations

import time

from rclpy.node import Node

LOOKUP_PERIOD_S = 0.05
"""An unknown GID triggers at most one graph lookup per this many seconds (a flood of them costs little)."""
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The graph's node name for an endpoint whose node it has not learnt yet (rmw_dds_common: the endpoint
came by DDS discovery, the participant's ``ros_discovery_info`` not yet; across hosts that takes a while)."""


def gid_of(info: dict | None) -> bytes | None:
    """The publisher GID of a received message's ``MessageInfo`` (None if the middleware gives none)."""
    gid = (info or {}).get("publisher_gid")
    return bytes(gid["data"]) if gid else None


class CommandSources:
    """Maps publisher GIDs on one topic to ``/namespace/node`` names, and tells the run's controller apart."""

    def __init__(self, node: Node, topic: str, controller_name: str):
        self.node = node
        self.topic = node.resolve_topic_name(topic)
        self.controller = f"{node.get_namespace().rstrip('/')}/{controller_name}"
        self.names: dict[bytes, str] = {}
        self._looked_up = -1.0

    def refresh(self) -> None:
        for info in self.node.get_publishers_info_by_topic(self.topic):
            if info.node_name == UNKNOWN_NODE:
                continue  # not cached: looked up again, so the name is found once the graph knows it
            ns = info.node_namespace.rstrip("/")
            self.names[bytes(info.endpoint_gid)] = f"{ns}/{info.node_name}"
        self._looked_up = time.monotonic()

    def name(self, gid: bytes | None) -> str | None:
        if gid is None:
            return None
        if gid not in self.names and time.monotonic() - self._looked_up >= LOOKUP_PERIOD_S:
            self.refresh()
        return self.names.get(gid)

    def is_controller(self, gid: bytes | None) -> bool:
        """The publisher is a node named as the run's controller in the plant's namespace."""
        return gid is None or self.name(gid) == self.controller

    def is_known(self, gid: bytes | None) -> bool:
        """The graph has named the publisher's node (a restarted controller's first commands can come before
        its node is known: refused meanwhile, but not yet evidence of a second command source)."""
        return gid is None or self.name(gid) is not None

    def describe(self, gid: bytes | None) -> str:
        return self.name(gid) or "an unknown publisher"

    def publishers(self) -> list[str]:
        """Every node publishing on the topic now (the graph)."""
        self.refresh()
        return sorted(
            f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in self.node.get_publishers_info_by_topic(self.topic)
        )
