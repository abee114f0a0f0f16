"""Argument helpers shared by the verbs: the params file, ``--set``, and options that are parameters.

An option that sets one parameter (``--mode`` for ``controller.mode``) is declared with
:func:`add_param_option`: its choices, type and help come from the parameter model, and
:func:`config_from_args` turns it into an assignment, applied before the user's ``--set``s.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path
from typing import Any

from hopper_msgs.params import spec_of

from ..config import DEFAULT_PARAMS_FILE, GROUPS, RunConfig, load_config
from . import UserError

PARAM_OPTIONS = "param_options"
"""Namespace attribute: ``[(dest, dotted name), ...]`` of the options declared by :func:`add_param_option`."""
_TYPES = {"float": float, "int": int, "str": str}


def parameter_field(name: str) -> dataclasses.Field:
    """The dataclass field of a dotted parameter name (``controller.mode``)."""
    group, _, field = name.partition(".")
    for f in dataclasses.fields(GROUPS[group]):  # type: ignore[arg-type]
        if f.name == field:
            return f
    raise KeyError(name)


def add_param_option(parser: argparse.ArgumentParser, flag: str, name: str, help: str | None = None, **kw: Any) -> None:
    """``flag`` sets parameter ``name``; type, choices and help from the model unless given."""
    field = parameter_field(name)
    spec = spec_of(field)
    kind = field.type if isinstance(field.type, str) else field.type.__name__
    if spec.choices and "choices" not in kw:
        kw["choices"] = spec.choices
    kw.setdefault("type", _TYPES.get(kind, str))
    dest = flag.lstrip("-").replace("-", "_")
    text = help or f"{name}: {spec.description[0].lower()}{spec.description[1:]}"
    parser.add_argument(flag, dest=dest, help=f"{text} (default: from the params)", **kw)
    options = parser.get_default(PARAM_OPTIONS) or []
    parser.set_defaults(**{PARAM_OPTIONS: [*options, (dest, name)]})


def add_param_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--params",
        metavar="FILE",
        default=None,
        help=f"ROS 2 params file (default: {DEFAULT_PARAMS_FILE})",
    )
    parser.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        dest="assignments",
        help="override one parameter, names as in the YAML (e.g. --set alpha.f_lim=80); repeatable",
    )


def option_assignments(args: argparse.Namespace) -> dict[str, Any]:
    """``{dotted name: value}`` of the parameter options given on the command line."""
    out = {}
    for dest, name in getattr(args, PARAM_OPTIONS, None) or []:
        value = getattr(args, dest, None)
        if value is not None:
            out[name] = value
    return out


def config_from_args(args: argparse.Namespace, extra: dict[str, Any] | None = None) -> RunConfig:
    """Defaults, the params file, ``extra`` and the parameter options, then the ``--set``s."""
    params = args.params if args.params is not None else (DEFAULT_PARAMS_FILE if DEFAULT_PARAMS_FILE.exists() else None)
    return load_config(params, args.assignments, {**(extra or {}), **option_assignments(args)})


def output_path(path: str | Path, what: str, directory: bool = False) -> Path:
    """``path`` as a place to write ``what`` to, checked before any work is done: a file's folder must
    exist and be writable and the file must not be a folder; a folder (``directory``) is created if its
    parent exists. Otherwise a one-line :class:`UserError` (exit 2), never a traceback from a writer."""
    path = Path(path)
    parent = path.parent
    if directory and path.exists() and not path.is_dir():
        raise UserError(f"{what}: {path} exists and is not a directory")
    if not directory and path.is_dir():
        raise UserError(f"{what}: {path} is a directory")
    if not parent.is_dir():
        raise UserError(f"{what}: {parent} does not exist (create it first)")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UserError(f"{what}: {path if path.exists() else parent} is not writable")
    if directory:
        path.mkdir(exist_ok=True)
    return path


def write_json(path: str | Path, doc: dict) -> None:
    path = output_path(path, "--metrics-json")
    try:
        path.write_text(json.dumps(doc, indent=2, default=float) + "\n")
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc.strerror}") from None
