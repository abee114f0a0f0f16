"""``hopper launch``: plant, impedance controller and reference as ROS 2 nodes over DDS.

``node.composition`` ``in_process`` (default): the reference and a ``control_loop`` process holding the
plant and the controller (stepped in the plant's loop); ``separate``: three processes.

The parameters are loaded and validated here first (``--params``, ``--set``, the options), then
written to one resolved params file that every node reads, so every node sees the same values. Logs
are streamed with a ``[node]`` prefix; at the end (lockstep: the plant finished ``--duration``
simulated seconds; realtime: ``--duration`` wall seconds after the robot started, default until
Ctrl-C) or on Ctrl-C every node is stopped by its PID; the exit code is non-zero if a node died or
exited non-zero.

``--record BAG``: the recorder too, started first; the plant waits for it (``node.min_subscribers`` + 1)
so the bag has the run from its first sample, and it is stopped last. ``--emulate`` (realtime, a driver
of the board's protocol, ``--backend hopper_hw``): the device emulator is started first (a pty by
default), the driver pointed at its port (:mod:`hopper_sim.system.emulated`); at the end the loop is
stopped first (0 N, motor disabled), then the emulator (it writes its ground truth), then the recorder,
which adds that truth to the bag (``bag.truth``, :mod:`hopper_sim.bag.truth`).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import signal
import sys
import tempfile
import time
from pathlib import Path

from hopper_msgs.robot_interface import backend_class

from ..config import RunConfig
from ..emulator.process import EmulatorProcess, EmulatorStartError, start_emulator
from ..system.emulated import check_emulated, driver_values, emulator_values
from ..system.node_table import BY_NAME, control_loop, new_run_id, ros_args, write_params_file
from ..system.processes import Child, NodeSet, node_command, ros_env
from ..system.protocol import ROBOT_RUNNING
from . import UserError
from .common import add_param_args, add_param_option, config_from_args

START_TIMEOUT_S = 60.0
"""Realtime with ``--duration``: wall seconds the robot may take to start (nodes discover each other, the
plant's start gate) before the launch gives up (exit 1)."""
RECORDER_STOP_S = 60.0
"""The recorder's stop (drain, ground truth, close) may take this long, plus ``TRUTH_S_PER_S`` per second of
the run, before SIGTERM, then SIGKILL."""
TRUTH_S_PER_S = 0.5
"""Writing the ground truth takes ~0.15 s per second of a 1 kHz run here (six messages a period)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start plant + controller + reference as ROS 2 nodes over DDS")
    add_param_option(p, "--mode", "node.mode")
    p.add_argument(
        "--duration", type=float, metavar="S",
        help="lockstep: simulated seconds; realtime: wall seconds from the robot's start (default: until Ctrl-C)",
    )
    add_param_option(p, "--controller-mode", "controller.mode")
    add_param_option(p, "--backend", "node.backend", help="node.backend: the robot interface (sim, hopper_hw, ...)")
    p.add_argument(
        "--emulate", action="store_true",
        help="start the device emulator (the simulated robot behind the board's protocol, on a pty) and point the"
        " driver at it; realtime (implied), needs --backend hopper_hw",
    )
    p.add_argument(
        "--record", metavar="BAG",
        help="record the run into the bag directory BAG (with --emulate: and the emulator's ground truth)",
    )
    add_param_args(p)
    p.set_defaults(func=run)


def launch_config(args: argparse.Namespace) -> RunConfig:
    """The run's parameters, all checked before any node starts: ``--duration`` is simulated seconds
    (``sim.duration``) in lockstep, wall seconds in realtime; the backend must exist; ``--emulate`` implies
    realtime (an explicit lockstep is refused) and a driver of the board's protocol."""
    extra = {"node.run_id": new_run_id()} | ({"node.mode": "realtime"} if args.emulate else {})
    cfg = config_from_args(args, extra)
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise UserError(f"--duration must be a positive number of seconds, got {args.duration:g}")
        if cfg.node.mode == "lockstep":
            cfg = cfg.with_values({"sim.duration": args.duration})
    backend_class(cfg.node.backend)  # ParamError naming node.backend if unknown
    if args.emulate:
        check_emulated(cfg)
    if args.record:
        bag = Path(args.record)
        if bag.exists():
            raise UserError(f"--record: {bag} exists already (a bag is never overwritten)")
        if not bag.parent.is_dir():
            raise UserError(f"--record: {bag.parent} does not exist (create it first)")
        cfg = cfg.with_values({"bag.output": str(bag), "node.min_subscribers": cfg.node.min_subscribers + 1})
    return cfg


def _start_emulator(cfg: RunConfig, tmp: Path) -> EmulatorProcess:
    params = write_params_file(cfg, tmp / "emulator.yaml")
    try:
        return start_emulator(params_file=params)
    except EmulatorStartError as exc:
        raise UserError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    cfg = launch_config(args)
    lockstep = cfg.node.mode == "lockstep"
    loop = control_loop(cfg.node.composition)
    plant = next(spec.name for spec in loop if spec.name in ("plant", "loop"))
    with tempfile.TemporaryDirectory(prefix="hopper-launch-") as tmp, contextlib.ExitStack() as stack:
        emu = None
        if args.emulate:
            cfg = cfg.with_values(emulator_values(cfg, str(Path(tmp) / "truth.npz")))
            emu = stack.enter_context(_start_emulator(cfg, Path(tmp)))  # stopped by its PID, also on an error
            cfg = cfg.with_values(driver_values(cfg, emu.hardware_values()))
            if args.record:
                cfg = cfg.with_values({"bag.truth": cfg.emulator.truth})
            print(f"hopper launch: device emulator (pid {emu.pid}) on {emu.transport} {emu.where}, clock"
                  f" {cfg.emulator.clock}; driver '{cfg.node.backend}', sensors {cfg.hardware.sensors}")
        nodes = stack.enter_context(NodeSet(env=ros_env()))  # exits first: every node stopped before the emulator
        params = write_params_file(cfg, Path(tmp) / "params.yaml")
        print(f"hopper launch: {cfg.node.mode}, scenario {cfg.scenario.name}, controller {cfg.controller.mode}")
        died: Child | None = None
        timed_out = False
        started = time.monotonic()
        try:
            if args.record:
                nodes.start("recorder", _command("recorder", params))
            for spec in loop:
                nodes.start(spec.name, node_command(spec.package, spec.executable, ros_args(params)))
            if lockstep or args.duration is None:
                died = nodes.wait_any()
            else:
                died, timed_out = _run_realtime(nodes, plant, args.duration)
        except KeyboardInterrupt:
            died = None
        codes = _stop_loop(nodes, [spec.name for spec in loop])
        if emu is not None:
            codes["emulator"] = emu.stop()
        if args.record:
            elapsed = time.monotonic() - started
            codes["recorder"] = nodes.stop("recorder", timeout=RECORDER_STOP_S + TRUTH_S_PER_S * elapsed)
    early = died is not None and not (lockstep and died.name == plant and died.returncode == 0)
    failed = nodes.failed(codes)
    if early:
        failed.setdefault(died.name, died.returncode)
    for name, rc in failed.items():
        print(f"hopper launch: {_what(name)} exited with code {rc}", file=sys.stderr)
    if timed_out:
        print(f"hopper launch: the robot did not start within {START_TIMEOUT_S:g} s (see the '{plant}' log)",
              file=sys.stderr)
    if args.record and "recorder" not in failed:
        print(f"hopper launch: recorded {args.record} (analyze: hopper analyze {args.record})")
    return 1 if failed or early or timed_out else 0


def _command(name: str, params: Path) -> list[str]:
    spec = BY_NAME[name]
    return node_command(spec.package, spec.executable, ros_args(params))


def _what(name: str) -> str:
    return "the device emulator" if name == "emulator" else f"node '{name}'"


def _run_realtime(nodes: NodeSet, plant: str, duration: float) -> tuple[Child | None, bool]:
    """Wait for the robot's start (the plant's :data:`ROBOT_RUNNING` line), then ``duration`` wall seconds;
    ``(the node that died, if one did; whether the robot did not start within START_TIMEOUT_S)``."""
    child = nodes.children[plant]
    deadline = time.monotonic() + START_TIMEOUT_S
    seen = 0
    while True:
        lines = child.lines
        if any(ROBOT_RUNNING in line for line in lines[seen:]):
            break
        seen = len(lines)
        died = nodes.wait_any(0.05)
        if died is not None:
            return died, False
        if time.monotonic() > deadline:
            return None, True
    return nodes.wait_any(duration), False


def _stop_loop(nodes: NodeSet, names: list[str]) -> dict[str, int]:
    """Stop the control loop's processes (SIGINT to all, then each by :meth:`NodeSet.stop`): the plant writes
    0 N and disables the motor on its way out."""
    for name in names:
        with contextlib.suppress(ProcessLookupError):
            nodes.signal(name, signal.SIGINT)
    return {name: nodes.stop(name) for name in names}
