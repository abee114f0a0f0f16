"""The state estimator against closed forms and against the emulated board's ground truth (in process)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hopper_controller.controller import HopperController
from hopper_hardware import protocol as pr
from hopper_hardware.estimator import Calibration, StateEstimator
from hopper_hardware.params import HardwareParams
from hopper_sim.closed_loop import _reference_of, simulate
from hopper_sim.config import load_config
from hopper_sim.emulator.device import Device

G = 9.81
T = 0.001


def test_free_fall_is_integrated_exactly_from_the_imu():
    est = StateEstimator(HardwareParams(initial_toe_height=0.3))
    leg = 0.5
    est.update(0.0, leg, 0.0, G)  # held: the IMU reads +g
    for k in range(1, 201):
        st = est.update(k * T, leg, 0.0, 0.0)  # released: free fall, specific force 0
    t = 200 * T
    assert st.z_b == pytest.approx(0.8 - 0.5 * G * t * t, abs=1e-9)
    assert st.v_b == pytest.approx(-G * t, abs=1e-9)
    assert st.z_t == pytest.approx(st.z_b - leg, abs=1e-12)
    assert st.f_contact == 0.0 and not est.contact


def test_contact_has_hysteresis():
    est = StateEstimator(HardwareParams(contact_on=5.0, contact_off=2.0))
    seen = []
    for k, f in enumerate([0.0, 4.0, 6.0, 4.0, 2.5, 1.5, 3.0, 5.5]):
        est.update(k * T, 0.5, f, G)
        seen.append(est.contact)
    assert seen == [False, False, True, True, True, False, False, True]
    assert est.touchdowns == 2 and est.liftoffs == 1


def test_compliant_ground_settles_on_the_static_indentation():
    p = HardwareParams(ground_k=1e4, ground_r=40.0)
    est = StateEstimator(p)
    est.update(0.0, 0.5, 0.0, G)
    for k in range(1, 100):
        st = est.update(k * T, 0.5, 22.563, G)  # a standing robot's weight
    assert st.z_t == pytest.approx(-22.563 / 1e4, rel=1e-6)
    assert st.v_t == pytest.approx(0.0, abs=1e-9)
    assert st.z_b == pytest.approx(0.5 + st.z_t, abs=1e-12)


def test_stance_body_velocity_follows_the_leg_kinematics():
    p = HardwareParams(ground_model="rigid", velocity_blend_tau=0.02)
    est = StateEstimator(p)
    rate = -0.4  # leg shortening at 0.4 m/s while the toe stands: v_b = -0.4
    est.update(0.0, 0.5, 50.0, G)  # IMU says no acceleration, but the estimate starts at v_b = 0
    for k in range(1, 301):
        st = est.update(k * T, 0.5 + rate * k * T, 50.0, G)
    assert st.v_b == pytest.approx(rate, abs=1e-4)  # 300 ms = 15 blend time constants
    assert st.z_t == 0.0 and st.z_b == pytest.approx(0.5 + rate * 0.3, abs=1e-12)


def test_calibration_inverts_the_emulated_counts():
    cfg = load_config(None, values={"emulator.loadcell_noise": 0.0, "emulator.imu_noise": 0.0})
    dev = Device(cfg)
    cal = Calibration.from_params(cfg.hardware)
    enc, load, imu, _dv = dev._counts(0.4321, 37.5)
    assert cal.leg(enc) == pytest.approx(0.4321, abs=0.5 / cfg.hardware.counts_per_m)
    assert cal.force(load) == pytest.approx(37.5, abs=cfg.hardware.loadcell_n_per_count)
    assert cal.specific_force(imu) == pytest.approx(G, abs=cfg.hardware.imu_scale)


def _closed_loop_on_the_device(values: dict, seconds: float):
    """The controller on the estimator of the emulated board's frames (no link): estimates and truth."""
    cfg = load_config(None, values={"scenario.name": "drop", "controller.mode": "force_limit",
                                    "emulator.release": "at_start", **values})
    dev = Device(cfg)
    dev.enabled, dev.watchdog_s = True, 0.0
    p = HardwareParams(initial_toe_height=cfg.scenario.drop_height)
    est, cal = StateEstimator(p), Calibration.from_params(p)
    ctrl, reference = HopperController(cfg.controller_config()), _reference_of(cfg)
    frame = dev.tick(0.0, step=False)
    rows = []
    for _ in range(int(seconds / T)):
        msg = pr.decode(frame)
        s = msg.msg
        st = est.update(msg.time_us * 1e-6, cal.leg(s.encoder), cal.force(s.load_cell), cal.specific_force(s.imu))
        truth = dev.truth[-1]
        rows.append((*st[1:], *truth[1:6]))
        dev.setpoint = ctrl.step(st, reference(st.t)).f_motor
        frame = dev.tick(0.0)
    return np.array(rows), cfg


