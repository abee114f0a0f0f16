"""The stability pre-flight against independent results: the implemented law stepped sample by sample,
the offline closed loop, and the controller node refusing an unstable configuration at start."""

from __future__ import annotations

import math
import subprocess
import sys
from collections import deque
from pathlib import Path

import numpy as np
import pytest

from hopper_controller.impedance import ImpedanceLaw
from hopper_controller.params import ControllerParams, ImpedanceParams
from hopper_controller.stability import effective_mass, preflight, spectral_radius
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config

P = ImpedanceParams()


def stepped_growth(rate_hz: float, delay: int, mass: float, steps: int = 4000) -> float:
    """Per-step growth of the flow error when ImpedanceLaw itself drives a free mass through a
    zero-order hold with ``delay`` periods of command delay (no matrix: the code the controller runs)."""
    period = 1.0 / rate_hz
    law = ImpedanceLaw(P, period)
    v, queue = 0.0, deque([0.0] * delay)
    v = 1e-3  # a small initial velocity error (v_ref = 0, alpha = 1: f1 = -v)
    norms = []
    for _ in range(steps):
        f = law.step(0.0, 0.0, v, 1.0)
        queue.append(f)
        v += period / mass * queue.popleft()
        norms.append(abs(v) + abs(law.integral) * rate_hz * 1e-3)
        if norms[-1] > 1e120:  # diverged: enough samples to measure the growth
            break
    logs = np.log(np.maximum(norms, 1e-300))
    n = len(logs)
    window = max(20, n // 8)
    late = logs[n - window :].max()
    early = logs[n // 2 - window : n // 2].max()
    return float(np.exp((late - early) / (n - n // 2)))


@pytest.mark.parametrize(("rate", "delay"), [(250.0, 1), (500.0, 2), (1000.0, 1), (2000.0, 2), (250.0, 0)])
def test_the_matrix_radius_is_the_growth_of_the_implemented_law(rate, delay):
    radius = spectral_radius(P, 1.0, rate, delay)
    growth = stepped_growth(rate, delay, 1.0)
    assert growth == pytest.approx(radius, abs=0.01) or (radius < 1.0 and growth < 1.0), (radius, growth)
    assert (growth > 1.0) == (radius > 1.0)


def test_effective_mass_is_the_reduced_mass_at_alpha_zero_and_the_toe_at_one():
    assert effective_mass(1.0, 1.3, 1.0) == 1.0
    assert effective_mass(1.0, 1.3, 0.0) == pytest.approx(1.0 * 1.3 / 2.3)


@pytest.mark.parametrize(("rate", "delay", "stable"), [(250.0, 1, False), (1000.0, 1, True), (1000.0, 0, True)])
def test_the_verdict_matches_the_offline_closed_loop(rate, delay, stable):
    """Unstable by the pre-flight = the motor saturates and the toe does not track in the offline core."""
    cfg = load_config(None, [f"timing.control_rate_hz={rate}", f"timing.command_delay_samples={delay}",
                             "sim.duration=1.5"])
    check = preflight(cfg.impedance, cfg.controller, cfg.robot.m_t, cfg.robot.m_b, rate, delay)
    assert check.stable == stable
    log = simulate(cfg)
    saturated = np.mean(np.abs(log.f_applied) >= cfg.robot.max_motor_force - 1e-9)
    rms = math.sqrt(float(np.mean((log.z_t - log.z_ref) ** 2)))
    if stable:
        assert saturated == 0.0 and rms < 0.01
    else:
        assert saturated > 0.1 or rms > 0.05


def test_recommended_realtime_settings_pass_and_the_minimum_rate_is_stable():
    for mode in ("paper", "force_limit"):
        check = preflight(P, ControllerParams(mode=mode), 1.0, 1.3, 1000.0, 1)
        assert check.stable, check.describe()
        bad = preflight(P, ControllerParams(mode=mode), 1.0, 1.3, 250.0, 1)
        assert not bad.stable and bad.minimum_rate_hz is not None and 250.0 < bad.minimum_rate_hz <= 1000.0
        assert preflight(P, ControllerParams(mode=mode), 1.0, 1.3, bad.minimum_rate_hz, 1).stable
        assert f"minimum stable rate for this delay and these gains: {bad.minimum_rate_hz:g} Hz" in bad.describe()


def test_the_controller_node_refuses_an_unstable_loop_at_start():
    hopper = str(Path(sys.executable).with_name("hopper"))
    args = [hopper, "run", "hopper_controller", "impedance_controller", "--ros-args", "-p", "node.mode:=realtime",
            "-p", "timing.control_rate_hz:=250.0"]
    p = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, p.stdout + p.stderr
    out = p.stdout + p.stderr
    assert "UNSTABLE at 250 Hz with 1 sample(s) of command delay" in out and "minimum stable rate" in out
    assert "Traceback" not in out


def test_hopper_sim_warns_but_simulates_an_unstable_loop():
    hopper = str(Path(sys.executable).with_name("hopper"))
    p = subprocess.run([hopper, "sim", "--duration", "0.3", "--set", "timing.control_rate_hz=250",
                        "--set", "timing.command_delay_samples=1"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "warning: sampled control loop UNSTABLE" in p.stderr
