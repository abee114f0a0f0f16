"""Bond graph data types: elements, junctions, bonds with power direction (Section 2, Fig. 1).

A graph is plain data. Every element has exactly one bond; a bond goes from ``tail`` to ``head``, the
direction of positive power (the half-arrow at the head). Constitutive laws (Fig. 1), with ``value``
a sympy expression in the graph's parameters and states:

* ``I``  inertance m:  dp/dt = e, f = p/m            (state p_NAME, a momentum)
* ``C``  stiffness k:  dq/dt = f, e = k q            (state q_NAME, a displacement)
* ``R``  resistance r: e = r f
* ``Se`` / ``Sf``: effort / flow source, ``value`` in parameters and inputs
* ``MSe`` / ``MSf``: modulated sources, ``value`` may also use bond variables ``e_ID``, ``f_ID`` and states
  (the activated bonds of Fig. 8: the effort amplifier mu_H and the sensed flows)

For I and C the signs above hold with the bond pointing into the element; a bond pointing out of it
flips the sign of the port variables (power is then counted outwards). The paper's switch
``swi(a, b)`` (1 for a >= b, else 0; Eq. 7-8, 25) may appear in any value.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

ELEMENT_TYPES = ("I", "C", "R", "Se", "Sf", "MSe", "MSf")
JUNCTION_TYPES = ("0", "1")
STORAGE = ("I", "C")
SOURCES = ("Se", "Sf", "MSe", "MSf")
FUNCTIONS = ("swi", "sin", "cos", "exp", "sqrt", "pi", "Abs")
"""Names an expression may use besides parameters, inputs, states, bond variables and ``t``."""
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
EXPR_CHARS = re.compile(r"^[A-Za-z0-9_\s+\-*/().,]*$")


class GraphError(ValueError):
    """A graph that cannot be used: bad file, unknown element type, dangling bond, bad expression."""


@dataclass(frozen=True)
class Element:
    """A one-port element. ``initial``: initial state of I (momentum) or C (displacement), an expression."""

    name: str
    type: str
    value: str
    initial: str | None = None
    label: str = ""
    at: tuple[float, float] | None = None

    @property
    def state(self) -> str | None:
        """Name of the energy variable: p_NAME for I, q_NAME for C, None otherwise."""
        if self.type == "I":
            return f"p_{self.name}"
        if self.type == "C":
            return f"q_{self.name}"
        return None


@dataclass(frozen=True)
class Junction:
    """A 0-junction (common effort, flows sum to zero) or 1-junction (common flow, efforts sum to zero)."""

    name: str
    type: str
    label: str = ""
    at: tuple[float, float] | None = None


@dataclass(frozen=True)
class Bond:
    """A power bond; positive power flows from ``tail`` to ``head``."""

    id: str
    tail: str
    head: str

    def other(self, node: str) -> str:
        return self.head if node == self.tail else self.tail

    def sign_at(self, node: str) -> int:
        """+1 if the bond points into ``node``, -1 if out of it (junction sums, Fig. 1)."""
        return 1 if node == self.head else -1


@dataclass(frozen=True)
class Port:
    """Where a transfer function is taken (Eq. 24): the elements on ``junction`` are replaced by an
    effort source ``effort``; ``output`` is the response; ``zero`` names parameters and inputs set to
    zero (the paper leaves out weights and the reference); every ``swi`` is set to ``switches``."""

    junction: str
    effort: str
    output: str
    zero: tuple[str, ...] = ()
    switches: int = 0


@dataclass(frozen=True)
class Graph:
    """A bond graph with its parameters (symbol -> dotted name in config/hopper.yaml) and inputs
    (symbol -> default expression in ``t`` and parameters, used by ``hopper bondgraph simulate``)."""

    name: str
    title: str
    parameters: dict[str, str]
    inputs: dict[str, str]
    elements: tuple[Element, ...]
    junctions: tuple[Junction, ...]
    bonds: tuple[Bond, ...]
    outputs: dict[str, str] = field(default_factory=dict)
    port: Port | None = None
    description: str = ""

    def node(self, name: str) -> Element | Junction:
        for n in (*self.elements, *self.junctions):
            if n.name == name:
                return n
        raise GraphError(f"graph {self.name!r}: no node {name!r}")

    def element(self, name: str) -> Element:
        n = self.node(name)
        if not isinstance(n, Element):
            raise GraphError(f"graph {self.name!r}: {name!r} is a junction, not an element")
        return n

    def bonds_of(self, name: str) -> list[Bond]:
        return [b for b in self.bonds if name in (b.tail, b.head)]

    def bond(self, bond_id: str) -> Bond:
        for b in self.bonds:
            if b.id == bond_id:
                return b
        raise GraphError(f"graph {self.name!r}: no bond {bond_id!r}")

    def storage(self) -> list[Element]:
        return [e for e in self.elements if e.type in STORAGE]

    def state_names(self) -> list[str]:
        return [e.state for e in self.storage() if e.state]

    def validate(self) -> Graph:
        """Structural checks; raises :class:`GraphError` naming the offending node, bond or name."""
        _check_structure(self)
        _check_expressions(self)
        return self


def _check_structure(g: Graph) -> None:
    names = [n.name for n in (*g.elements, *g.junctions)]
    for n in names:
        if not NAME.match(n):
            raise GraphError(f"graph {g.name!r}: bad node name {n!r} (letters, digits, _)")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise GraphError(f"graph {g.name!r}: duplicate node name(s) {', '.join(dup)}")
    for e in g.elements:
        if e.type not in ELEMENT_TYPES:
            raise GraphError(
                f"graph {g.name!r}: element {e.name!r} has unknown type {e.type!r} (one of {', '.join(ELEMENT_TYPES)})"
            )
    for j in g.junctions:
        if j.type not in JUNCTION_TYPES:
            raise GraphError(f"graph {g.name!r}: junction {j.name!r} has unknown type {j.type!r} (0 or 1)")
    ids = [b.id for b in g.bonds]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise GraphError(f"graph {g.name!r}: duplicate bond id(s) {', '.join(dup)}")
    known = set(names)
    for b in g.bonds:
        if not NAME.match(f"b{b.id}") or not re.match(r"^[A-Za-z0-9_]+$", b.id):
            raise GraphError(f"graph {g.name!r}: bad bond id {b.id!r} (letters, digits, _)")
        for end in (b.tail, b.head):
            if end not in known:
                raise GraphError(f"graph {g.name!r}: bond {b.id} connects to a missing node {end!r}")
        if b.tail == b.head:
            raise GraphError(f"graph {g.name!r}: bond {b.id} connects {b.tail!r} to itself")
    for e in g.elements:
        n = len(g.bonds_of(e.name))
        if n != 1:
            raise GraphError(f"graph {g.name!r}: element {e.name!r} has {n} bonds (a one-port needs exactly 1)")
    for j in g.junctions:
        if not g.bonds_of(j.name):
            raise GraphError(f"graph {g.name!r}: junction {j.name!r} has no bond")
    if g.port is not None and g.port.junction not in {j.name for j in g.junctions}:
        raise GraphError(f"graph {g.name!r}: port junction {g.port.junction!r} is not a junction")


def _check_expressions(g: Graph) -> None:
    params, inputs = set(g.parameters), set(g.inputs)
    states = set(g.state_names())
    bond_vars = {f"{x}_{b.id}" for b in g.bonds for x in ("e", "f")}
    clash = (params & inputs) | ((params | inputs) & (states | bond_vars))
    if clash:
        raise GraphError(f"graph {g.name!r}: name(s) used twice: {', '.join(sorted(clash))}")
    port_input = {g.port.effort} if g.port else set()
    base = params | inputs | set(FUNCTIONS) | port_input
    for sym in params | inputs:
        if not NAME.match(sym):
            raise GraphError(f"graph {g.name!r}: bad symbol name {sym!r}")
    for e in g.elements:
        allowed = base | states | (bond_vars if e.type in ("MSe", "MSf") else set())
        _check_names(g, f"element {e.name!r} value", e.value, allowed)
        if e.initial is not None:
            _check_names(g, f"element {e.name!r} initial", e.initial, params | set(FUNCTIONS))
    for name, text in g.inputs.items():
        _check_names(g, f"input {name!r}", text, params | set(FUNCTIONS) | {"t"})
    for name, text in g.outputs.items():
        _check_names(g, f"output {name!r}", text, base | states | bond_vars)
    if g.port is not None:
        _check_names(g, "port output", g.port.output, base | states | bond_vars)
        for z in g.port.zero:
            if z not in params | inputs:
                raise GraphError(f"graph {g.name!r}: port zero {z!r} is not a parameter or input")


def _check_names(g: Graph, where: str, text: str, allowed: set[str]) -> None:
    if not isinstance(text, str) or not text.strip():
        raise GraphError(f"graph {g.name!r}: {where} is empty")
    if not EXPR_CHARS.match(text):
        raise GraphError(f"graph {g.name!r}: {where} {text!r}: only names, numbers, + - * / ** ( ) , allowed")
    unknown = sorted({w for w in IDENT.findall(re.sub(r"\d+\.?\d*[eE][-+]?\d+", "0", text)) if w not in allowed})
    if unknown:
        raise GraphError(f"graph {g.name!r}: {where} {text!r} uses unknown name(s) {', '.join(unknown)}")
