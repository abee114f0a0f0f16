"""``hopper launch``: plant, impedance controller and reference as ROS 2 nodes over DDS.

``node.composition`` ``in_process`` (default): the reference and a ``control_loop`` process holding the
plant and the controller (stepped in the plant's loop); ``separate``: three processes.

The parameters are loaded and validated here first (``--params``, ``--set``, the options), then
written to one resolved params file that every node reads, so every node sees the same values. Logs
are streamed with a ``[node]`` prefix; at the end (lockstep: the plant finished ``--duration``
simulated seconds; realtime: ``--duration`` wall seconds, default until Ctrl-C) or on Ctrl-C every
node is stopped by its PID; the exit code is non-zero if a node died or exited non-zero.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

from hopper_msgs.robot_interface import backend_class

from ..config import RunConfig
from ..system.node_table import control_loop, new_run_id, ros_args, write_params_file
from ..system.processes import NodeSet, node_command, ros_env
from . import UserError
from .common import add_param_args, add_param_option, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start plant + controller + reference as ROS 2 nodes over DDS")
    add_param_option(p, "--mode", "node.mode")
    p.add_argument(
        "--duration", type=float, metavar="S", help="lockstep: simulated seconds; realtime: wall seconds (Ctrl-C)"
    )
    add_param_option(p, "--controller-mode", "controller.mode")
    add_param_args(p)
    p.set_defaults(func=run)


def launch_config(args: argparse.Namespace) -> RunConfig:
    """The run's parameters, all checked before any node starts: ``--duration`` is simulated seconds
    (``sim.duration``) in lockstep, wall seconds in realtime; the backend must exist."""
    cfg = config_from_args(args, {"node.run_id": new_run_id()})
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise UserError(f"--duration must be a positive number of seconds, got {args.duration:g}")
        if cfg.node.mode == "lockstep":
            cfg = cfg.with_values({"sim.duration": args.duration})
    backend_class(cfg.node.backend)  # ParamError naming node.backend if unknown
    return cfg


def run(args: argparse.Namespace) -> int:
    cfg = launch_config(args)
    lockstep = cfg.node.mode == "lockstep"
    with tempfile.TemporaryDirectory(prefix="hopper-launch-") as tmp, NodeSet(env=ros_env()) as nodes:
        params = write_params_file(cfg, Path(tmp) / "params.yaml")
        print(f"hopper launch: {cfg.node.mode}, scenario {cfg.scenario.name}, controller {cfg.controller.mode}")
        try:
            for spec in control_loop(cfg.node.composition):
                nodes.start(spec.name, node_command(spec.package, spec.executable, ros_args(params)))
            if lockstep:
                died = nodes.wait_any()
            else:
                died = nodes.wait_any(args.duration)  # wall seconds (None: until Ctrl-C)
        except KeyboardInterrupt:
            died = None
        early = died is not None and not (lockstep and died.name in ("plant", "loop") and died.returncode == 0)
        codes = nodes.stop_all()
    failed = nodes.failed(codes)
    if early:
        failed.setdefault(died.name, died.returncode)
    for name, rc in failed.items():
        print(f"hopper launch: node '{name}' exited with code {rc}", file=sys.stderr)
    return 1 if failed or early else 0
