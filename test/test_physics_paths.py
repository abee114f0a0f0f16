"""Non-default physics paths against independent results: the unilateral contact law (closed-form
release time of a damped oscillator, then ballistic flight), every limiter of the plant with its own
spring-damper and flag, and event location from states at or next to a stop.

The reference is test/reference_motion.py (scipy expm of the linear contact dynamics plus Brent's
method on the switching function), or closed forms written out here; nothing uses hopper_sim.physics
to predict hopper_sim.physics.
"""

from __future__ import annotations

import math

import pytest
from reference_motion import RefStop, path

from hopper_sim.physics.dynamics import PointMass, Stop
from hopper_sim.physics.params import RobotParams
from hopper_sim.physics.plant import HopperPlant, InitialState

G = 9.81
T = 1e-3
SUB = 4


def _oscillator_release(k: float, r: float, m: float) -> float:
    """First t > 0 where K z + R z' = 0 for z(t) = (v0/wd) e^{-at} sin(wd t) (indentation, any v0):
    tan(wd t) = R wd / (R a - K), i.e. wd t = atan2(R wd, R a - K) in (0, pi)."""
    a = r / (2.0 * m)
    wd = math.sqrt(k / m - a * a)
    return math.atan2(r * wd, r * a - k) / wd


@pytest.mark.parametrize("r", [40.0, 150.0])
def test_unilateral_contact_releases_at_the_closed_form_time_then_flies(r):
    """No gravity, no force: a mass landing at v0 on a unilateral stop follows the damped oscillator
    z = (v0/wd) e^{-at} sin(wd t) until K delta + R delta' = 0, then moves at constant velocity
    (still indented when it leaves); the paper's law stays in contact past that instant (it pulls)."""
    k, m, v0 = 1e4, 1.0, -2.0
    a = r / (2.0 * m)
    wd = math.sqrt(k / m - a * a)
    t_rel = _oscillator_release(k, r, m)

    def osc(t: float) -> tuple[float, float]:
        e = math.exp(-a * t)
        return (v0 / wd) * e * math.sin(wd * t), v0 * e * (math.cos(wd * t) - (a / wd) * math.sin(wd * t))

    z_rel, v_rel = osc(t_rel)
    assert k * -z_rel - r * v_rel == pytest.approx(0.0, abs=1e-9)  # the closed form's release condition
    assert z_rel < 0.0 < v_rel  # it leaves while still indented, moving up
    uni = PointMass(m, [Stop(0.0, +1, k, r, True)], 0.0, v0)
    paper = PointMass(m, [Stop(0.0, +1, k, r, False)], 0.0, v0)
    dt = 1e-4
    for i in range(1, int((t_rel + 0.01) / dt)):
        t = i * dt
        uni.advance(0.0, dt)
        paper.advance(0.0, dt)
        z, v = osc(t) if t < t_rel else (z_rel + v_rel * (t - t_rel), v_rel)
        assert (uni.z, uni.v) == pytest.approx((z, v), abs=1e-9), t
        assert uni.stop_force(0) >= 0.0
        if t < t_rel:
            assert uni.mode() == 0 and paper.mode() == 0
        elif t < math.pi / wd:
            assert uni.mode() == -1 and uni.stop_force(0) == 0.0
            assert paper.mode() == 0 and paper.stop_force(0) < 0.0  # the paper's damper pulls


