"""``hopper bag info``: a bag's files, size, storage, duration and topics, laid out as ``ros2 bag info``."""

from __future__ import annotations

import time
from pathlib import Path

import yaml

from .reader import custom_data, open_reader
from .writer import PARAMS_KEY


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return ""


def _when(ns: int) -> str:
    sec, frac = divmod(ns, 1_000_000_000)
    return f"{time.strftime('%b %e %Y %H:%M:%S', time.gmtime(sec))}.{frac:09d} ({sec}.{frac:09d})"


def bag_info(path: str | Path) -> str:
    """The text ``ros2 bag info`` prints for this bag (plus whether it carries the run's parameters)."""
    path = Path(path)
    reader = open_reader(path)
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        size = sum(p.stat().st_size for p in path.iterdir() if p.is_file())
        topics = sorted(reader.topics.items())
        dur = meta["duration"]["nanoseconds"]
        start = meta["starting_time"]["nanoseconds_since_epoch"]
        lines = [
            f"Files:             {', '.join(meta['relative_file_paths'])}",
            f"Bag size:          {_size(size)}",
            f"Storage id:        {meta['storage_identifier']}",
            f"ROS Distro:        {reader.ros_distro or 'unknown'}",
            f"Duration:          {dur / 1e9:.9f}s",
            f"Start:             {_when(start)}",
            f"End:               {_when(start + dur)}",
            f"Messages:          {reader.message_count}",
        ]
        head = "Topic information: "
        for i, (name, t) in enumerate(topics):
            lines.append(
                f"{head if i == 0 else ' ' * len(head)}Topic: {name} | Type: {t.msgtype} | Count: {t.msgcount}"
                " | Serialization Format: cdr"
            )
        if not topics:
            lines.append(head)
        lines += ["Services:          0", "Service information: "]
        has = PARAMS_KEY in custom_data(reader)
        lines.append(f"Run parameters:    {'in custom_data ' + PARAMS_KEY if has else 'none'}")
    finally:
        reader.close()
    return "\n".join(lines)
