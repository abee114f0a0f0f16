"""The batched engine (hopper_sim.sweep.engine) against the reference core (closed_loop.simulate):
every signal of every run within 1e-9, for every controller mode and both contact laws, on a random
sample that includes limiter hits, mode switches inside sub-steps, command delays and mixed rates."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hopper_sim.closed_loop import SIGNALS, simulate
from hopper_sim.config import load_config
from hopper_sim.sweep.engine import BatchStats, batch_key, simulate_batch

MODES = ("paper", "alpha_fixed", "force_limit")
LAWS = ("paper", "unilateral")
RATES = ((1000.0, 0.4), (500.0, 0.8), (2000.0, 0.2))
"""(control rate, duration) pairs with the same number of samples (400): one batch mixes rates."""


def _sample(seed: int) -> list:
    rng = np.random.default_rng(seed)
    base = load_config(None)
    cfgs = []
    for (mode, law), scenario in itertools.product(itertools.product(MODES, LAWS), ("drop", "hop")):
        for rate, duration in RATES:
            cfgs.append(base.with_values({
                "scenario.name": scenario,
                "controller.mode": mode,
                "robot.contact_law": law,
                "timing.control_rate_hz": rate,
                "sim.duration": duration,
                "timing.command_delay_samples": int(rng.integers(0, 3)),
                "scenario.drop_height": float(rng.uniform(0.02, 0.4)),
                "alpha.f_lim": float(rng.uniform(25.0, 110.0)),
                "alpha.integrator": str(rng.choice(["reset", "hold", "continuous"])),
                "alpha.clamp": bool(rng.integers(0, 2)),
                "controller.alpha_fixed": float(rng.uniform(0.0, 1.0)),
                "robot.m_b": float(rng.uniform(0.8, 2.0)),
                "robot.r_g": float(rng.uniform(10.0, 80.0)),
                "impedance.k_c": float(rng.uniform(500.0, 4000.0)),
                "reference.amplitude": float(rng.uniform(0.05, 0.3)),
                "robot.max_motor_force": float(rng.choice([80.0, 5000.0])),
            }))
    return cfgs


@pytest.fixture(scope="module")
def runs():
    cfgs = _sample(12)
    stats = BatchStats()
    return cfgs, simulate_batch(cfgs, stats=stats), [simulate(c) for c in cfgs], stats


def test_one_batch_covers_the_sample(runs):
    cfgs, _, refs, stats = runs
    assert len({batch_key(c) for c in cfgs}) == 1
    assert any(r.limiter.any() for r in refs), "the sample must include limiter hits"
    assert not all(r.limiter.any() for r in refs)
    assert stats.events > len(cfgs), "mode switches inside sub-steps must be exercised"
    assert any(np.abs(r.f_applied).max() >= 80.0 for r in refs), "and motor saturation"


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("law", LAWS)
def test_batched_equals_reference_core(runs, mode, law):
    cfgs, logs, refs, _ = runs
    checked = 0
    for cfg, log, ref in zip(cfgs, logs, refs, strict=True):
        if cfg.controller.mode != mode or cfg.robot.contact_law != law:
            continue
        for name in SIGNALS:
            a, b = getattr(log, name), getattr(ref, name)
            assert a.shape == b.shape
            if name == "limiter":
                assert np.array_equal(a, b), name
            else:
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-9, err_msg=f"{name} ({mode}, {law})")
        checked += 1
    assert checked == 2 * len(RATES)


def test_batches_mixing_different_lengths_are_refused():
    a, b = load_config(None, ["sim.duration=0.1"]), load_config(None, ["sim.duration=0.2"])
    with pytest.raises(ValueError, match="differ"):
        simulate_batch([a, b])
    with pytest.raises(ValueError, match="ball"):
        simulate_batch([load_config(None, ["scenario.name=ball"])])
