"""The two-mass hopper plant (Eq. 11-12): free fall, limiters, contact law, energy, sub-step size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config
from hopper_sim.physics.params import RobotParams
from hopper_sim.physics.plant import HopperPlant, InitialState

G = 9.81
T = 1e-3


def _plant(robot: RobotParams | None = None, substeps: int = 4, **init: float) -> HopperPlant:
    state = {"z_t": 0.5, "v_t": 0.0, "z_b": 1.0, "v_b": 0.0} | init
    return HopperPlant(robot or RobotParams(), G, T, substeps, InitialState(**state))


def test_free_fall_matches_the_parabola():
    """Motor off, both masses in the air: z = z0 + v0 t - g t^2 / 2 for each (1e-12 m)."""
    plant = _plant(z_t=0.5, v_t=1.0, z_b=1.0, v_b=0.5)
    for k in range(1, 201):
        plant.step(0.0)
        t = k * T
        s = plant.sample()
        assert s.t == pytest.approx(t, abs=1e-15)
        assert s.z_t == pytest.approx(0.5 + 1.0 * t - 0.5 * G * t * t, abs=1e-12)
        assert s.v_t == pytest.approx(1.0 - G * t, abs=1e-12)
        assert s.z_b == pytest.approx(1.0 + 0.5 * t - 0.5 * G * t * t, abs=1e-12)
        assert s.f_contact == 0.0
        assert not plant.limiter_hit


def test_motor_force_acts_on_toe_and_body_with_opposite_signs():
    """Eq. 11-12: +F_m on the toe, -F_m on the body, held over the period (closed form, 1e-12)."""
    plant = _plant()
    f_m = 13.0
    plant.step(f_m)
    r = RobotParams()
    s = plant.sample()
    assert s.v_t == pytest.approx((f_m / r.m_t - G) * T, abs=1e-12)
    assert s.v_b == pytest.approx((-f_m / r.m_b - G) * T, abs=1e-12)


def test_body_lower_limiter_engages_when_crossed():
    """The body falling through Z_bls: limiter_hit exactly in the periods it is below, and it rebounds."""
    r = RobotParams()
    z0, v0 = r.z_bls + 0.01, -1.0
    plant = _plant(z_b=z0, v_b=v0, z_t=0.5, v_t=0.0)
    t_cross = (-v0 - math.sqrt(v0 * v0 + 2.0 * G * (z0 - r.z_bls))) / -G  # z0 + v0 t - g t^2 / 2 = z_bls
    hits, lowest = [], z0
    for _ in range(100):
        plant.step(0.0)
        hits.append(plant.limiter_hit)
        lowest = min(lowest, plant.body.z)
    first = hits.index(True)
    assert first == int(t_cross / T)  # the period containing the crossing (its last sub-step ends below)
    assert lowest < r.z_bls
    assert plant.body.v > 0.0  # pushed back up by the limiter's spring-damper
    # Indentation about the undamped bound v / omega_n (damping makes it smaller).
    assert r.z_bls - lowest < abs(v0 - G * t_cross) / math.sqrt(r.k_g / r.m_b)


def test_toe_upper_limiter_engages():
    r = RobotParams()
    plant = _plant(z_t=r.z_tus - 0.001, v_t=1.0, z_b=1.45, v_b=0.0)
    plant.step(0.0)
    plant.step(0.0)
    assert plant.limiter_hit
    assert plant.toe.stop_force(1) < 0.0  # the ceiling pushes the toe down


@pytest.mark.parametrize("law", ["paper", "unilateral"])
def test_passive_plant_never_creates_energy(law):
    """Motor force 0, a drop with ground contact and limiter contact: energy is non-increasing."""
    robot = RobotParams(contact_law=law)
    plant = _plant(robot, z_t=0.3, v_t=0.0, z_b=0.6, v_b=-1.5)
    energy = [plant.energy()]
    touched = False
    for _ in range(1500):
        plant.step(0.0)
        energy.append(plant.energy())
        touched = touched or plant.peak_force > 0.0
    e = np.array(energy)
    assert touched
    assert e[-1] < 0.9 * e[0]  # dissipation happened
    assert np.all(np.diff(e) <= 1e-9 * abs(e[0]))


def test_contact_law_option_in_the_closed_loop():
    """Unilateral ground force is never negative; the paper's law pulls at lift-off."""
    paper = simulate(load_config(None, ["sim.duration=1.2"]))
    uni = simulate(load_config(None, ["sim.duration=1.2", "robot.contact_law=unilateral"]))
    assert paper.f_contact.min() < -1.0
    assert uni.f_contact.min() >= 0.0


def _landing_figures(substeps: int) -> tuple[list[float], list[float]]:
    cfg = load_config(None, ["sim.duration=3.0", f"sim.substeps={substeps}"])
    log = simulate(cfg)
    r = cfg.robot
    m = run_metrics(vars(log), "hop", (r.z_bls, r.z_bus, r.z_tus))
    # Peak of the ground force inside each landing, touchdown jump included (f_peak covers sub-steps).
    peaks = [
        float(log.f_peak[int(round(lg.touchdown_s / T)) : int(round(lg.touchdown_s / T)) + 50].max())
        for lg in m.landings
    ]
    return peaks, m.hop_apex_m


def test_halving_the_sub_step_changes_peak_force_and_apex_by_less_than_0_1_percent():
    peaks4, apex4 = _landing_figures(4)
    peaks8, apex8 = _landing_figures(8)
    assert len(peaks4) == len(peaks8) == 3 and len(apex4) == len(apex8) == 2
    assert peaks4 == pytest.approx(peaks8, rel=1e-3)
    assert apex4 == pytest.approx(apex8, rel=1e-3)
