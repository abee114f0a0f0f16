"""The paper's bond graphs (Fig. 3, 6, 8) as data, and what follows from them (ROS-free).

One concept a module:

* :mod:`.model`      graph data types (elements I, C, R, Se, Sf, MSe, MSf; 0/1 junctions; bonds) and validation
* :mod:`.yamlio`     the documented YAML format (docs/bondgraph.md): reader and writer
* :mod:`.causality`  the sequential causality assignment procedure (SCAP)
* :mod:`.equations`  symbolic state equations (sympy), the paper's ``swi`` switch, contact modes
* :mod:`.integrate`  exact per-mode integration of the derived equations, and a general simulator
* :mod:`.transfer`   transfer functions at a port (the admittance Y_rob(s) of Eq. 24)
* :mod:`.checks`     the three checks against the paper's equations and the core's code
* :mod:`.figures`    PNG drawings (matplotlib, imported only when drawing)
* :mod:`.report`     the generated blocks of docs/reproduction.md

The shipped graphs are ``graphs/*.yaml`` (package data); :func:`graph_path` finds them by name.
"""

from __future__ import annotations

from pathlib import Path

GRAPHS_DIR = Path(__file__).resolve().parent / "graphs"
SHIPPED = ("fig3_ball", "fig6_hopper", "fig8_impedance")
"""The paper's three bond graphs, by file stem."""


def graph_path(name: str) -> Path:
    """Path of a shipped graph (``fig3_ball``) or of a file given by the user (returned as is)."""
    if name in SHIPPED:
        return GRAPHS_DIR / f"{name}.yaml"
    return Path(name)