def test_estimate_tracks_the_ground_truth_through_a_drop_landing():
    rows, cfg = _closed_loop_on_the_device({}, 0.5)
    est, truth = rows[:, :5], rows[:, 5:]
    names = ("z_b", "v_b", "z_t", "v_t")
    err = {n: np.abs(est[:, i] - truth[:, i]) for i, n in enumerate(names)}
    assert err["z_b"].max() < 2e-3 and err["z_t"].max() < 2e-3
    assert np.sqrt(np.mean(err["v_b"] ** 2)) < 0.015
    assert np.sqrt(np.mean(err["v_t"] ** 2)) < 0.05
    in_contact = truth[:, 4] > cfg.hardware.contact_on + 1.0
    airborne = truth[:, 2] > 1e-3
    assert np.all(est[in_contact, 4] > 0) and np.all(est[airborne, 4] == 0.0)
    f_err = est[in_contact, 4] - truth[in_contact, 4]
    assert np.abs(f_err).max() < 5 * cfg.emulator.loadcell_noise + 0.01
    assert math.isclose(np.std(f_err), cfg.emulator.loadcell_noise, rel_tol=0.3)


def test_a_miscalibrated_load_cell_shows_in_the_estimate():
    """The check can fail: a 5 N tare error of the emulated board moves the stance force by 5 N."""
    rows, _cfg = _closed_loop_on_the_device({"emulator.loadcell_bias": 55000.0, "emulator.loadcell_noise": 0.0}, 0.3)
    est, truth = rows[:, :5], rows[:, 5:]
    stance = truth[:, 4] > 10.0
    assert np.median(est[stance, 4] - truth[stance, 4]) == pytest.approx(5.0, abs=0.01)


def test_a_frame_lost_in_an_impulse_costs_no_velocity_with_the_delta_velocity():
    """In flight the body velocity is the IMU integrated. The mean specific force of one period (``imu``)
    cannot tell what a lost period held; the board's running delta-velocity (protocol v2) can. A 3-period
    push (-900, -600, -300 m/s^2) with its middle frame lost: exact with delta_v, 0.3 m/s off without."""
    specific = [0.0] * 10 + [-900.0, -600.0, -300.0] + [0.0] * 20  # mean specific force of each period
    lost = {11}
    v_true = [0.0]
    for s in specific:
        v_true.append(v_true[-1] + (s - G) * T)
    estimates = {}
    for use_dv in (True, False):
        est = StateEstimator(HardwareParams(initial_toe_height=1.0))
        est.update(0.0, 0.5, 0.0, 0.0)
        acc = 0.0
        for k, s in enumerate(specific, start=1):
            acc += s * T
            if k - 1 in lost:
                continue
            st = est.update(k * T, 0.5, 0.0, s, acc if use_dv else None)
            acc = 0.0
        estimates[use_dv] = st.v_b
    assert estimates[True] == pytest.approx(v_true[-1], abs=1e-9)
    assert abs(estimates[False] - v_true[-1]) > 0.1  # the check can fail: the per-period mean loses it


