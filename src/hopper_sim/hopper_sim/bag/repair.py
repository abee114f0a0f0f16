"""Recover a bag whose recorder died (SIGKILL, power loss): keep every message flushed to disk.

MCAP: the file is scanned record by record from the start; complete chunks (and the schemas and
channels in them) are kept, the torn tail is dropped. sqlite3: committed rows are kept. Then the bag
is written anew with the ``rosbags`` writer (index, footer, a true ``metadata.yaml``), keeping the
``custom_data`` of the provisional ``metadata.yaml``.
"""

from __future__ import annotations

import shutil
import sqlite3
import struct
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from rosbags.rosbag2 import Writer

from . import rosbags_compat
from .errors import BagError
from .writer import PLUGINS, VERSION, bag_in_use

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class RecoveredTopic:
    name: str
    msgtype: str
    msgdef: str
    rihs01: str
    qos_yaml: bytes
    """MCAP channel metadata or the sqlite3 ``offered_qos_profiles`` text."""


@dataclass
class Recovered:
    storage: str
    topics: dict[int, RecoveredTopic] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    """(topic id, timestamp ns, CDR bytes) in file order."""
    dropped_bytes: int = 0


def _u16(b: bytes, o: int) -> tuple[int, int]:
    return struct.unpack_from("<H", b, o)[0], o + 2


def _u32(b: bytes, o: int) -> tuple[int, int]:
    return struct.unpack_from("<I", b, o)[0], o + 4


def _u64(b: bytes, o: int) -> tuple[int, int]:
    return struct.unpack_from("<Q", b, o)[0], o + 8


def _str(b: bytes, o: int) -> tuple[bytes, int]:
    n, o = _u32(b, o)
    return b[o : o + n], o + n


def _records(data: bytes, start: int) -> tuple[list[tuple[int, bytes]], int]:
    """Complete ``(opcode, body)`` records from ``start``; and where the first incomplete one starts."""
    out, o = [], start
    while o + 9 <= len(data):
        op = data[o]
        (n,) = struct.unpack_from("<Q", data, o + 1)
        if o + 9 + n > len(data):
            break
        out.append((op, data[o + 9 : o + 9 + n]))
        o += 9 + n
        if op == 0x02:  # footer: the rest is the closing magic
            return out, len(data)
    return out, o


def _scan_mcap(data: bytes, rec: Recovered, schemas: dict[int, tuple[str, str]]) -> None:
    """Fill ``rec`` from the records of an MCAP byte string (top level or a chunk's content)."""
    records, _ = _records(data, 0)
    for op, body in records:
        if op == 0x03:
            sid, o = _u16(body, 0)
            name, o = _str(body, o)
            _enc, o = _str(body, o)
            text, o = _str(body, o)
            schemas[sid] = (name.decode(), text.decode())
        elif op == 0x04:
            cid, o = _u16(body, 0)
            sid, o = _u16(body, o)
            topic, o = _str(body, o)
            _enc, o = _str(body, o)
            meta_len, o = _u32(body, o)
            name, text = schemas.get(sid, ("", ""))
            rec.topics.setdefault(cid, RecoveredTopic(topic.decode(), name, text, "", body[o : o + meta_len]))
        elif op == 0x05:
            cid, o = _u16(body, 0)
            _seq, o = _u32(body, o)
            log_time, o = _u64(body, o)
            rec.messages.append((cid, log_time, body[o + 8 :]))
        elif op == 0x06:
            o = 24  # start, end, uncompressed size
            _crc, o = _u32(body, o)
            compression, o = _str(body, o)
            size, o = _u64(body, o)
            if compression:
                raise BagError(f"compressed MCAP chunks ({compression.decode()}) cannot be repaired")
            _scan_mcap(body[o : o + size], rec, schemas)


def recover_mcap(path: Path) -> Recovered:
    data = path.read_bytes()
    if not data.startswith(MCAP_MAGIC):
        raise BagError(f"{path} is not an MCAP file")
    _, end = _records(data, len(MCAP_MAGIC))
    rec = Recovered("mcap")
    _scan_mcap(data[len(MCAP_MAGIC) : end], rec, {})
    rec.dropped_bytes = len(data) - end
    known = set(rec.topics)
    rec.messages = [m for m in rec.messages if m[0] in known]
    return rec


