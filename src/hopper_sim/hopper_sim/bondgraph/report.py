"""Generated blocks of docs/reproduction.md for the bond graphs (merged by ``hopper_sim.report``).

Blocks: ``bondgraph_causality`` (SCAP per graph), ``bondgraph_equations`` (the derived state equations
of Fig. 3 and 6, Y_rob of Fig. 8), ``bondgraph_checks`` (the three checks with their largest errors)
and ``bondgraph_verdict``. Numbers are printed to one significant digit.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from . import SHIPPED, graph_path
from .causality import assign_causality
from .checks import coefficients, run_checks
from .equations import derive, format_equations
from .transfer import port_model
from .yamlio import read_graph


def _causality_table() -> str:
    rows = ["| graph | elements, bonds | states (integral causality) | derivative causality | conflicts |",
            "|---|---|---|---|---|"]
    for name in SHIPPED:
        g = read_graph(graph_path(name))
        c = assign_causality(g)
        states = [e.state for e in g.storage() if e.name not in c.derivative]
        deriv = ", ".join(f"{n} ({g.element(n).type})" for n in c.derivative) or "none"
        rows.append(f"| `{name}` | {len(g.elements)}, {len(g.bonds)} | {', '.join(states)} | {deriv} | "
                    f"{'; '.join(c.conflicts) or 'none'} |")
    return "\n".join(rows)


def _equations() -> str:
    lines = ["```"]
    for name in ("fig3_ball", "fig6_hopper"):
        g = read_graph(graph_path(name))
        lines.append(f"# {g.title}")
        lines += format_equations(derive(g))
        lines.append("")
    g = read_graph(graph_path("fig8_impedance"))
    pm = port_model(g)
    num, den = coefficients(pm[g.port.output] / pm["e_12"])
    lines.append(f"# {g.title}: Y_rob(s) = F_14 / E_12 (port opened at {g.port.junction}, weights and f_ref zero)")
    lines.append("Y_rob = N(s) / D(s), highest power of s first, with I: M_c in derivative causality")
    lines.append("N: " + " | ".join(sp.sstr(sp.factor(c)) for c in num))
    lines.append("D: " + " | ".join(sp.sstr(sp.factor(c)) for c in den))
    lines.append("```")
    return "\n".join(lines)


def _e(x: float) -> str:
    """One significant digit; rounding-level numbers as a bound (they are not reproducible digits)."""
    return "< 1e-13" if x < 1e-13 else f"{x:.0e}"


def _checks_table(results) -> str:
    rows = ["| check | items | result | largest errors |", "|---|---|---|---|"]
    for r in results:
        n = r.numbers
        if r.name == "ball":
            errs = (f"one contact vs closed form: e {_e(n['restitution_rel'])}, "
                    f"duration {_e(n['duration_rel'])} (rel); "
                    f"{n['bounces']:.0f} bounces vs simulate_ball {_e(n['bounce_rel'])} (rel); y_B {_e(n['y_abs'])} m; "
                    f"V_B in flight {_e(n['v_flight_abs'])} m/s (in contact {_e(n['v_abs_all'])} m/s, not checked)")
        elif r.name == "hopper":
            errs = (f"z_t {_e(n['max_z_t'])} m, v_t {_e(n['max_v_t'])} m/s, z_b {_e(n['max_z_b'])} m, "
                    f"v_b {_e(n['max_v_b'])} m/s, F_env {_e(n['max_F_env'])} N "
                    f"({n['contact_samples']:.0f} contact and {n['limiter_samples']:.0f} limiter samples)")
        else:
            errs = f"y_rob (implementation) vs graph {_e(n['y_rob_rel'])} (rel)"
        good = sum(i.ok for i in r.items)
        rows.append(f"| {r.title} | {good}/{len(r.items)} | {'**agree**' if r.ok else '**disagree**'} | {errs} |")
    return "\n".join(rows)


def _failures(results) -> list[str]:
    return [f"{r.name}: {i.label} {i.detail}".strip() for r in results for i in r.items if not i.ok]


def bondgraph_blocks(cfg=None) -> dict[str, str]:
    """Every bond graph block of the document, by name."""
    results = run_checks(cfg)
    bad = _failures(results)
    if bad:
        verdict = "**Disagreement found.** " + "; ".join(bad)
    else:
        adm = next(r for r in results if r.name == "admittance")
        n_alg = sum(1 for i in adm.items if i.label.startswith("Eq."))
        verdict = (
            "**All three checks agree.** The derived ball equations are Eq. 1-10 and reproduce the core's ball; "
            "the derived hopper equations are the core's Eq. 11-12 in all nine contact modes and follow a "
            f"`hopper sim` run; Y_rob(s) of the Fig. 8 graph is Eq. 24 term by term, and all {n_alg} steps of the "
            "paper's algebra (Eq. 13-24) hold between the graph's bond variables."
        )
    return {
        "bondgraph_causality": _causality_table(),
        "bondgraph_equations": _equations(),
        "bondgraph_checks": _checks_table(results),
        "bondgraph_verdict": verdict,
    }


def bondgraph_figures(out: Path) -> list[Path]:
    """The three graphs as PNG (docs/figures/bondgraph_*.png)."""
    from .figures import write_figures

    return write_figures(out)
