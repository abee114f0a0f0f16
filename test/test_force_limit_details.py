"""Details of the force-limiting mode that only the report snapshot guarded: the force-error integral
restarts at each landing, the limit phase starts only while the body falls and only above the contact
threshold, the phase transitions at their exact boundaries, and the hop's initial state (the toe on the
Eq. 26 reference, the body moving with it). Checked against the mode's definition (force_limit.py's
docstring, README) computed by hand, not against recorded outputs."""

from __future__ import annotations

import math

import pytest

from hopper_controller.force_limit import FLIGHT, HOLD, LIMIT, ForceLimiter
from hopper_controller.params import ForceLimitParams
from hopper_msgs.types import RobotState, ToeReference
from hopper_sim.closed_loop import initial_state
from hopper_sim.config import load_config

T = 1e-3
GROUND = ToeReference(0.0, 0.0, 0.0)
AIR = ToeReference(0.0, 0.02, 0.4)


def _state(f: float, v_b: float, v_t: float = -0.5) -> RobotState:
    return RobotState(0.0, 0.5, v_b, 0.0, v_t, f)


def _landing(fl: ForceLimiter, forces: list[float]) -> list:
    """One landing: flight sample, touchdown and limit samples (body falling), hold, lift-off."""
    out = [fl.step(_state(0.0, -1.0), AIR, 60.0)]
    out += [fl.step(_state(f, -1.0 + 0.1 * i), GROUND, 60.0) for i, f in enumerate(forces)]
    out.append(fl.step(_state(60.0, 0.0), GROUND, 60.0))
    out.append(fl.step(_state(5.0, 0.3), AIR, 60.0))
    return out


def test_integral_restarts_at_each_landing():
    """Two identical landings give identical states from touchdown on: the second starts its integral
    at T (F_1 - F_lim), not at the first landing's final sum (which is not 0 here, and which the flight
    sample before the second touchdown still reports)."""
    fl = ForceLimiter(ForceLimitParams(admittance_gain=0.02, admittance_integral_gain=3.0, yield_ratio=0.5), T)
    forces = [90.0, 80.0, 75.0]
    first = _landing(fl, forces)
    assert first[-1].phase == FLIGHT and first[-1].force_error_integral == pytest.approx(T * (30.0 + 20.0 + 15.0))
    second = _landing(fl, forces)
    assert second[1:] == first[1:]
    assert second[0].force_error_integral == first[-1].force_error_integral
    assert second[1].phase == LIMIT and second[1].force_error_integral == pytest.approx(T * 30.0, rel=1e-12)


def test_reset_and_flight_report_a_zero_integral():
    """A fresh or reset mode reports force_error_integral = 0.0 in flight (the sum of no samples)."""
    fl = ForceLimiter(ForceLimitParams(), T)
    assert fl.step(_state(0.0, -1.0), AIR, 60.0).force_error_integral == 0.0
    fl.step(_state(90.0, -1.0), GROUND, 60.0)
    fl.reset()
    s = fl.step(_state(0.0, -1.0), AIR, 60.0)
    assert (s.phase, s.force_error_integral, s.alpha, s.f_ref) == (FLIGHT, 0.0, 1.0, AIR.v)


@pytest.mark.parametrize(("v_b", "phase"), [(-1e-6, LIMIT), (0.0, FLIGHT), (0.2, FLIGHT), (-2.0, LIMIT)])
def test_limit_phase_is_entered_only_while_the_body_falls(v_b, phase):
    """Touchdown force above the threshold: limit only if v_b < 0 (a body at rest or rising has no
    momentum to brake; the mode stays in flight, alpha = 1, f_ref = y')."""
    fl = ForceLimiter(ForceLimitParams(contact_force_n=1.0), T)
    s = fl.step(_state(40.0, v_b), GROUND, 60.0)
    assert s.phase == phase
    if phase == FLIGHT:
        assert (s.f_ref, s.alpha) == (GROUND.v, 1.0)


@pytest.mark.parametrize(("f", "phase"), [(1.0, FLIGHT), (1.0 + 1e-9, LIMIT), (0.5, FLIGHT)])
def test_limit_phase_needs_the_force_strictly_above_the_contact_threshold(f, phase):
    """contact_force_n = 1 N: the sensor must read more than 1 N (a reading of exactly 1 N is not contact)."""
    fl = ForceLimiter(ForceLimitParams(contact_force_n=1.0), T)
    assert fl.step(_state(f, -1.0), GROUND, 60.0).phase == phase


def test_hold_at_v_b_zero_and_flight_only_when_the_reference_leaves_the_ground():
    """limit -> hold exactly at v_b = 0 (v_b >= 0); hold stays while y = 0 (even with force 0), and
    returns to flight at the first sample with y > 0; in hold alpha = 0 and f_ref = y'."""
    fl = ForceLimiter(ForceLimitParams(), T)
    assert fl.step(_state(90.0, -0.1), GROUND, 60.0).phase == LIMIT
    assert fl.step(_state(70.0, -1e-9), GROUND, 60.0).phase == LIMIT
    held = fl.step(_state(70.0, 0.0), GROUND, 60.0)
    assert (held.phase, held.alpha, held.f_ref) == (HOLD, 0.0, 0.0)
    touching = ToeReference(0.0, 0.0, 0.7)  # y = 0, y' > 0: the reference is about to lift off
    s = fl.step(_state(0.0, -0.5), touching, 60.0)
    assert (s.phase, s.alpha, s.f_ref) == (HOLD, 0.0, 0.7)
    assert fl.step(_state(0.0, -0.5), ToeReference(0.0, 1e-12, 0.7), 60.0).phase == FLIGHT


def test_limit_phase_returns_to_flight_when_the_reference_lifts_off():
    """A landing cut short (the reference leaves the ground while the body still falls): limit -> flight."""
    fl = ForceLimiter(ForceLimitParams(), T)
    fl.step(_state(90.0, -1.0), GROUND, 60.0)
    s = fl.step(_state(90.0, -0.5), AIR, 60.0)
    assert (s.phase, s.alpha, s.f_ref) == (FLIGHT, 1.0, AIR.v)


@pytest.mark.parametrize(("amplitude", "l_b"), [(0.2, 0.5), (0.1, 0.4)])
def test_hop_starts_on_the_reference_with_the_body_moving_with_the_toe(amplitude, l_b):
    """Hop: z_t = y(0) = 0 and v_t = y'(0) = -4 pi A f (Eq. 26-27 at t = 0, the first impact); the body
    L_b above the toe with the toe's velocity (the robot lands as one piece)."""
    cfg = load_config(None, [f"reference.amplitude={amplitude}", f"robot.l_b={l_b}"])
    init = initial_state(cfg)
    v_td = -4.0 * math.pi * amplitude * cfg.reference.frequency_hz
    assert init.v_t == pytest.approx(v_td, rel=1e-12)
    assert init.v_b == init.v_t
    assert init.z_t == pytest.approx(0.0, abs=1e-15)
    assert init.z_b == init.z_t + l_b


def test_drop_starts_at_rest_at_the_drop_height():
    cfg = load_config(None, ["scenario.name=drop", "scenario.drop_height=0.3", "robot.l_b=0.45"])
    init = initial_state(cfg)
    assert (init.z_t, init.v_t, init.z_b, init.v_b) == (0.3, 0.0, 0.3 + 0.45, 0.0)
