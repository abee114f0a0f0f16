"""Maps of a study as PNG (matplotlib, headless Agg backend, imported only here).

* two or more varied parameters: one heat map per metric (:data:`MAP_METRICS`) over the first two;
  further axes are reduced to the worst case (largest force ratio and stop time, any limiter hit), and
  the title says so. Sampled studies: the points as a scatter coloured by the metric;
* one varied parameter: the metrics as line plots against it.

For a drop study whose two map axes are numeric, the physical limits of the force-limiting mode are
drawn where they fall inside the map (closed forms of :mod:`hopper_sim.analysis.landings`, computed with the
study's base parameters and the two axes): the touchdown floor R_g v_td = F_lim with v_td =
sqrt(2 g h) (above it no controller keeps the force below F_lim at touchdown), and the stroke limit
M^2 v_td^2 / (2 m_b (F_lim - M g)) = L_b - Z_bls (beyond it the body reaches its stop).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .spec import StudySpec

MAP_METRICS = (
    ("force_ratio", "controlled landing force / F_lim", "max"),
    ("limiter_hit", "limiter hit", "any"),
    ("body_stopped_s", "body stopped at (s)", "max"),
)
"""(column, label, reduction over the axes not shown)."""


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _value(row: Mapping[str, Any], col: str) -> float:
    v = row.get(col)
    if v is None or row.get("status") != "ok":
        return math.nan
    return float(v)


def _reduce(values: list[float], how: str) -> float:
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return math.nan
    return float(max(finite)) if how == "max" else float(any(v > 0.5 for v in finite))


def draw_maps(rows: Sequence[Mapping[str, Any]], spec: StudySpec, out: Path) -> list[Path]:
    """Write the maps of a study into ``out`` (created); return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    out.mkdir(parents=True, exist_ok=True)
    varied = [a for a in spec.axes if len(a.values) > 1]
    if spec.sampling is not None:
        names = [a.name for a in varied] + [r.name for r in spec.sampling.ranges]
        return [_scatter(rows, spec, names[:2], out)]
    if len(varied) >= 2:
        return [_heat_map(rows, spec, varied[0], varied[1], col, label, how, out)
                for col, label, how in MAP_METRICS]
    if len(varied) == 1:
        return [_lines(rows, varied[0], out)]
    return []


def _coords(axis) -> tuple[np.ndarray, list[str] | None]:
    if _numeric(axis.values):
        return np.array(axis.values, dtype=float), None
    return np.arange(len(axis.values), dtype=float), [str(v) for v in axis.values]


def _heat_map(rows, spec, ax_x, ax_y, col, label, how, out: Path) -> Path:
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, TwoSlopeNorm

    cells: dict[tuple[Any, Any], list[float]] = {}
    for r in rows:
        cells.setdefault((r.get(ax_x.name), r.get(ax_y.name)), []).append(_value(r, col))
    grid = np.array([[_reduce(cells.get((x, y), []), how) for x in ax_x.values] for y in ax_y.values])
    xs, xlabels = _coords(ax_x)
    ys, ylabels = _coords(ax_y)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=100)
    finite = grid[np.isfinite(grid)]
    if col == "limiter_hit":
        cmap = ListedColormap(["#a6d96a", "#d7191c"]).with_extremes(bad="0.8")
        mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(grid), cmap=cmap, vmin=0, vmax=1, shading="nearest")
        bar = fig.colorbar(mesh, ax=ax, ticks=[0.25, 0.75])
        bar.ax.set_yticklabels(["no", "yes"])
    elif col == "force_ratio":
        lo = min(float(finite.min()) if finite.size else 0.9, 0.95)
        hi = max(float(finite.max()) if finite.size else 1.1, 1.05)
        cmap = plt.get_cmap("RdYlGn_r").with_extremes(bad="0.8")
        mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(grid), cmap=cmap, norm=TwoSlopeNorm(1.0, lo, hi),
                             shading="nearest")
        fig.colorbar(mesh, ax=ax, label=label)
    else:
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.8")
        mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(grid), cmap=cmap, shading="nearest")
        fig.colorbar(mesh, ax=ax, label=label)
    if grid.size <= 225 and col != "limiter_hit":
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                v = grid[j, i]
                ax.text(x, y, "-" if math.isnan(v) else f"{v:.2f}", ha="center", va="center", fontsize=7)
    _axis(ax, "x", ax_x, xlabels, xs)
    _axis(ax, "y", ax_y, ylabels, ys)
    if xlabels is None and ylabels is None:
        _boundaries(ax, spec, ax_x.name, ax_y.name, xs, ys)
    others = [a.name for a in spec.axes if len(a.values) > 1 and a.name not in (ax_x.name, ax_y.name)]
    title = label + (f" ({how} over {', '.join(others)})" if others else "")
    failed = int(np.isnan(grid).sum())
    ax.set_title(title + (f"; grey: {failed} failed or no value" if failed else ""), fontsize=10)
    return _save(fig, out / f"{col}.png")


