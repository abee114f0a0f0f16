"""Reading a bag back: raw messages (for the player) and the contract signals as numpy arrays.

Samples are matched by ``header.stamp`` (all messages of one sample carry the same stamp); the
unstamped ``controller/alpha`` is matched to the motor commands by order (the controller publishes
one alpha with each command).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError

from . import rosbags_compat
from .errors import BagError
from .writer import PARAMS_KEY, TYPESTORE

STAMPED = {
    "body/pose": ("z_b", lambda m: m.pose.position.z),
    "body/twist": ("v_b", lambda m: m.twist.linear.z),
    "toe/pose": ("z_t", lambda m: m.pose.position.z),
    "toe/twist": ("v_t", lambda m: m.twist.linear.z),
    "toe/force": ("f_contact", lambda m: m.wrench.force.z),
    "reference/toe_pose": ("z_ref", lambda m: m.pose.position.z),
    "reference/toe_twist": ("v_ref", lambda m: m.twist.linear.z),
    "motor/force_command": ("f_motor", lambda m: m.wrench.force.z),
    "plant/applied_force": ("f_applied", lambda m: m.wrench.force.z),
}
"""Contract topic (relative name) -> (signal, value of a decoded message)."""
ALPHA = "controller/alpha"
NEEDED = ("body/pose", "body/twist", "toe/pose", "toe/twist", "toe/force", "reference/toe_pose", ALPHA)
"""What the metrics need (the Fig. 9 / Fig. 10 signals)."""


@dataclass
class BagMessage:
    topic: str
    msgtype: str
    timestamp_ns: int
    data: bytes


@dataclass
class BagRun:
    """The contract signals of a recorded run, one array entry per sample, and its parameters."""

    signals: dict[str, np.ndarray]
    params: dict[str, Any]
    """Flat ``group.field`` values from the bag's custom_data (empty if it has none)."""
    counts: dict[str, int]
    notes: tuple[str, ...] = ()
    """What the reader had to assume (for the analysis to warn about)."""


def open_reader(path: str | Path) -> Reader:
    """An opened rosbags reader, or a one-line :class:`BagError`."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    if not (path / "metadata.yaml").is_file():
        raise BagError(f"{path} is not a rosbag2 bag (no metadata.yaml)")
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, KeyError, ValueError) as exc:
        raise BagError(f"{path}: cannot open bag ({_short(exc)}); if its recorder was killed, run "
                       f"'hopper bag repair {path}'") from None
    return reader


def _short(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def custom_data(reader: Reader) -> dict[str, str]:
    """The bag's ``metadata.yaml`` ``custom_data``."""
    return rosbags_compat.custom_data(reader)


def read_params(reader: Reader) -> dict[str, Any]:
    text = custom_data(reader).get(PARAMS_KEY)
    return json.loads(text) if text else {}


def iter_messages(path: str | Path, topics: list[str] | None = None) -> Iterator[BagMessage]:
    """Every message in bag-time order (``topics``: resolved names to keep)."""
    reader = open_reader(path)
    try:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, ts, data in reader.messages(connections=conns):
            yield BagMessage(conn.topic, conn.msgtype, ts, bytes(data))
    except (ReaderError, OSError, ValueError) as exc:
        raise BagError(f"{path}: bag is truncated or damaged ({_short(exc)}); try 'hopper bag repair {path}'") from None
    finally:
        reader.close()


def resolve(topic_names: list[str], relative: str) -> str | None:
    """The recorded topic whose name ends in ``/relative`` (any namespace)."""
    hits = [t for t in topic_names if t == relative or t.endswith("/" + relative)]
    return hits[0] if hits else None