def _check_plant_against_reference(plant: HopperPlant, mass: str, stop: RefStop, f_motor: float, n: int) -> None:
    """Step the plant n periods with f_motor held; compare both masses and the flags with the reference."""
    r = plant.robot
    m, f = (r.m_t, f_motor - r.m_t * G) if mass == "toe" else (r.m_b, -f_motor - r.m_b * G)
    other = plant.body if mass == "toe" else plant.toe
    mine = plant.toe if mass == "toe" else plant.body
    m_o, f_o = (r.m_b, -f_motor - r.m_b * G) if mass == "toe" else (r.m_t, f_motor - r.m_t * G)
    z0, v0, zo0, vo0 = mine.z, mine.v, other.z, other.v
    h = T / SUB
    ends = [j * h for j in range(1, n * SUB + 1)]
    states, switches = path(m, stop, f, z0, v0, ends)
    is_limiter = not (mass == "toe" and stop.p == 0.0)
    for k in range(n):
        plant.step(f_motor)
        t = (k + 1) * T
        z, v = states[(k + 1) * SUB - 1]
        assert (mine.z, mine.v) == pytest.approx((z, v), abs=1e-9), (k, mass)
        acc = f_o / m_o  # the other mass flies the parabola
        assert (other.z, other.v) == pytest.approx((zo0 + vo0 * t + 0.5 * acc * t * t, vo0 + acc * t), abs=1e-12)
        engaged = any(stop.engaged(*states[k * SUB + j]) for j in range(SUB))
        assert plant.limiter_hit == (engaged and is_limiter), k
        ground = stop.force(z, v) if not is_limiter and stop.engaged(z, v) else 0.0
        assert plant.sample().f_contact == pytest.approx(ground, abs=1e-6), k
        assert plant.ground_force() == pytest.approx(ground, abs=1e-6), k
        seg = states[k * SUB : (k + 1) * SUB]
        peak = max((abs(stop.force(*zv)) for zv in seg if stop.engaged(*zv)), default=0.0) if not is_limiter else 0.0
        assert plant.peak_force == pytest.approx(peak, rel=1e-9, abs=1e-9), k  # ground only (starts engaged)
    assert len(switches) >= 1  # the mass engaged the stop (and, for these cases, left it again)


@pytest.mark.parametrize("law", ["paper", "unilateral"])
@pytest.mark.parametrize(
    ("mass", "which", "z0", "v0"),
    [
        ("toe", "ground", 0.0, -1.2),
        ("toe", "z_tus", 1.3, 1.0),
        ("body", "z_bls", 0.2, -1.0),
        ("body", "z_bus", 1.5, 1.0),
    ],
)
def test_each_stop_acts_with_its_own_spring_damper_and_flag(law, mass, which, z0, v0):
    """Eq. 11-12 with the motor force held and gravity: the mass at a stop follows that stop's
    spring-damper (K_g, R_g at its own height, floor or ceiling, the contact law of robot.contact_law)
    exactly as the independent reference does, the other mass flies its parabola, limiter_hit is set
    in exactly the periods a limiter acts at a sub-step end (never for the ground), and the force
    sensor reads the ground force only."""
    robot = RobotParams(contact_law=law)
    uni = law == "unilateral"
    heights = {"ground": (0.0, +1), "z_tus": (robot.z_tus, -1), "z_bls": (robot.z_bls, +1), "z_bus": (robot.z_bus, -1)}
    p, side = heights[which]
    stop = RefStop(p, side, robot.k_g, robot.r_g, uni)
    init = {"toe": (0.6, 0.0), "body": (1.0, 0.0)}
    init[mass] = (z0, v0)
    plant = HopperPlant(robot, G, T, SUB, InitialState(z_t=init["toe"][0], v_t=init["toe"][1],
                                                         z_b=init["body"][0], v_b=init["body"][1]))
    # before the first period: the sensor reads the damper's R|v| of a toe exactly at the ground
    # (the stop acts while delta >= 0), nothing else; no limiter flag, no motor force applied yet
    f0 = robot.r_g * 1.2 if which == "ground" else 0.0
    assert plant.sample().f_contact == plant.ground_force() == plant.peak_force == pytest.approx(f0, rel=1e-12)
    assert plant.limiter_hit is False and plant.applied_force == 0.0
    _check_plant_against_reference(plant, mass, stop, 3.0, 70)


