"""``hopper bondgraph derive|check|simulate|draw``: the paper's bond graphs (Fig. 3, 6, 8) as models.

* ``derive FILE``: the causal graph (each bond's stroke, each element's causality) and the state equations;
* ``check``: the three checks against the paper's Eq. 1-24 and the core; exit 0 pass, 1 disagreement;
* ``simulate FILE --duration S``: integrate the derived equations, print / save a short time series;
* ``draw FILE --out PNG``: the graph as a figure.

FILE is a YAML graph (docs/bondgraph.md) or the name of a shipped one: fig3_ball, fig6_hopper,
fig8_impedance. A bad file (missing, bad YAML, unknown element type, a bond to a missing node) is one
line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import UserError
from .common import add_param_args, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bondgraph", help="the paper's bond graphs: derive equations, check, simulate, draw")
    verbs = p.add_subparsers(dest="bondgraph_verb", required=True, metavar="ACTION")
    d = verbs.add_parser("derive", help="causality and state equations of a graph file")
    d.add_argument("file", help="graph YAML, or fig3_ball | fig6_hopper | fig8_impedance")
    d.add_argument("--mode", metavar="VALUE", type=int, choices=(0, 1),
                   help="also print the equations with every swi = VALUE")
    d.set_defaults(func=_guard(run_derive))
    c = verbs.add_parser("check", help="the three checks (ball Eq. 1-10, hopper Eq. 11-12, Y_rob Eq. 24)")
    add_param_args(c)
    c.set_defaults(func=_guard(run_check))
    s = verbs.add_parser("simulate", help="integrate the derived equations of a graph file")
    s.add_argument("file", help="graph YAML, or fig3_ball | fig6_hopper | fig8_impedance")
    s.add_argument("--duration", type=float, default=1.0, metavar="S", help="simulated seconds (default 1)")
    s.add_argument("--dt", type=float, default=1e-3, metavar="S", help="sample interval (default 1e-3)")
    s.add_argument("--input", action="append", default=[], metavar="NAME=EXPR",
                   help="an input as an expression in t and the parameters (default: the graph's); repeatable")
    s.add_argument("--initial", action="append", default=[], metavar="STATE=VALUE",
                   help="an initial state (default: the graph's 'initial'); repeatable")
    s.add_argument("--every", type=int, default=0, metavar="N", help="print every N-th sample (default: ~20 rows)")
    s.add_argument("--out", metavar="PATH", help="write the whole series as CSV")
    add_param_args(s)
    s.set_defaults(func=_guard(run_simulate))
    w = verbs.add_parser("draw", help="draw a graph as PNG")
    w.add_argument("file", help="graph YAML, or fig3_ball | fig6_hopper | fig8_impedance")
    w.add_argument("--out", metavar="PNG", required=True, help="output file")
    w.set_defaults(func=_guard(run_draw))


def _guard(func):
    """Turn the bond graph errors of user input into :class:`UserError` (one line, exit 2)."""

    def run(args: argparse.Namespace) -> int:
        from ..bondgraph.model import GraphError

        try:
            return func(args)
        except GraphError as exc:
            raise UserError(str(exc)) from None

    return run


def _load(name: str):
    from ..bondgraph import graph_path
    from ..bondgraph.yamlio import read_graph

    return read_graph(graph_path(name))


def causal_lines(graph, causality) -> list[str]:
    """The causal graph as text: bonds with their stroke end, elements with their causality."""
    lines = [f"graph {graph.name}: {graph.title}",
             "bonds (power from -> to; | marks the stroke end, which receives effort):"]
    for b in graph.bonds:
        at = causality.receiver[b.id]
        tail = f"|{b.tail}" if at == b.tail else b.tail
        head = f"{b.head}|" if at == b.head else b.head
        lines.append(f"  {b.id:>4}  {tail} -> {head}   stroke at {at}")
    lines.append("elements:")
    for e in graph.elements:
        state = f" (state {e.state})" if e.state and e.name not in causality.derivative else ""
        lines.append(f"  {e.name:<22} {e.type:<3} {causality.element_causality(graph, e)}{state}  value {e.value}")
    lines.append("junctions:")
    for j in graph.junctions:
        lines.append(f"  {j.name:<22} {j.type}   set by bond {causality.strong_bond(graph, j)}")
    lines.append(f"derivative causality: {', '.join(causality.derivative) or 'none'}")
    lines.append(f"conflicts: {'; '.join(causality.conflicts) or 'none'}")
    if causality.arbitrary:
        lines.append(f"chosen (not implied): {', '.join(causality.arbitrary)}")
    return lines


def run_derive(args: argparse.Namespace) -> int:
    from ..bondgraph.causality import assign_causality
    from ..bondgraph.equations import derive, format_equations, mode

    graph = _load(args.file)
    causality = assign_causality(graph)
    print("\n".join(causal_lines(graph, causality)))
    if causality.conflicts:
        print("no state equations: the causality has conflicts")
        return 1
    eqs = derive(graph, causality)
    print("state equations:")
    print("\n".join(f"  {line}" for line in format_equations(eqs)))
    if args.mode is not None:
        print(f"with every swi = {args.mode}:")
        print("\n".join(f"  {line}" for line in format_equations(mode(eqs, args.mode))))
    return 0


def run_check(args: argparse.Namespace) -> int:
    from ..bondgraph.checks import run_checks

    cfg = config_from_args(args)
    results = run_checks(cfg)
    for r in results:
        print(f"{'PASS' if r.ok else 'DISAGREE'}  {r.title}")
        for item in r.items:
            detail = f"  [{item.detail}]" if item.detail else ""
            print(f"  {'ok ' if item.ok else 'NO '} {item.label}{detail}")
    bad = [r.name for r in results if not r.ok]
    print(f"verdict: {'all three checks pass' if not bad else 'disagreement in ' + ', '.join(bad)}")
    return 1 if bad else 0


def _assignments(items: list[str], what: str) -> dict[str, str]:
    out = {}
    for text in items:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise UserError(f"{what} {text!r}: expected NAME=VALUE")
        out[name.strip()] = value.strip()
    return out


def run_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from ..bondgraph.checks import values_for
    from ..bondgraph.equations import derive, initial_state
    from ..bondgraph.integrate import simulate

    if not args.duration > 0 or not args.dt > 0 or args.dt > args.duration:
        raise UserError("--duration and --dt must be positive, --dt at most --duration")
    graph = _load(args.file)
    cfg = config_from_args(args)
    try:
        values = values_for(graph, cfg)
    except KeyError as exc:
        raise UserError(f"graph {graph.name!r}: parameter name {exc.args[0]!r} is not in the parameter file") from None
    eqs = derive(graph)
    inputs = _assignments(args.input, "--input")
    unknown = sorted(set(inputs) - set(graph.inputs))
    if unknown:
        raise UserError(f"--input: graph {graph.name!r} has no input {', '.join(unknown)}")
    x0 = initial_state(eqs, values)
    names = [s.name for s in eqs.states]
    for name, text in _assignments(args.initial, "--initial").items():
        if name not in names:
            raise UserError(f"--initial: graph {graph.name!r} has no state {name!r} (states: {', '.join(names)})")
        try:
            x0[names.index(name)] = float(text)
        except ValueError:
            raise UserError(f"--initial {name}: {text!r} is not a number") from None
    from ..bondgraph.model import GraphError

    try:
        traj = simulate(eqs, values, x0, args.duration, args.dt, overrides=inputs)
    except (RuntimeError, TypeError, ValueError) as exc:
        raise GraphError(f"graph {graph.name!r}: cannot integrate: {exc}") from None
    columns = ["t", *names, *traj.outputs]
    table = np.column_stack([traj.t, traj.x, *traj.outputs.values()]) if traj.outputs else np.column_stack(
        [traj.t, traj.x])
    every = args.every or max(1, len(traj.t) // 20)
    print(f"graph {graph.name}: {len(traj.t)} samples, {traj.switches} mode switches")
    print("  ".join(f"{c:>12}" for c in columns))
    for row in table[::every]:
        print("  ".join(f"{v:12.6g}" for v in row))
    if args.out:
        path = Path(args.out)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, table, delimiter=",", header=",".join(columns), comments="")
        print(f"wrote {path}")
    return 0


def run_draw(args: argparse.Namespace) -> int:
    from ..bondgraph.causality import assign_causality
    from ..bondgraph.figures import draw

    graph = _load(args.file)
    path = draw(graph, assign_causality(graph), Path(args.out))
    print(f"wrote {path} ({path.stat().st_size // 1024} kB)")
    return 0