def recover_sqlite3(path: Path) -> Recovered:
    rec = Recovered("sqlite3")
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        defs = {t: (d, h) for t, d, h in con.execute(
            "SELECT topic_type, encoded_message_definition, type_description_hash FROM message_definitions"
        )}
        for tid, name, msgtype, qos, digest in con.execute(
            "SELECT id, name, type, offered_qos_profiles, type_description_hash FROM topics"
        ):
            rec.topics[tid] = RecoveredTopic(name, msgtype, defs.get(msgtype, ("", ""))[0], digest, qos.encode())
        rec.messages = list(con.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id"))
        con.close()
    except sqlite3.DatabaseError as exc:
        raise BagError(f"{path}: not a readable sqlite3 bag ({exc})") from None
    return rec


def _custom_data(bag: Path) -> dict[str, str]:
    meta = bag / "metadata.yaml"
    if not meta.exists():
        return {}
    try:
        doc = yaml.safe_load(meta.read_text())
        return dict(doc["rosbag2_bagfile_information"].get("custom_data") or {})
    except Exception:
        return {}


def storage_file(bag: Path) -> tuple[Path, str]:
    """The bag's single storage file and its plugin name."""
    for storage, suffix in (("mcap", ".mcap"), ("sqlite3", ".db3")):
        files = sorted(bag.glob(f"*{suffix}"))
        if files:
            return files[0], storage
    raise BagError(f"{bag}: no .mcap or .db3 file, not a rosbag2 bag directory")


def _qos_text(t: RecoveredTopic, storage: str) -> list:
    if storage == "mcap":
        return rosbags_compat.offered_qos_from_mcap(t.qos_yaml)
    return rosbags_compat.offered_qos_from_text(t.qos_yaml.decode())


@dataclass(frozen=True)
class Repaired:
    kept: int
    """Messages in the repaired bag."""
    dropped_bytes: int
    """Bytes of the torn tail (unflushed when the recorder died)."""
    backup: Path | None
    """Where the original bag was moved (None: the bag was healthy and left untouched)."""


def repair(bag: str | Path) -> Repaired:
    """Rebuild ``bag`` from what is on disk, keeping the original as ``<bag>.orig[-N]`` beside it.

    Refused (:class:`BagError`) for a bag a live process is writing; a healthy bag (it opens, and its
    metadata counts every message on disk) is left untouched."""
    bag = Path(bag)
    if not bag.is_dir():
        raise BagError(f"{bag} is not a directory (a rosbag2 bag is a directory)")
    pid = bag_in_use(bag)
    if pid is not None:
        raise BagError(f"{bag} is being written by a running recorder (pid {pid}); stop it first (Ctrl-C closes it)")
    file, storage = storage_file(bag)
    rec = recover_mcap(file) if storage == "mcap" else recover_sqlite3(file)
    if _healthy(bag, len(rec.messages)) and rec.dropped_bytes == 0:
        return Repaired(len(rec.messages), 0, None)
    custom = _custom_data(bag)
    work = bag.parent / f".{bag.name}.repair"
    shutil.rmtree(work, ignore_errors=True)
    out = work / bag.name
    backup = _free_name(bag.parent / f"{bag.name}.orig")
    try:
        _rewrite(out, rec, custom)
        bag.rename(backup)  # the original stays whole until the new bag is complete
        out.rename(bag)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return Repaired(len(rec.messages), rec.dropped_bytes, backup)


def _free_name(path: Path) -> Path:
    if not path.exists():
        return path
    n = 1
    while path.with_name(f"{path.name}-{n}").exists():
        n += 1
    return path.with_name(f"{path.name}-{n}")


def _healthy(bag: Path, on_disk: int) -> bool:
    """The bag opens with the rosbags reader and its metadata counts the messages found on disk."""
    from rosbags.rosbag2 import Reader

    try:
        with Reader(bag) as reader:
            return reader.message_count == on_disk
    except Exception:
        return False


def _rewrite(out: Path, rec: Recovered, custom: dict[str, str]) -> None:
    from .writer import TYPESTORE

    writer = Writer(out, version=VERSION, storage_plugin=PLUGINS[rec.storage])
    for k, v in custom.items():
        writer.set_custom_data(k, str(v))
    writer.open()
    conns = {}
    for tid, t in rec.topics.items():
        digest = t.rihs01 or TYPESTORE.hash_rihs01(t.msgtype)
        msgdef = t.msgdef or TYPESTORE.generate_msgdef(t.msgtype, ros_version=2)[0]
        conns[tid] = writer.add_connection(
            t.name, t.msgtype, msgdef=msgdef, rihs01=digest, offered_qos_profiles=_qos_text(t, rec.storage)
        )
    for tid, ts, data in rec.messages:
        writer.write(conns[tid], ts, data)
    writer.close()


