"""``hopper run <package> <executable> [--ros-args ...]``: one node, as ``ros2 run`` would start it."""

from __future__ import annotations

import argparse
import importlib
import sys

from ..system.processes import LaunchError, executable_target
from . import UserError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run one node (like ros2 run), e.g. hopper run hopper_sim plant --ros-args ...")
    p.add_argument("package", help="hopper_sim or hopper_controller")
    p.add_argument("executable", help="plant, impedance_controller, reference, ...")
    p.add_argument("args", nargs=argparse.REMAINDER, help="passed to the node (--ros-args -p name:=value ...)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        target = executable_target(args.package, args.executable)
    except LaunchError as exc:
        raise UserError(str(exc)) from None
    module, _, func = target.partition(":")
    main = getattr(importlib.import_module(module), func)
    return int(main([f"{args.package}/{args.executable}", *args.args]) or 0)


if __name__ == "__main__":
    sys.exit(run(argparse.Namespace(package=sys.argv[1], executable=sys.argv[2], args=sys.argv[3:])))
