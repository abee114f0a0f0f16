"""Reader and writer of the bond graph YAML format (documented in docs/bondgraph.md).

```yaml
name: fig3_ball
title: "Fig. 3: ball-ground impact"
parameters: {m: ball.m, k: ball.k, b: ball.b, h: ball.h, g: scenario.g}   # symbol: config name
inputs: {}                        # symbol: default expression in t and parameters
junctions:
  - {name: v_ball, type: 1}
elements:
  - {name: gravity, type: Se, value: -m*g}
  - {name: ball, type: I, value: m, initial: 0}
  - {name: ground, type: C, value: k*swi(0, q_ground), initial: h}
bonds:
  - {id: 1, from: gravity, to: v_ball}      # positive power from -> to
outputs: {F: -(e_3 + e_4)}
```
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .model import Bond, Element, Graph, GraphError, Junction, Port

TOP_KEYS = {"name", "title", "description", "parameters", "inputs", "junctions", "elements", "bonds", "outputs", "port"}
ELEMENT_KEYS = {"name", "type", "value", "initial", "label", "at"}
JUNCTION_KEYS = {"name", "type", "label", "at"}
BOND_KEYS = {"id", "from", "to"}
PORT_KEYS = {"junction", "effort", "output", "zero", "switches"}


def read_graph(path: str | Path) -> Graph:
    """Read and validate a graph file; every problem is a one-line :class:`GraphError`."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise GraphError(f"cannot read {path}: {exc.strerror or exc}") from None
    return loads(text, source=str(path))


def loads(text: str, source: str = "<string>") -> Graph:
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise GraphError(f"{source}: not valid YAML{where}: {getattr(exc, 'problem', None) or exc}") from None
    if not isinstance(doc, dict):
        raise GraphError(f"{source}: a graph file is a YAML mapping (name, elements, junctions, bonds, ...)")
    return from_dict(doc, source)


def from_dict(doc: dict[str, Any], source: str = "<dict>") -> Graph:
    _keys(doc, TOP_KEYS, source)
    for key in ("name", "elements", "bonds"):
        if key not in doc:
            raise GraphError(f"{source}: missing key {key!r}")
    name = _str(doc["name"], f"{source}: name")
    elements = tuple(_element(d, source) for d in _list(doc["elements"], f"{source}: elements"))
    junctions = tuple(_junction(d, source) for d in _list(doc.get("junctions") or [], f"{source}: junctions"))
    bonds = tuple(_bond(d, source) for d in _list(doc["bonds"], f"{source}: bonds"))
    port = _port(doc["port"], source) if doc.get("port") is not None else None
    graph = Graph(
        name=name,
        title=str(doc.get("title", name)),
        parameters=_str_map(doc.get("parameters") or {}, f"{source}: parameters"),
        inputs=_str_map(doc.get("inputs") or {}, f"{source}: inputs"),
        elements=elements,
        junctions=junctions,
        bonds=bonds,
        outputs=_str_map(doc.get("outputs") or {}, f"{source}: outputs"),
        port=port,
        description=str(doc.get("description", "")),
    )
    try:
        return graph.validate()
    except GraphError as exc:
        raise GraphError(f"{source}: {exc}") from None


def to_dict(graph: Graph) -> dict[str, Any]:
    """The YAML document of ``graph`` (``from_dict(to_dict(g)) == g``)."""
    doc: dict[str, Any] = {"name": graph.name, "title": graph.title}
    if graph.description:
        doc["description"] = graph.description
    doc["parameters"] = dict(graph.parameters)
    doc["inputs"] = dict(graph.inputs)
    doc["junctions"] = [
        _compact({"name": j.name, "type": j.type, "label": j.label, "at": j.at}) for j in graph.junctions
    ]
    doc["elements"] = [
        _compact({"name": e.name, "type": e.type, "value": e.value, "initial": e.initial, "label": e.label, "at": e.at})
        for e in graph.elements
    ]
    doc["bonds"] = [{"id": b.id, "from": b.tail, "to": b.head} for b in graph.bonds]
    if graph.outputs:
        doc["outputs"] = dict(graph.outputs)
    if graph.port is not None:
        p = graph.port
        doc["port"] = {"junction": p.junction, "effort": p.effort, "output": p.output, "zero": list(p.zero),
                       "switches": p.switches}
    return doc


