"""Benchmark (not a test): throughput of parameter studies (hopper sweep), figures side by side.

One run prints, on whatever machine runs it:

* where the time of one run of the reference core goes (cProfile of closed_loop.simulate, by module);
* the reference core, one 0.5 s drop landing (best of ``--repeat``): x real time, us per control step;
* the batched engine for one run, and per run inside a batch of ``--batch`` runs (this process);
* a study of ``--runs`` drop landings of 0.5 s (controller.mode paper and force_limit x a Latin
  hypercube over drop height and F_lim, one sample command delay), metrics and a CSV table included:
  on the local process pool (all cores), and on a Dask LocalCluster with as many worker processes
  (started by the study, then already running); and, for scale, ``--ref-runs`` of them with the
  reference core on the pool.

Usage: ``python bench/sweep.py [--runs 10000] [--aim]`` (``--aim``: also 100,000 on the pool). Run it
with ``nice -n 10`` on a shared machine; the figures vary with the machine's load.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from hopper_sim.closed_loop import simulate
from hopper_sim.config import DEFAULT_PARAMS_FILE, load_config
from hopper_sim.sweep import build_spec, run_study
from hopper_sim.sweep.engine import simulate_batch
from hopper_sim.sweep.runner import MIN_BATCH, default_jobs

DURATION = 0.5
BASE = ["scenario.name=drop", "controller.mode=force_limit", f"sim.duration={DURATION}",
        "timing.command_delay_samples=1"]


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def profile_one_run(cfg) -> list[tuple[str, float]]:
    """Share of the run's time per module (cProfile, internal time)."""
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(5):
        simulate(cfg)
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    by_module: dict[str, float] = defaultdict(float)
    for (path, _, func), (_, _, tottime, _, _) in stats.items():
        name = Path(path).stem if path.startswith("/") else func
        by_module[name] += tottime
    total = sum(by_module.values())
    return sorted(((k, v / total) for k, v in by_module.items()), key=lambda kv: -kv[1])[:7]


def study(runs: int, seed: int = 0):
    base = load_config(DEFAULT_PARAMS_FILE, BASE)
    return build_spec(base, ["controller.mode=paper,force_limit"], f"lhs:{runs // 2}",
                      ["scenario.drop_height=0.03:0.3", "alpha.f_lim=40:100"], seed=seed)


def timed_study(label: str, spec, **kwargs) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        res = run_study(spec, Path(tmp) / "bench.csv", progress=False, **kwargs)
        wall = time.perf_counter() - start
    n = len(res.rows)
    simulated = n * DURATION
    print(f"{label:<38}: {n:>7} runs in {wall:7.2f} s wall  {n / wall:8.0f} runs/s  "
          f"{simulated / wall:8.0f} x real time  ({res.failed} failed)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10_000, help="drop landings of the study")
    parser.add_argument("--ref-runs", type=int, default=1000, help="runs of the reference-core study")
    parser.add_argument("--batch", type=int, default=1000, help="runs per batch for the in-process figure")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--aim", action="store_true", help="also 100,000 runs on the pool")
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args()
    jobs = default_jobs()
    cfg = load_config(DEFAULT_PARAMS_FILE, BASE)
    steps = int(round(DURATION * cfg.timing.control_rate_hz))
    print(f"sweep benchmark: drop landings of {DURATION:g} s at {cfg.timing.control_rate_hz:g} Hz, "
          f"{cfg.sim.substeps} sub-steps, {jobs} cores")

    print("profile of one run of the reference core (share of internal time per module):")
    print("   " + ", ".join(f"{name} {100 * share:.0f} %" for name, share in profile_one_run(cfg)))

    ref = _best(lambda: simulate(cfg), args.repeat)
    print(f"{'reference core, single run':<38}: {DURATION / ref:8.0f} x real time  "
          f"({ref * 1e3:.2f} ms, {ref / steps * 1e6:.2f} us per control step, best of {args.repeat})")
    one = _best(lambda: simulate_batch([cfg]), args.repeat)
    print(f"{'batched engine, single run':<38}: {DURATION / one:8.0f} x real time  "
          f"({one * 1e3:.2f} ms, {one / steps * 1e6:.2f} us per control step; the sweep runs groups of fewer "
          f"than {MIN_BATCH} on the reference core)")
    spec = study(args.batch)
    cfgs = [cfg.with_values(p) for p in spec.points()]
    many = _best(lambda: simulate_batch(cfgs), 1)
    print(f"{f'batched engine, {len(cfgs)} runs, 1 core':<38}: {len(cfgs) * DURATION / many:8.0f} x real time  "
          f"({many / len(cfgs) * 1e3:.3f} ms per run, {many / len(cfgs) / steps * 1e6:.3f} us per control step; "
          "simulation only)")

    timed_study(f"study, reference core, pool of {jobs}", study(args.ref_runs), jobs=jobs, engine="reference")
    timed_study("study, batched, this process", study(args.runs // 5), jobs=1)
    timed_study(f"study, batched, pool of {jobs}", study(args.runs), jobs=jobs)
    if not args.no_dask:
        timed_study(f"study, batched, Dask LocalCluster x{jobs}", study(args.runs), dask="local", jobs=jobs)
        from distributed import LocalCluster

        with LocalCluster(n_workers=jobs, threads_per_worker=1, protocol="tcp://", host="127.0.0.1",
                          dashboard_address=None, silence_logs=40) as cluster:
            run_study(study(2 * jobs), dask=cluster.scheduler_address, progress=False)  # workers import hopper_sim
            timed_study("  the same on a warm LocalCluster", study(args.runs), dask=cluster.scheduler_address)
    if args.aim:
        timed_study(f"study, batched, pool of {jobs}", study(100_000), jobs=jobs)


if __name__ == "__main__":
    main()
