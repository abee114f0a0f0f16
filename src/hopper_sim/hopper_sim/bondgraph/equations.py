"""Symbolic state equations of a causal bond graph (sympy), with the paper's ``swi`` switch.

Following the causal strokes (:mod:`.causality`), every bond variable is expressed in the states
(p of integral-causal I, q of integral-causal C), the inputs and, where an element is in derivative
causality, the time derivatives of the states: that element's effort (I) is m d(f)/dt with f
computed from the graph, so d/dt is taken by the chain rule over the states and inputs, and the
resulting implicit equations are linear in the state derivatives and solved for them. Algebraic
loops (a variable needed to compute itself, e.g. through an activated bond) are solved the same
way. Switched parameters (``swi``, Eq. 7-8) are kept symbolic; :func:`mode` fixes them to 0 or 1
(a contact mode), since swi is piecewise constant its time derivative is taken as zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .causality import Causality, assign_causality
from .model import Element, Graph, GraphError, Junction


class swi(sp.Function):
    """swi(a, b) = 1 for a >= b, 0 for a < b (Eq. 7-8: swi(0, y_r) = 1 for 0 >= y_r; Eq. 25)."""

    nargs = 2

    @classmethod
    def eval(cls, a, b):
        d = sp.sympify(a) - sp.sympify(b)
        if d.is_number and d.is_real:
            return sp.Integer(1) if d >= 0 else sp.Integer(0)
        return None

    def fdiff(self, argindex=1):
        return sp.Integer(0)


FUNCTIONS = {"swi": swi, "sin": sp.sin, "cos": sp.cos, "exp": sp.exp, "sqrt": sp.sqrt, "pi": sp.pi, "Abs": sp.Abs}


def rate(sym: sp.Symbol) -> sp.Symbol:
    """The symbol of an input's time derivative (``f_ref`` -> ``f_ref_dot``)."""
    return sp.Symbol(f"{sym.name}_dot")


def parse(text: str, names: dict[str, object]) -> sp.Expr:
    """Parse an expression of a graph file (its names were validated by :meth:`Graph.validate`)."""
    try:
        return sp.sympify(sp.parse_expr(text, local_dict=dict(names), global_dict={"__builtins__": {}, **_GLOBALS}))
    except (SyntaxError, TypeError, ValueError, sp.SympifyError) as exc:
        raise GraphError(f"cannot parse expression {text!r}: {exc}") from None


_GLOBALS = {name: getattr(sp, name) for name in ("Integer", "Float", "Rational", "Symbol")}


@dataclass(frozen=True)
class StateEquations:
    """dx/dt = rhs(x, u, du/dt) of a graph, and every bond variable in the same terms."""

    graph: Graph
    causality: Causality
    states: tuple[sp.Symbol, ...]
    rhs: tuple[sp.Expr, ...]
    parameters: dict[str, sp.Symbol]
    inputs: dict[str, sp.Symbol]
    effort: dict[str, sp.Expr]
    flow: dict[str, sp.Expr]
    outputs: dict[str, sp.Expr] = field(default_factory=dict)

    @property
    def names(self) -> dict[str, object]:
        """Every symbol by name (parameters, inputs, states, functions)."""
        return {**FUNCTIONS, **self.parameters, **self.inputs, **{s.name: s for s in self.states}}

    def symbol(self, name: str) -> sp.Symbol:
        return self.names[name]  # type: ignore[return-value]

    def switches(self) -> list[sp.Expr]:
        """The distinct swi(...) terms of the equations and outputs, sorted by their text."""
        atoms = set()
        for e in (*self.rhs, *self.outputs.values()):
            atoms |= e.atoms(swi)
        return sorted(atoms, key=str)

    def as_dict(self) -> dict[sp.Symbol, sp.Expr]:
        return dict(zip(self.states, self.rhs, strict=True))


def derive(graph: Graph, causality: Causality | None = None) -> StateEquations:
    """State equations of ``graph``; conflicts in the causality are a :class:`GraphError`."""
    causality = assign_causality(graph) if causality is None else causality
    if causality.conflicts:
        raise GraphError(f"graph {graph.name!r}: causal conflict: {'; '.join(causality.conflicts)}")
    return _Deriver(graph, causality).run()


def mode(eqs: StateEquations, values: dict[sp.Expr, int] | int) -> StateEquations:
    """The equations with every swi term fixed (a dict swi-term -> 0/1, or one value for all)."""
    sw = eqs.switches()
    table = {s: values for s in sw} if isinstance(values, int) else dict(values)
    sub = lambda e: sp.expand(e.xreplace(table))  # noqa: E731
    return StateEquations(
        eqs.graph,
        eqs.causality,
        eqs.states,
        tuple(sub(e) for e in eqs.rhs),
        eqs.parameters,
        eqs.inputs,
        {k: sub(v) for k, v in eqs.effort.items()},
        {k: sub(v) for k, v in eqs.flow.items()},
        {k: sub(v) for k, v in eqs.outputs.items()},
    )


