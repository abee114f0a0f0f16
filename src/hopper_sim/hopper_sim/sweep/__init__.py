"""Parameter studies of the offline closed loop (``hopper sweep``), ROS-free.

* :mod:`.spec`: what is varied (grid axes, random / Latin-hypercube ranges) over a base configuration;
* :mod:`.engine`: the batched engine, many runs stepped at once as numpy arrays (equal to
  :func:`hopper_sim.closed_loop.simulate`);
* :mod:`.runner`: batches of points on a process pool, a Dask cluster or in this process, one row of
  :func:`hopper_sim.analysis.metrics.run_metrics` per run (:func:`run_study`);
* :mod:`.table`: the CSV table written as runs finish, with its spec as JSON (resume);
* :mod:`.maps`: heat maps and line plots of a table (matplotlib, imported when drawing).

Example::

    from hopper_sim.sweep import build_spec, run_study
    from hopper_sim.config import load_config

    base = load_config(None, ["scenario.name=drop", "controller.mode=force_limit", "sim.duration=0.5"])
    spec = build_spec(base, grid=["scenario.drop_height=0.03:0.30:10", "alpha.f_lim=40:100:7"])
    result = run_study(spec, "out/study.csv")
"""

from .runner import METRIC_COLUMNS, StudyResult, evaluate, metrics_row, run_study
from .spec import Axis, Range, Sampling, StudySpec, build_spec, parse_axis, parse_range
from .table import SweepError, read_table

__all__ = [
    "METRIC_COLUMNS",
    "Axis",
    "Range",
    "Sampling",
    "StudyResult",
    "StudySpec",
    "SweepError",
    "build_spec",
    "evaluate",
    "metrics_row",
    "parse_axis",
    "parse_range",
    "read_table",
    "run_study",
]
