"""Argument helpers shared by the verbs (parameter file and ``--set`` overrides)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..config import DEFAULT_PARAMS_FILE, RunConfig, load_config


def add_param_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--params",
        metavar="FILE",
        default=None,
        help=f"ROS 2 params file (default: {DEFAULT_PARAMS_FILE.relative_to(DEFAULT_PARAMS_FILE.parents[1])})",
    )
    parser.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        dest="assignments",
        help="override one parameter, names as in the YAML (e.g. --set alpha.f_lim=80); repeatable",
    )


def config_from_args(args: argparse.Namespace, extra: list[str] | None = None) -> RunConfig:
    params = args.params if args.params is not None else (DEFAULT_PARAMS_FILE if DEFAULT_PARAMS_FILE.exists() else None)
    return load_config(params, [*(extra or []), *args.assignments])


def write_json(path: str | Path, doc: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2, default=float) + "\n")