def dumps(graph: Graph) -> str:
    return yaml.safe_dump(to_dict(graph), sort_keys=False, default_flow_style=None, width=120)


def write_graph(graph: Graph, path: str | Path) -> None:
    Path(path).write_text(dumps(graph))


def _compact(d: dict[str, Any]) -> dict[str, Any]:
    out = {k: v for k, v in d.items() if v not in (None, "")}
    if "at" in out:
        out["at"] = [float(x) for x in out["at"]]
    return out


def _keys(d: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        names = ", ".join(map(str, extra))
        raise GraphError(f"{where}: unknown key(s) {names} (allowed: {', '.join(sorted(allowed))})")


def _list(x: Any, where: str) -> list:
    if not isinstance(x, list):
        raise GraphError(f"{where}: expected a list")
    return x


def _str(x: Any, where: str) -> str:
    if isinstance(x, bool) or not isinstance(x, str | int | float):
        raise GraphError(f"{where}: expected a string, got {x!r}")
    return str(x)


def _str_map(x: Any, where: str) -> dict[str, str]:
    if not isinstance(x, dict):
        raise GraphError(f"{where}: expected a mapping")
    return {str(k): _str(v, f"{where}.{k}") for k, v in x.items()}


def _at(x: Any, where: str) -> tuple[float, float] | None:
    if x is None:
        return None
    if not (isinstance(x, list) and len(x) == 2 and all(isinstance(v, int | float) for v in x)):
        raise GraphError(f"{where}: 'at' must be [x, y]")
    return (float(x[0]), float(x[1]))


def _node_dict(d: Any, allowed: set[str], where: str) -> dict:
    if not isinstance(d, dict):
        raise GraphError(f"{where}: expected a mapping, got {d!r}")
    _keys(d, allowed, where)
    for key in ("name", "type"):
        if key not in d:
            raise GraphError(f"{where}: missing key {key!r}")
    return d


def _element(d: Any, source: str) -> Element:
    d = _node_dict(d, ELEMENT_KEYS, f"{source}: element {d.get('name', '?') if isinstance(d, dict) else d!r}")
    where = f"{source}: element {d['name']!r}"
    if "value" not in d:
        raise GraphError(f"{where}: missing key 'value'")
    initial = d.get("initial")
    return Element(
        name=_str(d["name"], where),
        type=_str(d["type"], where),
        value=_str(d["value"], f"{where} value"),
        initial=None if initial is None else _str(initial, f"{where} initial"),
        label=str(d.get("label", "")),
        at=_at(d.get("at"), where),
    )


def _junction(d: Any, source: str) -> Junction:
    d = _node_dict(d, JUNCTION_KEYS, f"{source}: junction {d.get('name', '?') if isinstance(d, dict) else d!r}")
    where = f"{source}: junction {d['name']!r}"
    return Junction(_str(d["name"], where), _str(d["type"], where), str(d.get("label", "")), _at(d.get("at"), where))


def _bond(d: Any, source: str) -> Bond:
    if not isinstance(d, dict):
        raise GraphError(f"{source}: bond {d!r}: expected a mapping with id, from, to")
    where = f"{source}: bond {d.get('id', '?')}"
    _keys(d, BOND_KEYS, where)
    for key in BOND_KEYS:
        if key not in d:
            raise GraphError(f"{where}: missing key {key!r}")
    return Bond(_str(d["id"], where), _str(d["from"], where), _str(d["to"], where))


def _port(d: Any, source: str) -> Port:
    if not isinstance(d, dict):
        raise GraphError(f"{source}: port: expected a mapping")
    _keys(d, PORT_KEYS, f"{source}: port")
    for key in ("junction", "effort", "output"):
        if key not in d:
            raise GraphError(f"{source}: port: missing key {key!r}")
    zero = d.get("zero") or []
    if not isinstance(zero, list):
        raise GraphError(f"{source}: port: zero must be a list")
    switches = d.get("switches", 0)
    if switches not in (0, 1):
        raise GraphError(f"{source}: port: switches must be 0 or 1")
    return Port(str(d["junction"]), str(d["effort"]), str(d["output"]), tuple(str(z) for z in zero), int(switches))
