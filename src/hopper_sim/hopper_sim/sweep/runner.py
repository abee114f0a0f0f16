"""Running a study: points in batches, on a process pool, a Dask cluster or in this process.

A task is a batch of points (index, values); a worker builds each point's RunConfig from the study's
base, simulates the batch with the batched engine (:mod:`.engine`; the reference core
:func:`hopper_sim.closed_loop.simulate` for what it does not cover, or for ``engine='reference'``),
and turns every run into a row with :func:`hopper_sim.analysis.metrics.run_metrics`, the function ``hopper sim``
prints. A point whose parameters are invalid (a ParamError) or whose run raises is a row with
``status`` 'error' and the message. Every run is computed from its own parameters only, so the rows do
not depend on the batches, the executor or the number of workers.
"""

from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hopper_msgs.params import ParamError

from ..analysis.metrics import Metrics, run_metrics
from ..closed_loop import RunLog, simulate
from ..config import RunConfig
from . import engine as batch_engine
from .progress import Progress
from .spec import StudySpec
from .table import SweepError, Table

ENGINES = ("batch", "reference")
METRIC_COLUMNS = (
    "force_ratio",
    "landing_force_max_N",
    "body_stopped_s",
    "limiter_hit",
    "alpha_min",
    "n_landings",
    "peak_N",
    "toe_rms_m",
    "toe_rms_flight_m",
    "landing_peaks_N",
    "landing_controlled_max_N",
    "touchdowns_s",
    "hop_apex_m",
    "body_apex_m",
)
"""Per-run columns, all from :func:`hopper_sim.analysis.metrics.run_metrics` (``Metrics.to_json`` names):
``landing_force_max_N``/``body_stopped_s`` are the drop extras (first landing); ``force_ratio`` is
controlled landing force / alpha.f_lim (``landing_force_max_N`` for a drop, else the largest
``landing_controlled_max_N``); ``peak_N`` is the largest sampled landing peak; lists are JSON."""
SAMPLE_BUDGET = 1_000_000
"""Control samples per batch (each is 13 float64 signals): bounds a worker's memory (~0.2 GB)."""
MAX_BATCH = 1000
MIN_BATCH = 12
"""Fewer runs of one batch key than this go to the reference core: for a handful of runs numpy's
per-call overhead makes the batched engine slower (one run: ~60 ms against ~4 ms; bench/sweep.py)."""

Extra = Callable[[RunLog, RunConfig], Mapping[str, Any]]
"""Optional per-run function of :func:`run_study`: more columns from the run's log and config."""


def metrics_row(m: Metrics, cfg: RunConfig) -> dict[str, Any]:
    """The metric columns of one run (:data:`METRIC_COLUMNS`)."""
    doc = m.to_json({})
    controlled = [x for x in doc["landing_controlled_max_N"] if x is not None]
    force = doc.get("landing_force_max_N") if cfg.scenario.name == "drop" else max(controlled, default=None)
    f_lim = cfg.alpha.f_lim
    return {
        "force_ratio": None if force is None or f_lim <= 0.0 else force / f_lim,
        "landing_force_max_N": doc.get("landing_force_max_N"),
        "body_stopped_s": doc.get("body_stopped_s"),
        "limiter_hit": doc["limiter_hit"],
        "alpha_min": doc["alpha_min"],
        "n_landings": len(m.landings),
        "peak_N": max(doc["landing_peaks_N"], default=None),
        "toe_rms_m": doc["toe_rms_m"],
        "toe_rms_flight_m": doc["toe_rms_flight_m"],
        **{k: doc[k] for k in ("landing_peaks_N", "landing_controlled_max_N", "touchdowns_s", "hop_apex_m",
                                "body_apex_m")},
    }


@dataclass(frozen=True)
class Task:
    """A batch of points for one worker."""

    base: Mapping[str, Any]
    points: tuple[tuple[int, Mapping[str, Any]], ...]
    engine: str = "batch"
    extra: Extra | None = None


def _row(
    index: int, values: Mapping[str, Any], status: str, error: str | None = None, **cols: Any
) -> dict[str, Any]:
    return {"run": index, **values, "status": status, "error": error, **cols}


def _error_text(exc: BaseException) -> str:
    text = str(exc) if isinstance(exc, ParamError) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split())