def test_unilateral_limiter_releases_before_the_paper_one():
    """The same body landing on Z_bls: with the unilateral law it leaves the limiter earlier and
    while still indented (the switch the reference finds), with the paper law it leaves at Z_bls."""
    r = RobotParams()
    f = -r.m_b * G
    ends = [0.05]
    _, paper = path(r.m_b, RefStop(r.z_bls, +1, r.k_g, r.r_g, False), f, r.z_bls, -1.0, ends)
    _, uni = path(r.m_b, RefStop(r.z_bls, +1, r.k_g, r.r_g, True), f, r.z_bls, -1.0, ends)
    assert uni[0] < paper[0]
    for law, t_leave in (("paper", paper[0]), ("unilateral", uni[0])):
        plant = HopperPlant(RobotParams(contact_law=law), G, T, SUB, InitialState(0.6, 0.0, r.z_bls, -1.0))
        flags = []
        for _ in range(60):
            plant.step(0.0)
            flags.append(plant.limiter_hit)
        # the first period none of whose sub-step ends is in contact: the one after the period of the
        # last sub-step end in contact (sub-step end j, 1-based, at j T / SUB, lies in period (j - 1) // SUB)
        last_engaged = int(t_leave / (T / SUB))
        assert flags.index(False) == (last_engaged - 1) // SUB + 1, law


CASES = [
    # (offset above the floor (m), v0 (m/s), unilateral, f (N)): at, next to and just inside a stop
    (1e-9, -0.5, False, -G),
    (1e-9, -0.5, True, -G),
    (0.0, -0.5, False, -G),
    (0.0, -0.5, True, -G),
    (0.0, 0.5, False, -G),
    (0.0, 0.5, True, -G),
    (1e-9, 0.5, False, -G),
    (2e-9, -1e-7, False, -G),
    (1.5e-9, 0.0, True, -G),
    (-1e-9, 0.5, False, 20.0),
    (-1e-9, 0.5, True, 20.0),
    (-1e-9, -0.5, True, -G),
    (1e-6, -0.5, False, -G),
    (-0.5e-9, 0.5, False, -G),  # inside FREE_MARGIN below the stop, leaving: the damper's impulse counts
    (5e-7, -0.004, False, G),  # both period ends clear, the vertex of the parabola inside the stop
    (5e-7, -0.004, True, G),
    (0.000992, -1.0, False, G),  # decelerated toward the stop: start and vertex clear, the period's end inside
    (2e-6, 1e-4, False, -G),  # rising slowly, falling back into the stop within the period
    (2e-4, -0.5, False, -G),  # touchdown at the second sub-step: free and contact ends in one period
    (1e-3, 0.3, False, 0.0),  # no force: the free shortcut with zero acceleration
    (5.3e-4, -1.5, False, 2000.0),  # pushed hard away from the stop: vertex 30 um inside, both ends clear
]


@pytest.mark.parametrize("ceiling", [False, True])
@pytest.mark.parametrize(("offset", "v0", "uni", "f"), CASES)
def test_event_location_next_to_a_stop(offset, v0, uni, f, ceiling):
    """States started at a stop, 1e-9 m from it (inside FREE_MARGIN), moving toward or away from it:
    advance_period ends every period where the independent reference is (1e-9), reports the modes
    seen at the sub-step ends and the peak |force| (the touchdown jump R|v| included); mirrored for a
    ceiling. The first touchdown is the root of the free parabola."""
    m, k, r, h, n = 1.0, 1e4, 40.0, 2.5e-4, 4
    s = -1 if ceiling else 1
    p = 0.7 if ceiling else 0.0
    z0, v0, f = p + s * offset, s * v0, s * f
    stop = RefStop(p, s, k, r, uni)
    # The ceiling is the second stop of a mass whose watched stop 0 is a floor it never reaches here.
    stops = [Stop(-5.0, +1, k, r, uni), Stop(p, s, k, r, uni)] if ceiling else [Stop(p, s, k, r, uni)]
    bit = 4 if ceiling else 2
    mass = PointMass(m, stops, z0, v0)
    periods = 20
    ends = [j * h for j in range(1, periods * n + 1)]
    _, switches = path(m, stop, f, z0, v0, ends)
    at_switch = dict(zip(switches, path(m, stop, f, z0, v0, switches)[0], strict=True))
    states, _ = path(m, stop, f, z0, v0, ends)
    if offset > 0.0 and s * v0 < 0.0:  # free approach: touchdown where the parabola meets the stop
        q, u, acc = s * (z0 - p), s * v0, s * f / m  # mirrored to a floor: q > 0, u < 0
        assert switches[0] == pytest.approx(2.0 * q / (-u + math.sqrt(u * u - 2.0 * acc * q)), rel=1e-9)
    for i in range(periods):
        peak, modes = mass.advance_period(f, h, n)
        seg = states[i * n : (i + 1) * n]
        assert (mass.z, mass.v) == pytest.approx(seg[-1], abs=1e-9), i
        on = [stop.engaged(zj, vj) for zj, vj in seg]
        assert modes == (bit if any(on) else 0) | (1 if not all(on) else 0), i
        forces = [abs(stop.force(zj, vj)) for (zj, vj), o in zip(seg, on, strict=True) if o]
        # touchdowns inside the period: the force right after the switch is the damper's jump R|v|
        t0, t1 = i * n * h, (i + 1) * n * h
        forces += [abs(stop.force(*zv)) for ts, zv in at_switch.items() if t0 < ts <= t1 and side_in(stop, zv)]
        if ceiling:
            forces = []  # the peak is that of the watched stop 0, the untouched floor
        assert peak == pytest.approx(max(forces, default=0.0), rel=1e-6, abs=1e-6), i