def _stamp_ns(msg: Any) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def read_run(path: str | Path) -> BagRun:
    """The contract signals of a bag (a :class:`BagError` if it lacks what the metrics need)."""
    reader = open_reader(path)
    names = [c.topic for c in reader.connections]
    counts = {t: i.msgcount for t, i in reader.topics.items()}
    params = read_params(reader)
    reader.close()
    missing = [rel for rel in NEEDED if (name := resolve(names, rel)) is None or counts.get(name, 0) == 0]
    if missing:
        raise BagError(f"{path}: bag lacks the topics analysis needs: {', '.join(missing)}")
    wanted = {resolve(names, rel): rel for rel in (*STAMPED, ALPHA) if resolve(names, rel)}
    by_stamp: dict[str, dict[int, float]] = {rel: {} for rel in STAMPED}
    alpha: list[float] = []
    command_stamps: list[int] = []
    received: dict[str, list[int]] = {ALPHA: [], "motor/force_command": []}
    for m in iter_messages(path, list(wanted)):
        rel = wanted[m.topic]
        msg = TYPESTORE.deserialize_cdr(m.data, m.msgtype)
        if rel in received:
            received[rel].append(m.timestamp_ns)
        if rel == ALPHA:
            alpha.append(msg.data)
            continue
        stamp = _stamp_ns(msg)
        by_stamp[rel][stamp] = STAMPED[rel][1](msg)
        if rel == "motor/force_command":
            command_stamps.append(stamp)
    notes = ()
    if alpha and command_stamps and len(alpha) != len(command_stamps):
        skip_alpha, skip_commands = alpha_offset(received[ALPHA], received["motor/force_command"])
        alpha, command_stamps = alpha[skip_alpha:], command_stamps[skip_commands:]
        notes = (f"{ALPHA}: {len(received[ALPHA])} messages for {len(received['motor/force_command'])} motor"
                 f" commands; alpha has no stamp: matched to the commands by order from alpha {skip_alpha} and"
                 f" command {skip_commands} on, the offset at which their receive times agree best",)
    return BagRun(_align(path, by_stamp, alpha, command_stamps), params, counts, notes)


MAX_OFFSETS = 1000
"""Offsets tried when alpha and the commands differ in number (beyond that: only the two ends)."""


def alpha_offset(alpha_rx: list[int], command_rx: list[int]) -> tuple[int, int]:
    """How many of the first alphas and commands to skip so that the rest pair up by order: the offset at
    which the receive times of the pairs agree best (median gap). The controller publishes a sample's alpha
    right after its command, so they arrive together; a recorder that matched one writer late misses the
    first of either (the offset is at the start), one killed between the two writes the last (at the end:
    offset 0)."""
    a, c = np.asarray(alpha_rx, dtype=np.int64), np.asarray(command_rx, dtype=np.int64)
    d = abs(len(a) - len(c))
    offsets = range(d + 1) if d <= MAX_OFFSETS else (0, d)
    n = min(len(a), len(c))

    def gap(off: int) -> float:
        pa, pc = (a[:n], c[off:off + n]) if len(c) > len(a) else (a[off:off + n], c[:n])
        return float(np.median(np.abs(pa - pc)))

    best = min(offsets, key=lambda off: (gap(off), off))
    return (0, best) if len(c) > len(a) else (best, 0)


def _align(path, by_stamp: dict[str, dict[int, float]], alpha: list[float], cmd_stamps: list[int]) -> dict:
    """Signals on the stamps every state and reference topic has (the complete samples)."""
    if cmd_stamps and len(alpha) == len(cmd_stamps):
        by_stamp[ALPHA] = dict(zip(cmd_stamps, alpha, strict=True))
    elif not cmd_stamps:
        raise BagError(f"{path}: bag has alpha but no motor/force_command to match it with")
    else:  # the offset is chosen by read_run (alpha_offset): here, what is left over at the end is dropped
        n = min(len(alpha), len(cmd_stamps))
        by_stamp[ALPHA] = dict(zip(cmd_stamps[:n], alpha[:n], strict=True))
    present = [rel for rel, d in by_stamp.items() if d]
    stamps = sorted(set.intersection(*(set(by_stamp[rel]) for rel in present)))
    if not stamps:
        raise BagError(f"{path}: no sample has every signal (topics recorded at different times?)")
    out = {"t": np.array(stamps, dtype=np.int64) * 1e-9}
    for rel in present:
        name = "alpha" if rel == ALPHA else STAMPED[rel][0]
        out[name] = np.array([by_stamp[rel][s] for s in stamps])
    return out


def bag_duration(path: str | Path) -> float:
    """Seconds from the bag's first to its last message."""
    reader = open_reader(path)
    try:
        return reader.duration * 1e-9 if reader.message_count else 0.0
    finally:
        reader.close()


def topic_types(path: str | Path) -> dict[str, tuple[str, list]]:
    """``{topic: (msgtype, offered QoS profiles as rosbags Qos)}`` of a bag."""
    reader = open_reader(path)
    try:
        return {c.topic: (c.msgtype, list(c.ext.offered_qos_profiles)) for c in reader.connections}
    finally:
        reader.close()
