"""The ``hopper`` command: one verb per job (sim, sweep, run, launch, bag, analyze, demo).

Each verb is a module of this package with ``register(subparsers)``, which adds its parser and sets
``func`` to a callable taking the parsed arguments and returning an exit code. Errors the user can
fix (bad parameters, missing files) are raised as :class:`UserError` or ``ParamError`` and printed
as one line, never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from hopper_msgs.params import ParamError

from ..system.processes import LaunchError

VERBS = ("sim", "sweep", "run", "launch", "report", "bag", "analyze", "demo", "bondgraph", "emulate")
"""Verb modules, in the order ``hopper --help`` lists them."""


class UserError(Exception):
    """An error caused by the user's input; printed as one line, exit code 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hopper", description="Impact-force control of a monopod hopper.")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="VERB")
    for verb in VERBS:
        importlib.import_module(f"{__name__}.{verb}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except (ParamError, UserError, LaunchError) as exc:
        print(f"hopper {_verb(argv)}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # at any moment, the verbs' imports included
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which has exited
        sys.stderr.close()
        return 0


def _verb(argv: list[str] | None) -> str:
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    return words[0] if words else ""


if __name__ == "__main__":
    sys.exit(main())