def _axis(ax, which: str, axis, labels, coords) -> None:
    set_label = ax.set_xlabel if which == "x" else ax.set_ylabel
    set_label(axis.name)
    if labels is not None:
        (ax.set_xticks if which == "x" else ax.set_yticks)(coords, labels)
    elif axis.scale == "log":
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")


def _boundaries(ax, spec: StudySpec, nx: str, ny: str, xs: np.ndarray, ys: np.ndarray) -> None:
    """The touchdown floor and the stroke limit of a drop, where they cross the map."""
    from matplotlib.lines import Line2D

    base = dict(spec.base)
    if base.get("scenario.name") != "drop" or "scenario.name" in spec.names():
        return
    fx = np.geomspace(xs.min(), xs.max(), 200) if ax.get_xscale() == "log" else np.linspace(xs.min(), xs.max(), 200)
    fy = np.geomspace(ys.min(), ys.max(), 200) if ax.get_yscale() == "log" else np.linspace(ys.min(), ys.max(), 200)
    gx, gy = np.meshgrid(fx, fy)

    def p(name: str) -> np.ndarray:
        if name == nx:
            return gx
        if name == ny:
            return gy
        return np.full_like(gx, float(base[name]))

    h, g, f_lim, r_g = p("scenario.drop_height"), p("scenario.g"), p("alpha.f_lim"), p("robot.r_g")
    m_b, m_t, l_b, z_bls = p("robot.m_b"), p("robot.m_t"), p("robot.l_b"), p("robot.z_bls")
    v_td = np.sqrt(2.0 * g * np.maximum(h, 0.0))
    mass = m_b + m_t
    net = f_lim - mass * g
    with np.errstate(divide="ignore", invalid="ignore"):
        stroke = np.where(net > 0.0, mass**2 * v_td**2 / (2.0 * m_b * net), np.inf)
    curves = [
        (r_g * v_td - f_lim, "R_g v_td = F_lim (touchdown floor)", "k", "--"),
        (np.minimum(stroke - (l_b - z_bls), 1e3), "stroke needed = L_b - Z_bls", "navy", ":"),
    ]
    handles = []
    for field, label, color, style in curves:
        if np.nanmin(field) < 0.0 < np.nanmax(field):
            ax.contour(gx, gy, field, levels=[0.0], colors=color, linestyles=style, linewidths=1.8)
            handles.append((Line2D([], [], color=color, linestyle=style, linewidth=1.8), label))
    if handles:
        ax.legend([h for h, _ in handles], [lbl for _, lbl in handles], fontsize=8, loc="best", framealpha=0.85)


def _scatter(rows, spec: StudySpec, names: list[str], out: Path) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(MAP_METRICS), figsize=(15, 4.5), dpi=100)
    for ax, (col, label, _) in zip(axes, MAP_METRICS, strict=True):
        x = [r.get(names[0]) for r in rows]
        y = [r.get(names[1]) for r in rows] if len(names) > 1 else [0.0] * len(rows)
        c = [_value(r, col) for r in rows]
        sc = ax.scatter(x, y, c=c, s=14, cmap="RdYlGn_r" if col != "body_stopped_s" else "viridis",
                        plotnonfinite=True)
        fig.colorbar(sc, ax=ax, label=label)
        ax.set_xlabel(names[0])
        if len(names) > 1:
            ax.set_ylabel(names[1])
        ax.set_title(label, fontsize=10)
    return _save(fig, out / "samples.png")


def _lines(rows, axis, out: Path) -> Path:
    import matplotlib.pyplot as plt

    xs, labels = _coords(axis)
    fig, axes = plt.subplots(len(MAP_METRICS), 1, figsize=(7, 7), dpi=100, sharex=True)
    for ax, (col, label, how) in zip(axes, MAP_METRICS, strict=True):
        by_value: dict[Any, list[float]] = {}
        for r in rows:
            by_value.setdefault(r.get(axis.name), []).append(_value(r, col))
        ys = [_reduce(by_value.get(v, []), how) for v in axis.values]
        ax.plot(xs, ys, "o-" if col != "limiter_hit" else "s", drawstyle="default")
        if col == "force_ratio":
            ax.axhline(1.0, c="k", lw=0.8, ls="--")
        if col == "limiter_hit":
            ax.set_yticks([0, 1], ["no", "yes"])
        ax.set_ylabel(label, fontsize=9)
        ax.grid(alpha=0.3)
    _axis(axes[-1], "x", axis, labels, xs)
    return _save(fig, out / f"{axis.name}.png")


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
