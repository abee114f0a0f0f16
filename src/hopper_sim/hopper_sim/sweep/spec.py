"""What a parameter study runs: a base configuration, grid axes and sampled ranges, as data.

Names are the dotted parameter names of ``config/hopper.yaml`` (``scenario.drop_height``,
``alpha.f_lim``, ...). The points of a study are the cartesian product of the grid axes (first axis
slowest), each combined with every sample of the sampled ranges (random or Latin hypercube, seeded),
in a fixed order: point ``i`` is the same run whenever the same spec is expanded (resume relies on it).
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml

from hopper_msgs.params import ParamError, iter_specs

from ..config import GROUPS, RunConfig

SAMPLING_METHODS = ("lhs", "random")
SPEC_VERSION = 1


def param_kind(name: str) -> str:
    """Type name of a parameter (``float``, ``int``, ``bool``, ``str``); unknown names are a ParamError."""
    group = GROUPS.get(name.partition(".")[0])
    for key, f, _ in iter_specs(group) if group is not None else ():
        if key == name:
            return f.type if isinstance(f.type, str) else f.type.__name__
    known = [key for g in GROUPS.values() for key, _, _ in iter_specs(g)]
    close = difflib.get_close_matches(name, known, n=1)
    raise ParamError(f"unknown parameter '{name}'" + (f" (did you mean '{close[0]}'?)" if close else ""))


def _as_kind(name: str, kind: str, value: float) -> Any:
    """A numeric axis value as the parameter's type: ints must be integral."""
    if kind == "int":
        if not float(value).is_integer():
            raise ParamError(f"parameter '{name}' is an integer; {value:g} is not")
        return int(value)
    return float(value)


@dataclass(frozen=True)
class Axis:
    """One grid axis: a parameter and its values (``scale`` 'lin', 'log' or 'list', for the maps)."""

    name: str
    values: tuple[Any, ...]
    scale: str = "list"


@dataclass(frozen=True)
class Range:
    """One sampled parameter: uniform on [lo, hi], or log-uniform (``log``)."""

    name: str
    lo: float
    hi: float
    log: bool = False


@dataclass(frozen=True)
class Sampling:
    """Random or Latin-hypercube samples of ``ranges`` (``n`` points, ``seed``)."""

    method: str
    n: int
    seed: int
    ranges: tuple[Range, ...]


@dataclass(frozen=True)
class StudySpec:
    """A parameter study: every point is ``base`` with the point's values set."""

    base: Mapping[str, Any]
    """Flat dotted parameters every run starts from (RunConfig.as_dict of --params/--set)."""
    axes: tuple[Axis, ...] = ()
    sampling: Sampling | None = None
    extra_columns: tuple[str, ...] = field(default=())
    """Columns of an ``extra`` function of :func:`hopper_sim.sweep.run_study` (API only)."""

    def names(self) -> list[str]:
        """The varied parameters, in column order."""
        out = [a.name for a in self.axes]
        if self.sampling:
            out += [r.name for r in self.sampling.ranges if r.name not in out]
        return out

    def points(self) -> list[dict[str, Any]]:
        """The values of every point, in run order."""
        grid = [dict(zip([a.name for a in self.axes], combo, strict=True))
                for combo in itertools.product(*(a.values for a in self.axes))]
        if self.sampling is None:
            return grid
        samples = sample_points(self.sampling)
        return [g | s for g in grid for s in samples]

    def base_config(self) -> RunConfig:
        return RunConfig().with_values(dict(self.base))

    def to_json(self) -> dict[str, Any]:
        doc = dataclasses.asdict(self)
        doc["base"] = dict(self.base)
        return {"version": SPEC_VERSION, **doc}


def sample_points(s: Sampling) -> list[dict[str, Any]]:
    """``s.n`` points: Latin hypercube (one sample per stratum and dimension, strata shuffled) or
    independent uniform samples, from numpy's PCG64 seeded with ``s.seed``."""
    rng = np.random.Generator(np.random.PCG64(s.seed))
    d = len(s.ranges)
    if s.method == "lhs":
        strata = rng.permuted(np.tile(np.arange(s.n), (d, 1)), axis=1).T
        u = (strata + rng.random((s.n, d))) / s.n
    else:
        u = rng.random((s.n, d))
    points = []
    for row in u:
        point = {}
        for r, x in zip(s.ranges, row, strict=True):
            if r.log:
                value = math.exp(math.log(r.lo) + x * (math.log(r.hi) - math.log(r.lo)))
            else:
                value = r.lo + x * (r.hi - r.lo)
            kind = param_kind(r.name)
            point[r.name] = int(round(value)) if kind == "int" else float(value)
        points.append(point)
    return points