class _Deriver:
    def __init__(self, graph: Graph, causality: Causality):
        self.g = graph
        self.c = causality
        self.params = {n: sp.Symbol(n) for n in graph.parameters}
        self.inputs = {n: sp.Symbol(n) for n in graph.inputs}
        self.integral = [e for e in graph.storage() if e.name not in causality.derivative]
        self.states = [sp.Symbol(e.state) for e in self.integral]
        self.dx = {s: sp.Symbol(f"__d_{s.name}") for s in self.states}
        self.names: dict[str, object] = {**FUNCTIONS, **self.params, **self.inputs}
        self.names.update({e.state: sp.Symbol(e.state) for e in graph.storage()})
        self.memo: dict[tuple[str, str], sp.Expr] = {}
        self.active: set[tuple[str, str]] = set()
        self.loops: dict[tuple[str, str], sp.Symbol] = {}

    # --- bond variables ------------------------------------------------------------------------

    def var(self, kind: str, bond_id: str) -> sp.Expr:
        key = (kind, bond_id)
        if key in self.memo:
            return self.memo[key]
        if key in self.active:  # algebraic loop: a placeholder, solved when the outer call returns
            return self.loops.setdefault(key, sp.Symbol(f"__loop_{kind}_{bond_id}"))
        self.active.add(key)
        value = self._effort(bond_id) if kind == "e" else self._flow(bond_id)
        self.active.discard(key)
        if key in self.loops:
            ph = self.loops.pop(key)
            sol = sp.solve(sp.Eq(ph, value), ph, dict=True)
            if len(sol) != 1:
                raise GraphError(f"graph {self.g.name!r}: algebraic loop through {kind}_{bond_id}: no unique solution")
            value = sol[0][ph]
            self.memo = {k: v.xreplace({ph: value}) for k, v in self.memo.items()}
        self.memo[key] = value
        return value

    def _sender(self, bond_id: str):
        b = self.g.bond(bond_id)
        return self.g.node(b.other(self.c.receiver[bond_id]))

    def _receiver(self, bond_id: str):
        return self.g.node(self.c.receiver[bond_id])

    def _effort(self, bond_id: str) -> sp.Expr:
        n = self._sender(bond_id)
        if isinstance(n, Junction):
            return self._junction_effort(n, bond_id)
        s = self.g.bond(bond_id).sign_at(n.name)
        if n.type in ("Se", "MSe"):
            return self.value(n)
        if n.type == "C":  # integral causality: e = k q
            return s * self.value(n) * self.names[n.state]
        if n.type == "I":  # derivative causality: e = d(p)/dt with p = m f
            return s * self.ddt(self.value(n) * s * self.var("f", bond_id))
        if n.type == "R":  # resistance causality
            return self.value(n) * self.var("f", bond_id)
        raise GraphError(f"graph {self.g.name!r}: {n.type} element {n.name!r} cannot impose effort")

    def _flow(self, bond_id: str) -> sp.Expr:
        n = self._receiver(bond_id)
        if isinstance(n, Junction):
            return self._junction_flow(n, bond_id)
        s = self.g.bond(bond_id).sign_at(n.name)
        if n.type in ("Sf", "MSf"):
            return self.value(n)
        if n.type == "I":  # integral causality: f = p / m
            return s * self.names[n.state] / self.value(n)
        if n.type == "C":  # derivative causality: f = d(q)/dt with q = e / k
            return s * self.ddt(s * self.var("e", bond_id) / self.value(n))
        if n.type == "R":  # conductance causality
            return self.var("e", bond_id) / self.value(n)
        raise GraphError(f"graph {self.g.name!r}: {n.type} element {n.name!r} cannot impose flow")

    def _junction_effort(self, j: Junction, bond_id: str) -> sp.Expr:
        if j.type == "0":
            return self.var("e", self.c.strong_bond(self.g, j))
        return self._balance(j, bond_id, "e")

    def _junction_flow(self, j: Junction, bond_id: str) -> sp.Expr:
        if j.type == "1":
            return self.var("f", self.c.strong_bond(self.g, j))
        return self._balance(j, bond_id, "f")

    def _balance(self, j: Junction, bond_id: str, kind: str) -> sp.Expr:
        """Sum rule (efforts at a 1, flows at a 0): sum of sign * variable = 0, solved for ``bond_id``."""
        b = self.g.bond(bond_id)
        rest = sum((o.sign_at(j.name) * self.var(kind, o.id) for o in self.g.bonds_of(j.name) if o.id != bond_id),
                   sp.Integer(0))
        return -rest / b.sign_at(j.name)

    # --- values and derivatives ----------------------------------------------------------------

    def value(self, e: Element) -> sp.Expr:
        expr = parse(e.value, self.names | self._bond_names(e))
        bond_syms = {s for s in expr.free_symbols if s.name[:2] in ("e_", "f_") and s.name[2:] in self._bond_ids()}
        return expr.xreplace({s: self.var(s.name[0], s.name[2:]) for s in bond_syms})

    def _bond_ids(self) -> set[str]:
        return {b.id for b in self.g.bonds}

    def _bond_names(self, e: Element) -> dict[str, sp.Symbol]:
        if e.type not in ("MSe", "MSf"):
            return {}
        return {f"{k}_{b.id}": sp.Symbol(f"{k}_{b.id}") for b in self.g.bonds for k in ("e", "f")}

    def ddt(self, expr: sp.Expr) -> sp.Expr:
        """Time derivative by the chain rule over states (placeholders for their derivatives) and inputs."""
        if expr.free_symbols & set(self.loops.values()):
            raise GraphError(f"graph {self.g.name!r}: derivative causality inside an algebraic loop is not supported")
        out = sum((sp.diff(expr, x) * dx for x, dx in self.dx.items()), sp.Integer(0))
        out += sum((sp.diff(expr, u) * rate(u) for u in self.inputs.values()), sp.Integer(0))
        return out

    # --- the equations -------------------------------------------------------------------------

    def _solve_implicit(self, rhs: list[sp.Expr], dx: list[sp.Symbol]) -> tuple[list[sp.Expr], dict]:
        """Solve dx = rhs(x, dx) (linear in dx: derivative causality) for dx: M dx = r, dx = M^-1 r."""
        eqs = [sp.expand(d - r) for d, r in zip(dx, rhs, strict=True)]
        m, r = sp.linear_eq_to_matrix(eqs, dx)
        det = sp.factor(m.det())
        if det == 0:
            raise GraphError(f"graph {self.g.name!r}: derivative causality gives no unique state equations")
        adj = m.adjugate()
        sol = [sp.expand((adj[i, :] * r)[0, 0]) / det for i in range(len(dx))]
        back = dict(zip(dx, sol, strict=True))
        return sol, back

    def run(self) -> StateEquations:
        rhs = []
        for e in self.integral:
            b = self.g.bonds_of(e.name)[0]
            s = b.sign_at(e.name)
            rhs.append(s * (self.var("e", b.id) if e.type == "I" else self.var("f", b.id)))
        for b in self.g.bonds:
            self.var("e", b.id)
            self.var("f", b.id)
        placeholders = [self.dx[x] for x in self.states]
        if any(r.free_symbols & set(placeholders) for r in rhs):
            rhs, back = self._solve_implicit(rhs, placeholders)
        else:
            rhs, back = [sp.expand(r) for r in rhs], {}
        effort = {b.id: sp.expand(self.memo[("e", b.id)].xreplace(back)) for b in self.g.bonds}
        flow = {b.id: sp.expand(self.memo[("f", b.id)].xreplace(back)) for b in self.g.bonds}
        bond_vars = {sp.Symbol(f"e_{k}"): v for k, v in effort.items()}
        bond_vars |= {sp.Symbol(f"f_{k}"): v for k, v in flow.items()}
        out_names = self.names | {s.name: s for s in bond_vars}
        outputs = {name: sp.expand(parse(text, out_names).xreplace(bond_vars)) for name, text in self.g.outputs.items()}
        return StateEquations(self.g, self.c, tuple(self.states), tuple(rhs), self.params, self.inputs, effort, flow,
                              outputs)


def initial_state(eqs: StateEquations, values: dict[str, float]) -> list[float]:
    """Numeric initial states from the graph's ``initial`` expressions (0 when absent)."""
    names = {**FUNCTIONS, **eqs.parameters}
    by_state = {e.state: e for e in eqs.graph.storage()}
    out = []
    for x in eqs.states:
        e = by_state[x.name]
        expr = parse(e.initial, names) if e.initial is not None else sp.Integer(0)
        out.append(float(expr.subs({eqs.parameters[k]: v for k, v in values.items() if k in eqs.parameters})))
    return out


def format_equations(eqs: StateEquations) -> list[str]:
    """``d/dt x = ...`` lines, one per state, then the outputs."""
    lines = [f"d/dt {x} = {sp.sstr(sp.collect(r, list(eqs.states)))}" for x, r in zip(eqs.states, eqs.rhs, strict=True)]
    lines += [f"{name} = {sp.sstr(v)}" for name, v in eqs.outputs.items()]
    return lines
