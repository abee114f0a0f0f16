"""Writing a rosbag2 bag (MCAP or sqlite3) that survives a crash up to its last flush.

The ``rosbags`` writer keeps an MCAP chunk (up to 1 MiB) in memory and an sqlite3 transaction
open until :meth:`close`; :meth:`BagWriter.flush` closes the pending chunk / commits, so after a
SIGKILL everything written before the last flush is on disk (``hopper bag repair`` rebuilds the
index and ``metadata.yaml``). A provisional ``metadata.yaml`` (no messages, but the
``custom_data``) is written on open, so the run's parameters survive a crash too.
"""

from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path
from typing import TextIO

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from hopper_msgs.contract import QosSpec

from . import rosbags_compat

PARAMS_KEY = "hopper.params"
"""custom_data key: JSON of the run's ``RunConfig.as_dict()``."""
TYPESTORE = get_typestore(Stores.ROS2_KILTED)
"""Message definitions and RIHS01 hashes written into the bag (the distro of the installed rclpy)."""
VERSION = 9
PLUGINS = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


DEFAULT_QOS = QosSpec(10)


def offered_qos(spec: QosSpec) -> Qos:
    """The rosbag2 ``offered_qos_profiles`` entry of a contract QoS."""
    zero = QosTime(sec=0, nsec=0)
    return Qos(
        history=QosHistory[spec.history.upper()],
        depth=spec.depth,
        reliability=QosReliability[spec.reliability.upper()],
        durability=QosDurability[spec.durability.upper()],
        deadline=zero,
        lifespan=zero,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=zero,
        avoid_ros_namespace_conventions=False,
    )


LOCK_FILE = ".hopper-recording.lock"
"""Held (``flock``) by the process writing the bag, so ``hopper bag repair`` never touches a live bag."""


def lock_bag(path: Path) -> TextIO:
    """Create and lock ``path/LOCK_FILE`` for this process (released when it closes or dies)."""
    fh = (path / LOCK_FILE).open("w")
    fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    fh.write(f"{os.getpid()}\n")
    fh.flush()
    return fh


def bag_in_use(path: Path) -> str | None:
    """The PID of a live process writing the bag at ``path`` (from its lock), or None."""
    lock = path / LOCK_FILE
    if not lock.exists():
        return None
    with lock.open() as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return fh.read().strip() or "unknown"
        fcntl.flock(fh, fcntl.LOCK_UN)
    return None


class BagWriter:
    """A rosbag2 bag being written; ``write`` takes CDR bytes as a ROS subscription delivers them."""

    def __init__(self, path: str | Path, storage: str = "mcap", custom_data: dict[str, str] | None = None):
        self.path = Path(path)
        self.storage = storage
        self._writer = Writer(self.path, version=VERSION, storage_plugin=PLUGINS[storage])
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        self._lock = lock_bag(self.path)
        self._connections: dict[str, object] = {}
        self.written = 0
        self.flushed = 0
        self.last_flush = time.monotonic()
        write_provisional_metadata(self.path, storage, custom_data or {})

    def add_topic(self, name: str, msgtype: str, qos: QosSpec = DEFAULT_QOS, rihs01: str | None = None) -> None:
        """Register a topic (its message definition comes from :data:`TYPESTORE`)."""
        msgdef, _ = TYPESTORE.generate_msgdef(msgtype, ros_version=2)
        self._connections[name] = self._writer.add_connection(
            name,
            msgtype,
            msgdef=msgdef,
            rihs01=rihs01 or TYPESTORE.hash_rihs01(msgtype),
            offered_qos_profiles=[offered_qos(qos)],
        )

    def set_custom_data(self, key: str, value: str) -> None:
        """A ``custom_data`` entry of the final ``metadata.yaml`` (set before :meth:`close`)."""
        self._writer.set_custom_data(key, value)

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self._writer.write(self._connections[topic], timestamp_ns, data)  # type: ignore[arg-type]
        self.written += 1

    def flush(self) -> None:
        """Make everything written so far crash-safe (closes the MCAP chunk / commits sqlite3)."""
        rosbags_compat.flush(self._writer, self.storage)
        self.flushed = self.written
        self.last_flush = time.monotonic()

    def close(self) -> None:
        """Close the storage and write the final ``metadata.yaml``."""
        if self._writer.storage is not None:
            self._writer.close()
            self.flushed = self.written
        if not self._lock.closed:
            (self.path / LOCK_FILE).unlink(missing_ok=True)
            self._lock.close()

    def counts(self) -> dict[str, int]:
        written = rosbags_compat.message_counts(self._writer)
        return {name: written.get(c.id, 0) for name, c in self._connections.items()}  # type: ignore[attr-defined]


def write_provisional_metadata(path: Path, storage: str, custom_data: dict[str, str]) -> None:
    """A ``metadata.yaml`` naming the storage file and carrying ``custom_data``, before any message."""
    fname = f"{path.name}.{'mcap' if storage == 'mcap' else 'db3'}"
    doc = {
        "rosbag2_bagfile_information": {
            "version": VERSION,
            "storage_identifier": storage,
            "relative_file_paths": [fname],
            "duration": {"nanoseconds": 0},
            "starting_time": {"nanoseconds_since_epoch": 0},
            "message_count": 0,
            "topics_with_message_count": [],
            "compression_format": "",
            "compression_mode": "",
            "files": [],
            "custom_data": dict(custom_data) or None,
            "ros_distro": "rosbags",
        }
    }
    (path / "metadata.yaml").write_text(yaml.safe_dump(doc, default_flow_style=False, sort_keys=False))
