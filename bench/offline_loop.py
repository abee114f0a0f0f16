"""Benchmark (not a test): simulated seconds per wall second of the offline 1 kHz hopper loop.

Prints three figures measured side by side in one run, on whatever machine runs it:

* one run of the default configuration (``config/hopper.yaml``, periodic hopping) for ``--duration`` s;
* a batch of parameter sets (F_lim x reference amplitude) run one after the other;
* the same batch over ``--jobs`` worker processes (multiprocessing), as aggregate simulated s / wall s.

Usage: ``python bench/offline_loop.py [--duration 10] [--jobs 2] [--repeat 3]`` (``make bench``).
The best of ``--repeat`` timings is reported for the single run (the machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import itertools
import multiprocessing
import time

from hopper_sim.closed_loop import simulate
from hopper_sim.config import DEFAULT_PARAMS_FILE, RunConfig, load_config

F_LIMS = (40.0, 60.0, 80.0, 100.0)
AMPLITUDES = (0.15, 0.2)


def batch_configs(base: RunConfig) -> list[RunConfig]:
    """The parameter sets of the batch: every F_lim x amplitude pair (8 runs)."""
    return [
        base.with_values({"alpha.f_lim": f_lim, "reference.amplitude": amp})
        for f_lim, amp in itertools.product(F_LIMS, AMPLITUDES)
    ]


def _run(args: tuple[RunConfig, float]) -> float:
    cfg, duration = args
    start = time.perf_counter()
    simulate(cfg, duration)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes for the parallel batch")
    parser.add_argument("--repeat", type=int, default=3, help="timings of the single run (best is shown)")
    args = parser.parse_args()

    base = load_config(DEFAULT_PARAMS_FILE)
    rate = base.timing.control_rate_hz
    steps = int(round(args.duration * rate))
    print(f"offline loop: {rate:g} Hz, {base.sim.substeps} sub-steps, {args.duration:g} s simulated per run")

    best = min(_run((base, args.duration)) for _ in range(args.repeat))
    print(
        f"single run     : {args.duration / best:8.1f} x real time"
        f"  ({best:.3f} s wall, {best / steps * 1e6:.2f} us per control step, best of {args.repeat})"
    )

    configs = batch_configs(base)
    sim_total = len(configs) * args.duration
    start = time.perf_counter()
    for cfg in configs:
        _run((cfg, args.duration))
    wall = time.perf_counter() - start
    print(f"batch of {len(configs)}, sequential: {sim_total / wall:8.1f} x real time  ({wall:.3f} s wall)")

    start = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
        pool.map(_run, [(cfg, args.duration) for cfg in configs])
    wall = time.perf_counter() - start
    print(
        f"batch of {len(configs)}, {args.jobs} processes: {sim_total / wall:8.1f} x real time"
        f"  ({wall:.3f} s wall, process start-up included)"
    )


if __name__ == "__main__":
    main()
