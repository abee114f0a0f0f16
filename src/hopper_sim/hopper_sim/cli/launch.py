"""``hopper launch``: plant, impedance controller and reference as three processes over DDS.

The parameters are loaded and validated here first (``--params``, ``--set``, the options), then
written to one resolved params file that every node reads, so all three see the same values. Logs
are streamed with a ``[node]`` prefix; at the end (lockstep: the plant finished ``--duration``
simulated seconds; realtime: ``--duration`` wall seconds, default until Ctrl-C) or on Ctrl-C every
node is stopped by its PID; the exit code is non-zero if a node died or exited non-zero.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import yaml

from ..config import RunConfig
from ..launching import NodeSet, node_command, ros_env
from .common import add_param_args, config_from_args

NODES = (("plant", "hopper_sim", "plant"), ("reference", "hopper_controller", "reference"),
         ("controller", "hopper_controller", "impedance_controller"))
"""(log prefix, package, executable), in start order."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start plant + controller + reference as ROS 2 nodes over DDS")
    p.add_argument("--mode", choices=("lockstep", "realtime"), help="node.mode (default: from the params)")
    p.add_argument(
        "--duration", type=float, metavar="S", help="lockstep: simulated seconds; realtime: wall seconds (Ctrl-C)"
    )
    p.add_argument("--controller-mode", choices=("paper", "alpha_fixed", "force_limit"), help="controller.mode")
    add_param_args(p)
    p.set_defaults(func=run)


def resolved_params(cfg: RunConfig, path: Path) -> Path:
    """Write every parameter of ``cfg`` as a ROS 2 params file (``/**: ros__parameters``)."""
    nested: dict = {}
    for key, value in cfg.as_dict().items():
        group, _, name = key.partition(".")
        nested.setdefault(group, {})[name] = value
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": nested}}, sort_keys=False))
    return path


def node_args(params_file: Path, cfg: RunConfig, name: str) -> list[str]:
    args = ["--ros-args", "--params-file", str(params_file)]
    if name != "plant" and cfg.node.backend == "sim":
        args += ["-p", "use_sim_time:=true"]  # the simulated plant publishes /clock in both modes
    return args


def _overrides(args: argparse.Namespace) -> list[str]:
    extra = []
    if args.mode:
        extra.append(f"node.mode={args.mode}")
    if args.controller_mode:
        extra.append(f"controller.mode={args.controller_mode}")
    if args.duration is not None and (args.mode or "") != "realtime":
        extra.append(f"sim.duration={args.duration}")
    return extra


def run(args: argparse.Namespace) -> int:
    cfg = config_from_args(args, _overrides(args))
    lockstep = cfg.node.mode == "lockstep"
    with tempfile.TemporaryDirectory(prefix="hopper-launch-") as tmp, NodeSet(env=ros_env()) as nodes:
        params = resolved_params(cfg, Path(tmp) / "params.yaml")
        print(f"hopper launch: {cfg.node.mode}, scenario {cfg.scenario.name}, controller {cfg.controller.mode}")
        try:
            for name, package, executable in NODES:
                nodes.start(name, node_command(package, executable, node_args(params, cfg, name)))
            if lockstep:
                died = nodes.wait_any()
            else:
                died = nodes.wait_any(args.duration)
        except KeyboardInterrupt:
            died = None
        early = died is not None and not (lockstep and died.name == "plant" and died.returncode == 0)
        codes = nodes.stop_all()
    failed = nodes.failed(codes)
    if early:
        failed.setdefault(died.name, died.returncode)
    for name, rc in failed.items():
        print(f"hopper launch: node '{name}' exited with code {rc}", file=sys.stderr)
    return 1 if failed or early else 0