def _finish(index, values, cfg: RunConfig, log: RunLog, extra: Extra | None) -> dict[str, Any]:
    r = cfg.robot
    try:
        m = run_metrics(vars(log), cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))
        cols = metrics_row(m, cfg)
        if extra is not None:
            cols.update(extra(log, cfg))
    except Exception as exc:  # a failed run is a row, not the end of the study
        return _row(index, values, "error", _error_text(exc))
    return _row(index, values, "ok", **cols)


def evaluate(task: Task) -> list[dict[str, Any]]:
    """The rows of a batch of points (any order of points; one row per point)."""
    base = RunConfig().with_values(dict(task.base))
    rows: list[dict[str, Any]] = []
    todo: list[tuple[int, Mapping[str, Any], RunConfig]] = []
    for index, values in task.points:
        try:
            cfg = base.with_values(dict(values))
        except ParamError as exc:
            rows.append(_row(index, values, "error", _error_text(exc)))
            continue
        if not batch_engine.supported(cfg):
            rows.append(_row(index, values, "error", f"scenario '{cfg.scenario.name}' is not covered by hopper sweep"))
            continue
        todo.append((index, values, cfg))
    groups: dict[tuple[int, int], list[tuple[int, Mapping[str, Any], RunConfig]]] = {}
    for item in todo:
        groups.setdefault(batch_engine.batch_key(item[2]), []).append(item)
    for items in groups.values():
        logs = _simulate_group([c for _, _, c in items], task.engine)
        for (index, values, cfg), log in zip(items, logs, strict=True):
            if isinstance(log, BaseException):
                rows.append(_row(index, values, "error", _error_text(log)))
            else:
                rows.append(_finish(index, values, cfg, log, task.extra))
    return rows


def _simulate_group(cfgs: list[RunConfig], engine: str) -> list[RunLog | Exception]:
    """Logs of runs with one batch key: batched, or run by run by the reference core (fewer than
    MIN_BATCH runs, ``engine='reference'``, or when the batch raises, so that one bad run does not take
    the others with it)."""
    if engine == "batch" and len(cfgs) >= MIN_BATCH:
        try:
            return list(batch_engine.simulate_batch(cfgs))
        except Exception:  # fall back to the reference core run by run, which reports per run
            pass
    out: list[RunLog | Exception] = []
    for cfg in cfgs:
        try:
            out.append(simulate(cfg))
        except Exception as exc:
            out.append(exc)
    return out


# --- executors -----------------------------------------------------------------------------------