def test_the_stance_blend_has_no_bias_while_the_body_accelerates():
    """The leg kinematics are the mean over a period; compared with the IMU velocity at the period's end the
    blend pulled v_b back by a T / 2 (5 mm/s at 10 m/s^2; at the paper's push-off 0.015 m/s, enough to leave
    the toe hovering at the next touchdown). Compared with the IMU's mean over the period: none."""
    a, v0, l0 = 10.0, -0.5, 0.5
    p = HardwareParams(ground_model="rigid", velocity_blend_tau=0.02, initial_velocity=v0)
    est = StateEstimator(p)
    est.update(0.0, l0, 50.0, a + G)
    for k in range(1, 301):
        t = k * T
        st = est.update(t, l0 + v0 * t + 0.5 * a * t * t, 50.0, a + G)
    assert st.v_b == pytest.approx(v0 + a * 0.3, abs=1e-6)


def test_a_touchdown_between_two_samples_starts_from_the_flight_prediction():
    """The load cell's first stance sample already reads the damper's R v (100 N at 2.5 m/s): through the
    ground model over a whole period that is 2.3 mm of indentation for a toe that touched 0.2 mm deep. The
    flight prediction (toe one leg length below the IMU-integrated body) is the better start."""
    p = HardwareParams(initial_toe_height=0.0025 + 0.5 * G * T * T, initial_velocity=-2.5)
    est = StateEstimator(p)
    leg = 0.5
    est.update(0.0, leg, 0.0, 0.0)  # toe 2.5 mm up (plus the first step's fall), falling at 2.5 m/s
    est.update(T, leg, 0.0, 0.0)  # 1 ms later: on the ground, no load yet
    st = est.update(2 * T, leg, 100.0, 0.0)  # the damper's force of a toe that went 2.5 mm deep over the period
    assert st.z_t == pytest.approx(-0.0025, abs=1e-4)  # the flight prediction, not the model's 2.3 mm + ...
    assert est.contact and est.touchdowns == 1


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_paper_law_hops_on_estimated_sensors_with_lost_frames(seed):
    """``controller.mode: paper`` parks the toe at z = 0 with v = 0 at touchdown (Eq. 26-27): an estimate a
    few mm low left the toe hovering and the robot stopped hopping. Both hops' apexes within 2 % of the
    simulator's, with the board's default noise and 0.2 % of its sensor frames lost."""
    cfg = load_config(None, values={"scenario.name": "hop", "controller.mode": "paper", "emulator.release": "at_start"})
    dev = Device(cfg, np.random.default_rng(seed))
    dev.enabled, dev.watchdog_s = True, 0.0
    p = HardwareParams(initial_velocity=-4 * math.pi * cfg.reference.amplitude * cfg.reference.frequency_hz)
    est, cal = StateEstimator(p), Calibration.from_params(p)
    ctrl, reference = HopperController(cfg.controller_config()), _reference_of(cfg)
    lose = np.random.default_rng(100 + seed).random(2200) < 0.002
    frame, st, last_dv, toe = dev.tick(0.0, step=False), None, None, []
    for k in range(2200):
        s = pr.decode(frame)
        if st is None or not lose[k]:
            dv = None if last_dv is None else cal.delta_v(pr.counter_delta(s.msg.imu_dv, last_dv), T)
            last_dv = s.msg.imu_dv
            st = est.update(s.time_us * 1e-6, cal.leg(s.msg.encoder), cal.force(s.msg.load_cell),
                            cal.specific_force(s.msg.imu), dv)
            dev.setpoint = ctrl.step(st, reference(st.t)).f_motor
        toe.append(dev.truth[-1][3])
        frame = dev.tick(0.0)
    sim = simulate(cfg, 2.2).z_t
    toe = np.array(toe)
    for window in (slice(600, 1000), slice(1600, 2000)):
        assert toe[window].max() == pytest.approx(sim[window].max(), rel=0.02), (seed, window)
