"""Transfer functions of a derived graph at a port: the admittance Y_rob(s) of Eq. 24 from Fig. 8.

:func:`open_port` replaces whatever the graph connects at the port junction (the ground) by an effort
source E_env (Eq. 24: "the input effort E_env(s), force input from the ground to the toe"). With every
swi fixed and the named parameters and inputs set to zero (the paper leaves out the weights and the
reference), the state equations are linear, x' = A x + B0 u + B1 u', so every bond variable
v = C x + D0 u + D1 u' has the transfer function (C (sI - A)^-1 (B0 + s B1) + D0 + s D1) U(s)
(zero initial state).
"""

from __future__ import annotations

from dataclasses import replace

import sympy as sp

from .equations import derive, mode, rate
from .model import Bond, Element, Graph, GraphError

S = sp.Symbol("s")


def open_port(graph: Graph) -> Graph:
    """``graph`` with the elements at ``graph.port.junction`` replaced by ``Se: <port.effort>``."""
    port = graph.port
    if port is None:
        raise GraphError(f"graph {graph.name!r} has no port")
    at_port = {b.other(port.junction) for b in graph.bonds_of(port.junction)}
    removed = {e.name for e in graph.elements if e.name in at_port}
    source = Element(name=f"{port.effort}_source", type="Se", value=port.effort, label=f"Se: {port.effort}")
    elements = (*(e for e in graph.elements if e.name not in removed), source)
    bonds = tuple(b for b in graph.bonds if b.tail not in removed and b.head not in removed)
    bonds += (Bond(id="env", tail=source.name, head=port.junction),)
    inputs = dict(graph.inputs) | {port.effort: "0"}
    return replace(graph, name=f"{graph.name}_port", elements=elements, bonds=bonds, inputs=inputs, outputs={},
                   port=None).validate()


class PortModel:
    """The linear port equations; :meth:`tf` gives the transfer function of a bond variable per unit
    port effort (computed on demand, cached)."""

    def __init__(self, graph: Graph):
        port = graph.port
        if port is None:
            raise GraphError(f"graph {graph.name!r} has no port")
        self.graph = graph
        self.eqs = eqs = mode(derive(open_port(graph)), port.switches)
        self.effort = u = eqs.inputs[port.effort]
        nil = sp.S.Zero
        zero = {eqs.names[z]: nil for z in port.zero}
        for other in eqs.inputs.values():
            if other != u:
                zero |= {other: nil, rate(other): nil}
        self._zero = zero
        states = list(eqs.states)
        rhs = sp.Matrix([sp.expand(r.xreplace(zero)) for r in eqs.rhs])
        self._vars = {f"e_{k}": sp.expand(v.xreplace(zero)) for k, v in eqs.effort.items()}
        self._vars |= {f"f_{k}": sp.expand(v.xreplace(zero)) for k, v in eqs.flow.items()}
        keep = _relevant(rhs, states, list(self._vars.values()))
        idx = [i for i, s in enumerate(states) if s in keep]
        self.states = sp.Matrix([states[i] for i in idx])
        rhs_k = sp.Matrix([rhs[i] for i in idx])
        self.a = rhs_k.jacobian(self.states)
        self.b = rhs_k.diff(u) + S * rhs_k.diff(rate(u))
        self._resolvent = (S * sp.eye(len(idx)) - self.a).LUsolve(self.b).applyfunc(lambda e: sp.cancel(sp.together(e)))
        self._tf: dict[str, sp.Expr] = {}

    def tf(self, name: str) -> sp.Expr:
        """Transfer function of ``e_ID`` / ``f_ID`` from the port effort (zero initial state)."""
        if name not in self._tf:
            if name not in self._vars:
                raise GraphError(f"graph {self.graph.name!r}: no bond variable {name!r}")
            v = self._vars[name]
            c = sp.Matrix([[sp.diff(v, x) for x in self.states]])
            d = sp.diff(v, self.effort) + S * sp.diff(v, rate(self.effort))
            self._tf[name] = sp.cancel(sp.together((c * self._resolvent)[0, 0] + d))
        return self._tf[name]

    def __getitem__(self, name: str) -> sp.Expr:
        return self.tf(name)


def port_model(graph: Graph) -> PortModel:
    """The port model of ``graph`` (Eq. 13-24 for Fig. 8)."""
    return PortModel(graph)


def _relevant(rhs: sp.Matrix, states: list[sp.Symbol], outputs: list[sp.Expr]) -> set[sp.Symbol]:
    """States that any output depends on, directly or through the dynamics (the rest are decoupled)."""
    keep = set().union(*(o.free_symbols for o in outputs)) & set(states)
    while True:
        more = set().union(*(rhs[states.index(s)].free_symbols for s in keep)) & set(states)
        if more <= keep:
            return keep
        keep |= more


def admittance(graph: Graph) -> sp.Expr:
    """Y(s) = port output / port effort (Eq. 24: F_14 / E_12)."""
    return port_model(graph).tf(graph.port.output)