def _ignore_sigint() -> None:
    """Pool workers leave Ctrl-C to the parent, which terminates them (no tracebacks from workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def sequential() -> Iterator[Callable[[list[Task]], Iterator[list[dict[str, Any]]]]]:
    """Every task in this process, in order (``--jobs 1``)."""
    yield lambda tasks: (evaluate(t) for t in tasks)


@contextmanager
def process_pool(jobs: int) -> Iterator[Callable[[list[Task]], Iterator[list[dict[str, Any]]]]]:
    """A multiprocessing pool of ``jobs`` workers (forkserver), results as they finish."""
    import multiprocessing

    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["hopper_sim.sweep.runner"])
    pool = ctx.Pool(jobs, initializer=_ignore_sigint)
    try:
        yield lambda tasks: pool.imap_unordered(evaluate, tasks)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


@contextmanager
def dask_cluster(
    address: str, jobs: int, processes: bool = True
) -> Iterator[Callable[[list[Task]], Iterator[list[dict[str, Any]]]]]:
    """A Dask cluster: ``address`` of a running scheduler (``tcp://host:8786``), or ``local`` for a
    :class:`distributed.LocalCluster` of ``jobs`` single-threaded workers on 127.0.0.1 (no dashboard),
    closed on exit. The workers must be able to import hopper_sim (the same venv or installation)."""
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if address == "local":
        cluster = LocalCluster(
            n_workers=jobs, threads_per_worker=1, processes=processes, protocol="tcp://", host="127.0.0.1",
            dashboard_address=None, silence_logs=40,
        )
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=10)
        except OSError as exc:
            raise SweepError(f"cannot reach the Dask scheduler at {address}: {exc}") from None

    def run(tasks: list[Task]) -> Iterator[list[dict[str, Any]]]:
        futures = client.map(evaluate, tasks, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)

    try:
        yield run
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# --- the study -----------------------------------------------------------------------------------


@dataclass
class StudyResult:
    """Rows of every run (in run order), the columns, and what this call did."""

    spec: StudySpec
    columns: list[str]
    rows: list[dict[str, Any]] = field(default_factory=list)
    new_runs: int = 0
    resumed_runs: int = 0
    wall_s: float = 0.0
    table: Path | None = None

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if r.get("status") != "ok")


def columns_of(spec: StudySpec) -> list[str]:
    return ["run", *spec.names(), "status", "error", *METRIC_COLUMNS, *spec.extra_columns]


def default_jobs() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _samples_of(base: Mapping[str, Any], values: Mapping[str, Any]) -> float:
    """Control samples of a point, from its values (no config built; invalid values count as base)."""
    try:
        return float(values.get("sim.duration", base["sim.duration"])) * float(
            values.get("timing.control_rate_hz", base["timing.control_rate_hz"])
        )
    except (TypeError, ValueError):
        return float(base["sim.duration"]) * float(base["timing.control_rate_hz"])


def make_tasks(spec: StudySpec, todo: Sequence[tuple[int, Mapping[str, Any]]], workers: int, engine: str,
               extra: Extra | None, batch: int | None = None) -> list[Task]:
    """Batches of points with similar length (so batches share a batch key), sized for memory and for
    about four batches per worker."""
    base = dict(spec.base)
    ordered = sorted(todo, key=lambda p: (_samples_of(base, p[1]), p[0]))
    if batch is None:
        longest = max((_samples_of(base, v) for _, v in todo), default=1.0)
        by_memory = max(1, int(SAMPLE_BUDGET // max(longest, 1.0)))
        batch = max(1, min(MAX_BATCH, by_memory, math.ceil(len(todo) / (4 * max(1, workers)))))
    return [Task(base, tuple(ordered[i : i + batch]), engine, extra) for i in range(0, len(ordered), batch)]


def run_study(
    spec: StudySpec,
    out: str | Path | None = None,
    *,
    jobs: int | None = None,
    dask: str | None = None,
    dask_processes: bool = True,
    engine: str = "batch",
    extra: Extra | None = None,
    progress: bool = True,
    batch: int | None = None,
) -> StudyResult:
    """Run every point of ``spec`` not yet in the table ``out`` (a .csv; None: in memory only).

    Executor: ``dask`` (a scheduler address, or 'local' for a LocalCluster of ``jobs`` workers), else a
    process pool of ``jobs`` workers (default: all cores), or this process for ``jobs=1``.
    ``extra(log, cfg)`` adds the columns ``spec.extra_columns`` (it must be picklable for the pool and
    Dask: a module-level function). Ctrl-C stops the workers; the rows written so far stay (resume).
    """
    if engine not in ENGINES:
        raise SweepError(f"unknown engine {engine!r} (one of {', '.join(ENGINES)})")
    start = time.monotonic()
    columns = columns_of(spec)
    points = spec.points()
    result = StudyResult(spec, columns)
    table = Table(Path(out), columns) if out is not None else None
    done_raw = table.open(spec.to_json()) if table is not None else {}
    result.table = table.path if table is not None else None
    todo = [(i, p) for i, p in enumerate(points) if i not in done_raw]
    result.resumed_runs = len(points) - len(todo)
    jobs = default_jobs() if jobs is None else max(1, jobs)
    new_rows: dict[int, dict[str, Any]] = {}
    bar = Progress(len(points), result.resumed_runs, enabled=progress)
    try:
        if todo:
            tasks = make_tasks(spec, todo, jobs, engine, extra, batch)
            with _executor(dask, jobs, dask_processes, len(tasks)) as imap:
                for rows in imap(tasks):
                    if table is not None:
                        table.append(rows)
                    new_rows.update((r["run"], r) for r in rows)
                    bar.update(len(rows))
    finally:
        bar.close()
        if table is not None:
            table.close()
    result.new_runs = len(new_rows)
    if table is not None:
        table.rewrite_sorted({**done_raw, **new_rows})
    from .table import parse_cell

    old = {i: {k: parse_cell(v) for k, v in r.items()} for i, r in done_raw.items()}
    merged = {**old, **new_rows}
    result.rows = [{c: merged[i].get(c) for c in columns} for i in sorted(merged)]
    result.wall_s = time.monotonic() - start
    return result


def _executor(dask: str | None, jobs: int, dask_processes: bool, n_tasks: int):
    if dask is not None:
        return dask_cluster(dask, jobs, dask_processes)
    if jobs <= 1 or n_tasks <= 1:
        return sequential()
    return process_pool(min(jobs, n_tasks))
