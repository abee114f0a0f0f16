"""The few ``rosbags`` internals the bag code needs, in one place, checked against the tested version.

``rosbags`` has no public flush, no public per-connection message counts and no public parser for the
QoS text a bag stores; these functions reach into its writer and storage plugins. A rosbags release
outside :data:`TESTED` is refused at import (with what to do), rather than failing mid-recording or
silently losing the crash safety a flush gives. ``test/test_rosbags_compat.py`` tests each function.
"""

from __future__ import annotations

from importlib.metadata import version

from rosbags.rosbag2 import Writer

TESTED = ("0.11",)
"""``major.minor`` releases of rosbags whose internals these functions were written against."""
INSTALLED = version("rosbags")
if ".".join(INSTALLED.split(".")[:2]) not in TESTED:
    raise ImportError(
        f"rosbags {INSTALLED} is installed but hopper's bag code was tested with rosbags {', '.join(TESTED)}.x "
        "(its internals: flush, counts, custom data, QoS parsing); install the version of requirements.lock"
    )


def flush(writer: Writer, storage: str) -> None:
    """Make everything written so far durable: close the pending MCAP chunk / commit the sqlite3 transaction."""
    plugin = writer.storage
    if plugin is None:
        return
    if storage == "mcap":
        if plugin.chunk.bio.tell():  # type: ignore[attr-defined]
            plugin.close_chunk()  # type: ignore[attr-defined]
        plugin.bio.flush()  # type: ignore[attr-defined]
    else:
        plugin.conn.commit()  # type: ignore[attr-defined]


def message_counts(writer: Writer) -> dict[int, int]:
    """Messages written so far, by connection id."""
    return dict(writer.counts)  # type: ignore[attr-defined]


def custom_data(reader) -> dict[str, str]:
    """The ``custom_data`` of an opened ``rosbags.rosbag2.Reader`` (its metadata is not public)."""
    return dict(reader.storage.metadata.custom or {})  # type: ignore[attr-defined]


def offered_qos_from_mcap(channel_metadata: bytes) -> list:
    """The rosbags ``Qos`` list of an MCAP channel's ``offered_qos_profiles`` metadata."""
    from rosbags.rosbag2.storage_mcap import get_qos

    return get_qos(channel_metadata)


def offered_qos_from_text(text: str) -> list:
    """The rosbags ``Qos`` list of the YAML text sqlite3 bags store in ``topics.offered_qos_profiles``."""
    from rosbags.rosbag2.metadata import parse_qos

    return parse_qos(text)