def side_in(stop: RefStop, zv: tuple[float, float]) -> bool:
    """At a switch, the mass moves into the stop (a touchdown), not out of it."""
    return stop.side * zv[1] < 0.0


def test_plant_time_starts_at_t0_and_is_computed():
    """t_k = t0 + k T for sample() and t (not accumulated): exactly 2.0 + k * 1e-3."""
    plant = HopperPlant(RobotParams(), G, T, SUB, InitialState(0.5, 0.0, 1.0, 0.0, t0=2.0))
    assert plant.sample().t == plant.t == 2.0
    for k in range(1, 1001):
        plant.step(0.0)
        assert plant.sample().t == plant.t == 2.0 + k * T


@pytest.mark.parametrize("command", [1e4, -1e4])
def test_saturated_command_moves_the_masses_as_the_limit(command):
    """A command beyond robot.max_motor_force is held as +/- the limit: applied_force and the motion
    of both masses equal those of a plant commanded with the limit itself (closed form, no contact)."""
    robot = RobotParams(max_motor_force=50.0)
    plant = HopperPlant(robot, G, T, SUB, InitialState(0.7, 0.0, 1.0, 0.0))
    plant.step(command)
    lim = math.copysign(50.0, command)
    assert plant.applied_force == lim
    assert plant.toe.v == pytest.approx((lim / robot.m_t - G) * T, abs=1e-12)
    assert plant.body.v == pytest.approx((-lim / robot.m_b - G) * T, abs=1e-12)


@pytest.mark.parametrize("r", [200.0, 200.001, 199.999])
def test_transition_at_and_next_to_critical_damping(r):
    """m = 1, K = 1e4: R = 200 is exactly critical (a^2 = w0^2 in floating point), 200.001 just over-
    and 199.999 just under-damped: e^{A tau} equals scipy's expm of [[0, 1], [-K/m, -R/m]] in each case."""
    import numpy as np
    from scipy.linalg import expm

    from hopper_sim.physics.dynamics import oscillator_transition

    if r == 200.0:
        assert (r / 2.0) ** 2 - 1e4 == 0.0  # the critical branch of oscillator_transition is taken
    tau = 2.5e-4
    ref = expm(np.array([[0.0, 1.0], [-1e4, -r]]) * tau)
    assert np.allclose(np.reshape(oscillator_transition(1e4, r, 1.0, tau), (2, 2)), ref, rtol=1e-9, atol=1e-12)


def test_mass_without_stops_is_a_parabola_with_no_force_reported():
    """No stops: advance and advance_period move on the parabola and report a peak force of 0."""
    mass = PointMass(2.0, [], 1.0, 0.5)
    assert mass.advance(-4.0, 0.01) == 0.0
    assert (mass.z, mass.v) == pytest.approx((1.0 + 0.005 - 0.0001, 0.5 - 0.02), abs=1e-15)
    peak, modes = mass.advance_period(-4.0, 0.01, 3)
    assert (peak, modes) == (0.0, 1)
    assert mass.z == pytest.approx(1.0 + 0.5 * 0.04 - 0.5 * 2.0 * 0.04**2, abs=1e-12)
