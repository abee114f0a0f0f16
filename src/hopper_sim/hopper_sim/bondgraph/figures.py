"""Drawing a causal bond graph as PNG with matplotlib (Agg; imported only here, only when drawing).

Nodes sit at their ``at`` positions (a circle layout when absent). Each bond is a line with the
power half-arrow at its head, its id at the middle, and the causal stroke (a short bar across the
bond) at the end that receives effort (Section 2). Storage elements in derivative causality are red;
dashed arrows are the activated bonds (signals) of the modulated sources.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from .causality import Causality
from .model import Element, Graph

COLORS = {"I": "#1f77b4", "C": "#2ca02c", "R": "#8c564b", "Se": "#9467bd", "Sf": "#9467bd", "MSe": "#e377c2",
          "MSf": "#e377c2"}


def positions(graph: Graph) -> dict[str, tuple[float, float]]:
    nodes = [*graph.junctions, *graph.elements]
    pos = {n.name: n.at for n in nodes if n.at is not None}
    missing = [n.name for n in nodes if n.at is None]
    for i, name in enumerate(missing):
        a = 2 * math.pi * i / max(1, len(missing))
        pos[name] = (3.0 * math.cos(a), 3.0 * math.sin(a))
    return pos


def _text(node) -> str:
    if isinstance(node, Element):
        return node.label or f"{node.type}: {node.name}"
    return node.label or node.type


def draw(graph: Graph, causality: Causality, path: Path, dpi: int = 80) -> Path:
    """Write ``graph`` with its causality to ``path`` (PNG); returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos = positions(graph)
    xs, ys = zip(*pos.values(), strict=True)
    width = max(xs) - min(xs) + 3.0
    height = max(ys) - min(ys) + 2.0
    scale = min(1.0, 12.0 / width)
    fig, ax = plt.subplots(figsize=(width * scale, height * scale + 0.6), dpi=dpi)
    gap = 0.32  # keep bonds off the node labels
    for b in graph.bonds:
        (x0, y0), (x1, y1) = pos[b.tail], pos[b.head]
        dx, dy = x1 - x0, y1 - y0
        length = math.hypot(dx, dy) or 1.0
        ux, uy = dx / length, dy / length
        sx, sy = x0 + gap * ux, y0 + gap * uy
        ex, ey = x1 - gap * ux, y1 - gap * uy
        ax.plot([sx, ex], [sy, ey], color="k", lw=1.0)
        # Half-arrow at the head (one barb, on the left of the direction of power).
        ax.plot([ex, ex - 0.22 * ux - 0.12 * uy], [ey, ey - 0.22 * uy + 0.12 * ux], color="k", lw=1.0)
        # Causal stroke across the bond at the end that receives effort.
        cx, cy = (sx, sy) if causality.receiver.get(b.id) == b.tail else (ex, ey)
        ax.plot([cx - 0.14 * uy, cx + 0.14 * uy], [cy + 0.14 * ux, cy - 0.14 * ux], color="#d62728", lw=2.0)
        ax.text((sx + ex) / 2 - 0.12 * uy, (sy + ey) / 2 + 0.12 * ux, b.id, fontsize=7, color="0.35",
                ha="center", va="center")
    _signals(ax, graph, pos)
    for name, (x, y) in pos.items():
        node = graph.node(name)
        derivative = name in causality.derivative
        color = "#d62728" if derivative else COLORS.get(getattr(node, "type", ""), "k")
        box = {"boxstyle": "round,pad=0.2", "fc": "white", "ec": color, "lw": 1.5 if derivative else 0.8}
        ax.text(x, y, _text(node), ha="center", va="center", fontsize=8, color=color, bbox=box)
    ax.set_xlim(min(xs) - 1.5, max(xs) + 1.5)
    ax.set_ylim(min(ys) - 1.0, max(ys) + 1.0)
    ax.set_aspect("equal")
    ax.axis("off")
    deriv = ", ".join(causality.derivative)
    note = f"derivative causality: {deriv}" if deriv else "all storage integral"
    ax.set_title(f"{graph.title}\n(red bar: causal stroke; {note})", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _signals(ax, graph: Graph, pos: dict[str, tuple[float, float]]) -> None:
    """Activated bonds (dashed): from each bond variable a modulated source reads to that source."""
    ids = {b.id: b for b in graph.bonds}
    for e in graph.elements:
        if e.type not in ("MSe", "MSf"):
            continue
        for ref in sorted(set(re.findall(r"\b[ef]_([A-Za-z0-9_]+)\b", e.value))):
            b = ids.get(ref)
            if b is None:
                continue
            (x0, y0), (x1, y1) = pos[b.tail], pos[b.head]
            ax.annotate("", xy=pos[e.name], xytext=((x0 + x1) / 2, (y0 + y1) / 2),
                        arrowprops={"arrowstyle": "->", "ls": "--", "color": "0.55", "lw": 0.8,
                                    "connectionstyle": "arc3,rad=0.25"})


def write_figures(out: Path) -> list[Path]:
    """The three shipped graphs as ``bondgraph_<name>.png`` in ``out`` (docs/figures for the report)."""
    from . import SHIPPED, graph_path
    from .causality import assign_causality
    from .yamlio import read_graph

    paths = []
    for name in SHIPPED:
        g = read_graph(graph_path(name))
        paths.append(draw(g, assign_causality(g), Path(out) / f"bondgraph_{name}.png"))
    return paths