# --- command-line syntax -------------------------------------------------------------------------


def _number(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParamError(f"{what}: {text!r} is not a number") from None


def parse_axis(text: str) -> Axis:
    """``name=lo:hi:n`` (linear), ``name=log:lo:hi:n`` (geometric) or ``name=a,b,c`` (a list)."""
    name, sep, body = text.partition("=")
    name = name.strip()
    if not sep or not name or not body.strip():
        raise ParamError(f"--grid expects name=lo:hi:n, name=log:lo:hi:n or name=a,b,c; got {text!r}")
    kind = param_kind(name)
    what = f"--grid {name}"
    if ":" not in body:
        values = tuple(_list_value(name, kind, item) for item in body.split(","))
        return Axis(name, values, "list")
    parts = body.split(":")
    log = parts[0].strip() == "log"
    if log:
        parts = parts[1:]
    if len(parts) != 3:
        raise ParamError(f"{what}: expected {'log:' if log else ''}lo:hi:n, got {body!r}")
    lo, hi = _number(parts[0], what), _number(parts[1], what)
    try:
        n = int(parts[2])
    except ValueError:
        raise ParamError(f"{what}: the number of values must be an integer, got {parts[2]!r}") from None
    if n < 1:
        raise ParamError(f"{what}: the number of values must be >= 1, got {n}")
    if kind not in ("float", "int"):
        raise ParamError(f"{what}: a {kind} parameter takes a list (a,b,c), not a range")
    if log:
        if lo <= 0.0 or hi <= 0.0:
            raise ParamError(f"{what}: log spacing needs lo, hi > 0")
        raw = np.geomspace(lo, hi, n)
    else:
        raw = np.linspace(lo, hi, n)
    return Axis(name, tuple(_as_kind(name, kind, float(x)) for x in raw), "log" if log else "lin")


def _list_value(name: str, kind: str, item: str) -> Any:
    item = item.strip()
    if not item:
        raise ParamError(f"--grid {name}: empty value in the list")
    try:
        value = yaml.safe_load(item)
    except yaml.YAMLError:
        value = item
    if kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    return value


def parse_range(text: str) -> Range:
    """``name=lo:hi`` (uniform) or ``name=log:lo:hi`` (log-uniform)."""
    name, sep, body = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParamError(f"--range expects name=lo:hi or name=log:lo:hi; got {text!r}")
    kind = param_kind(name)
    parts = body.split(":")
    log = parts[0].strip() == "log"
    if log:
        parts = parts[1:]
    what = f"--range {name}"
    if len(parts) != 2:
        raise ParamError(f"{what}: expected {'log:' if log else ''}lo:hi, got {body!r}")
    if kind not in ("float", "int"):
        raise ParamError(f"{what}: only numeric parameters can be sampled ({name} is a {kind})")
    lo, hi = _number(parts[0], what), _number(parts[1], what)
    if not lo <= hi:
        raise ParamError(f"{what}: lo must not exceed hi")
    if log and lo <= 0.0:
        raise ParamError(f"{what}: log sampling needs lo > 0")
    return Range(name, lo, hi, log)


def parse_sampling(text: str, seed: int, ranges: Sequence[Range]) -> Sampling:
    """``lhs:N`` or ``random:N`` over ``ranges``."""
    method, sep, count = text.partition(":")
    if not sep or method not in SAMPLING_METHODS:
        raise ParamError(f"--sample expects lhs:N or random:N, got {text!r}")
    try:
        n = int(count)
    except ValueError:
        raise ParamError(f"--sample {method}: N must be an integer, got {count!r}") from None
    if n < 1:
        raise ParamError(f"--sample {method}: N must be >= 1")
    if not ranges:
        raise ParamError("--sample needs at least one --range name=lo:hi")
    return Sampling(method, n, seed, tuple(ranges))


def build_spec(
    base: RunConfig,
    grid: Iterable[str] = (),
    sample: str | None = None,
    ranges: Iterable[str] = (),
    seed: int = 0,
) -> StudySpec:
    """A spec from the command-line forms (``--grid``, ``--sample``, ``--range``, ``--seed``)."""
    axes = tuple(parse_axis(g) for g in grid)
    parsed = [parse_range(r) for r in ranges]
    if parsed and sample is None:
        raise ParamError("--range needs --sample lhs:N or random:N")
    sampling = parse_sampling(sample, seed, parsed) if sample is not None else None
    names = [a.name for a in axes] + [r.name for r in parsed]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ParamError(f"parameter varied twice: {', '.join(dup)}")
    if not axes and sampling is None:
        raise ParamError("nothing to vary: give --grid name=... and/or --sample with --range")
    return StudySpec(base=base.as_dict(), axes=axes, sampling=sampling)
