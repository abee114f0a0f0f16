"""Record one lockstep run over DDS: plant + reference + controller + recorder (``hopper demo``, tests).

Start order, so the bag holds every sample from 0 on: recorder, reference and controller first; once
the recorder logs that it is matched to the controller's and the reference's writers, the plant,
told to wait for two subscribers per state topic (controller and recorder; ``extra_subscribers``
more, e.g. a test client). When the plant has finished, controller and reference are stopped, then
the recorder (SIGINT: it drains, closes the bag and reports received vs written).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..config import RunConfig
from .node_table import BY_NAME, new_run_id, ros_args, write_params_file
from .processes import NodeSet, node_command
from .protocol import RECORDER_CLOSED, RECORDER_MATCHED, RECORDER_PROGRESS

MATCH_TIMEOUT_S = 60.0
UPSTREAM = ("motor/force_command", "controller/alpha", "reference/toe_pose", "reference/toe_twist")
"""Topics whose writers the recorder must have matched before the plant starts."""
CLOSED = re.compile(RECORDER_CLOSED.format(received=r"(\d+)", written=r"(\d+)"))


class SessionError(Exception):
    """A node failed or did not get ready; the message says which (one line)."""


@dataclass
class Recording:
    bag: Path
    received: int
    written: int
    wall_s: float


def _last(lines: list[str], prefix: str) -> str | None:
    for line in reversed(lines):
        if prefix in line:
            return line.split(prefix, 1)[1].strip()
    return None


def recorder_matched(lines: list[str]) -> set[str]:
    text = _last(lines, RECORDER_MATCHED)
    return set(text.split(",")) if text else set()


def recorder_progress(lines: list[str]) -> float | None:
    """Bag time (s) of the recorder's latest progress line: every stamped topic it checks has got that far."""
    text = _last(lines, RECORDER_PROGRESS)
    return float(text.split(" s,")[0]) if text else None


def command_of(name: str, params: Path) -> list[str]:
    """The command line of node ``name`` of the table, started with ``params``."""
    spec = BY_NAME[name]
    return node_command(spec.package, spec.executable, ros_args(params))


def _wait(nodes: NodeSet, done: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        dead = [ch for ch in nodes.children.values() if ch.returncode is not None]
        if dead:
            ch = dead[0]
            tail = ch.lines[-1] if ch.lines else ""
            raise SessionError(f"node '{ch.name}' exited with code {ch.returncode} while {what}: {tail}")
        if time.monotonic() > deadline:
            raise SessionError(f"timed out after {timeout:g} s while {what}")
        time.sleep(0.05)


def record_lockstep(
    nodes: NodeSet,
    cfg: RunConfig,
    bag: Path,
    workdir: Path,
    extra_subscribers: int = 0,
    progress: Callable[[float], None] | None = None,
    run_timeout: float = 300.0,
    ready: Callable[[], bool] = lambda: True,
) -> Recording:
    """Run ``cfg`` (lockstep) to the end with the recorder writing ``bag``; raise :class:`SessionError`.

    ``ready``: polled with the recorder's matching before the plant starts (e.g. a test client's).
    """
    cfg = cfg.with_values(
        {
            "node.mode": "lockstep",
            "node.min_subscribers": 2 + extra_subscribers,
            "bag.output": str(bag),
            "node.run_id": cfg.node.run_id or new_run_id(),
        }
    )
    params = write_params_file(cfg, workdir / "params.yaml")
    start = time.monotonic()
    for name in ("recorder", "reference", "controller"):
        nodes.start(name, command_of(name, params))
    rec = nodes.children["recorder"]
    matched = lambda: set(UPSTREAM) <= recorder_matched(rec.lines) and ready()  # noqa: E731
    _wait(nodes, matched, MATCH_TIMEOUT_S, "matching the recorder")
    nodes.start("plant", command_of("plant", params))
    plant = nodes.children["plant"]

    def finished() -> bool:
        if progress is not None and (t := recorder_progress(rec.lines)) is not None:
            progress(t)
        return plant.returncode is not None

    _wait_plant(nodes, finished, run_timeout)
    if plant.returncode != 0:
        raise SessionError(f"plant exited with code {plant.returncode}: {plant.lines[-1] if plant.lines else ''}")
    for name in ("controller", "reference"):
        nodes.stop(name)
    rc = nodes.stop("recorder", timeout=15.0)
    closed = CLOSED.search("\n".join(rec.lines[-5:]))
    if rc != 0 or closed is None:
        raise SessionError(f"recorder exited with code {rc}: {rec.lines[-1] if rec.lines else ''}")
    return Recording(bag, int(closed.group(1)), int(closed.group(2)), time.monotonic() - start)


def _wait_plant(nodes: NodeSet, finished: Callable[[], bool], timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not finished():
        for ch in nodes.children.values():
            if ch.name != "plant" and ch.returncode is not None:
                raise SessionError(f"node '{ch.name}' exited with code {ch.returncode} during the run")
        if time.monotonic() > deadline:
            raise SessionError(f"lockstep run not finished after {timeout:g} s")
        time.sleep(0.1)
