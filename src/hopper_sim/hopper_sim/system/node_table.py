"""The suite's nodes, in one table, and the params file that starts them all with the same values.

Read by ``hopper launch``, ``launch/hopper.launch.py`` (a ROS 2 install), the recording session and
the tests, so a node is added or renamed in one place.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..config import RunConfig


@dataclass(frozen=True)
class NodeSpec:
    """One node of the system."""

    name: str
    """Short name: log prefix of ``hopper launch`` and the key of :class:`~.processes.NodeSet`."""
    package: str
    executable: str
    follows_clock: bool
    """Follows the plant's ``/clock`` when the plant publishes one (a simulated robot); see
    :func:`hopper_msgs.ros.clock.follow_plant_clock`."""


PLANT = NodeSpec("plant", "hopper_sim", "plant", follows_clock=False)
REFERENCE = NodeSpec("reference", "hopper_controller", "reference", follows_clock=True)
CONTROLLER = NodeSpec("controller", "hopper_controller", "impedance_controller", follows_clock=True)
RECORDER = NodeSpec("recorder", "hopper_sim", "recorder", follows_clock=True)
PLAYER = NodeSpec("player", "hopper_sim", "player", follows_clock=False)
LOOP = NodeSpec("loop", "hopper_sim", "control_loop", follows_clock=False)
"""Plant, reference and controller in one process (``node.composition`` ``in_process``)."""

CONTROL_LOOP: tuple[NodeSpec, ...] = (PLANT, REFERENCE, CONTROLLER)
"""The nodes of the control loop as separate processes, in start order."""
IN_PROCESS_LOOP: tuple[NodeSpec, ...] = (LOOP,)
ALL: tuple[NodeSpec, ...] = (*CONTROL_LOOP, LOOP, RECORDER, PLAYER)
BY_NAME = {spec.name: spec for spec in ALL}


def control_loop(composition: str) -> tuple[NodeSpec, ...]:
    """The processes of the control loop for ``node.composition``, in start order."""
    return IN_PROCESS_LOOP if composition == "in_process" else CONTROL_LOOP


def new_run_id() -> str:
    """A fresh ``node.run_id``: every node of one launch carries it, a node of another run is refused. Never
    numeric-looking (a bare hex id like ``66242e18`` reached the nodes as the float 6.6242e+22)."""
    return f"run-{uuid.uuid4().hex[:8]}"


def write_params_file(cfg: RunConfig, path: Path) -> Path:
    """Every parameter of ``cfg`` as one ROS 2 params file (``/**: ros__parameters``), read by every node."""
    nested: dict = {}
    for key, value in cfg.as_dict().items():
        group, _, name = key.partition(".")
        nested.setdefault(group, {})[name] = value
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": nested}}, sort_keys=False))
    return path


def ros_args(params_file: Path) -> list[str]:
    """The ``--ros-args`` of a node started with ``params_file``."""
    return ["--ros-args", "--params-file", str(params_file)]
