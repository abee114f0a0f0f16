"""The three checks of the paper's bond graphs (hopper_sim.bondgraph.checks), and that they can fail.

The paper's equations are transcribed here again, independently of checks.py:

* Eq. 9-10 (ball): m y'' = -m g in flight, m y'' + b y' + k y = -m g in contact (y = y_r = y_B);
* Eq. 11-12 (hopper): m_b z_b'' = -F_m - m_b g + F_bus + F_bls, m_t z_t'' = F_m + F_env - m_t g + F_tus with
  every contact force -K_g (z - Z) - R_g z' while engaged (Table 1, the ground at Z = 0);
* Eq. 24: Y = P_t [1 + mu_H C (1 - alpha) P_b] / [1 + mu_H C P_t + mu_H C (1 - alpha) P_b].

Each edit test changes one thing in a shipped graph and asserts that the derived equations change and
the check reports the disagreement.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
import sympy as sp

from hopper_sim.bondgraph import graph_path
from hopper_sim.bondgraph.checks import (
    BALL_TOL,
    HOPPER_TOL,
    check_admittance,
    check_ball,
    check_hopper,
    hopper_modes,
)
from hopper_sim.bondgraph.equations import derive, mode
from hopper_sim.bondgraph.model import Bond, GraphError
from hopper_sim.bondgraph.transfer import S, admittance
from hopper_sim.bondgraph.yamlio import loads, read_graph
from hopper_sim.report.runs import base_config


@pytest.fixture(scope="module")
def cfg():
    return base_config()


def _graph(name: str, edit=None):
    text = graph_path(name).read_text()
    return loads(edit(text) if edit else text)


# --- 1. ball -------------------------------------------------------------------------------------


def test_ball_equations_are_eq_9_and_10():
    eqs = derive(_graph("fig3_ball"))
    m, k, b, g, p, y = sp.symbols("m k b g p_ball q_ground")
    for swi_value, want in ((0, -m * g), (1, -m * g - b * p / m - k * y)):  # m V_B' = ... (Eq. 9, Eq. 10)
        rhs = mode(eqs, swi_value).as_dict()
        assert sp.simplify(rhs[p] - want) == 0
        assert sp.simplify(rhs[y] - p / m) == 0


def test_ball_check_passes_at_1e_9(cfg):
    r = check_ball(cfg)
    assert r.ok, [i for i in r.items if not i.ok]
    n = r.numbers
    assert n["bounces"] >= 2
    for key in ("restitution_rel", "duration_rel", "bounce_rel", "y_abs", "v_flight_abs"):
        assert n[key] < BALL_TOL, key


def test_dropping_the_damper_is_detected(cfg):
    damper = '  - {name: damper, type: R, value: "b*swi(0, q_ground)", label: "R: b swi(0, y_r)", at: [0.0, -1.3]}\n'
    g = _graph("fig3_ball", lambda t: t.replace("  - {id: '4', from: v_ball, to: damper}\n", "")
               .replace(damper, "").replace("F: -(e_3 + e_4)", "F: -e_3"))
    eqs = derive(g)
    assert "b" not in {s.name for s in eqs.rhs[0].free_symbols}
    r = check_ball(cfg, graph=g)
    assert not r.ok
    failed = {i.label for i in r.items if not i.ok}
    assert any(label.startswith("Eq. 10") for label in failed)
    assert any("contact_closed_form" in label for label in failed)


def test_a_ball_spring_turned_damper_is_rejected():
    """The ground C made an R: its displacement q_ground (y_r of Eq. 4) no longer exists; the file is refused."""
    with pytest.raises(GraphError, match="q_ground"):
        _graph("fig3_ball", lambda t: t.replace("{name: ground, type: C,", "{name: ground, type: R,"))


# --- 2. hopper -----------------------------------------------------------------------------------


def _eq_11_12(toe: str, body: str):
    """Eq. 11-12 per contact mode, in z, v (transcribed from the paper, Table 1 reading of the limiters)."""
    f_m, g, m_t, m_b, k, r = sp.symbols("F_m g m_t m_b k_g r_g")
    z_t, v_t, z_b, v_b, z_tus, z_bls, z_bus = sp.symbols("z_t v_t z_b v_b z_tus z_bls z_bus")
    f_env = -k * z_t - r * v_t if toe == "ground" else 0
    f_tus = -k * (z_t - z_tus) - r * v_t if toe == "upper stop" else 0
    f_bls = -k * (z_b - z_bls) - r * v_b if body == "lower stop" else 0
    f_bus = -k * (z_b - z_bus) - r * v_b if body == "upper stop" else 0
    return f_m + f_env - m_t * g + f_tus, -f_m - m_b * g + f_bus + f_bls


def test_hopper_equations_are_eq_11_12_in_every_mode():
    eqs = derive(_graph("fig6_hopper"))
    n = eqs.names
    z_t, v_t, z_b, v_b = sp.symbols("z_t v_t z_b v_b")
    sub = {n["q_ground"]: z_t, n["q_toe_stop"]: z_t - n["z_tus"], n["q_body_floor"]: z_b - n["z_bls"],
           n["q_body_ceiling"]: z_b - n["z_bus"], n["p_toe"]: n["m_t"] * v_t, n["p_body"]: n["m_b"] * v_b}
    modes = hopper_modes(eqs)
    assert len(modes) == 9
    for (toe, body), table in modes.items():
        rhs = mode(eqs, table).as_dict()
        want_t, want_b = _eq_11_12(toe, body)
        assert sp.simplify(rhs[n["p_toe"]].xreplace(sub) - want_t) == 0, (toe, body)
        assert sp.simplify(rhs[n["p_body"]].xreplace(sub) - want_b) == 0, (toe, body)


def test_hopper_check_passes_and_follows_hopper_sim_within_1e_6(cfg):
    r = check_hopper(cfg)
    assert r.ok, [i for i in r.items if not i.ok]
    assert sum(i.label.startswith("Eq. 11-12") for i in r.items) == 9
    n = r.numbers
    assert n["contact_samples"] > 0 and n["limiter_samples"] > 0  # the run exercises ground and limiters
    for key in ("max_z_t", "max_v_t", "max_z_b", "max_v_b", "max_F_env"):
        assert n[key] < HOPPER_TOL, key


def test_reversing_the_motor_bond_on_the_toe_is_detected(cfg):
    """Bond 15 pointing from the toe into the motor 0-junction: the toe feels -F_m, the body still -F_m."""
    g = read_graph(graph_path("fig6_hopper"))
    bonds = tuple(Bond("15", "toe_j", "motor_j") if b.id == "15" else b for b in g.bonds)
    r = check_hopper(cfg, graph=replace(g, bonds=bonds).validate())
    assert not r.ok
    assert all(not i.ok for i in r.items if i.label.startswith("Eq. 11-12"))
    assert r.numbers["max_v_t"] > HOPPER_TOL


def test_a_limiter_on_the_wrong_side_is_detected(cfg):
    """The body's lower stop switched like a ceiling: wrong in the modes with the body on a stop."""
    g = _graph("fig6_hopper", lambda t: t.replace("k_g*swi(0, q_body_floor)", "k_g*swi(q_body_floor, 0)"))
    r = check_hopper(cfg, graph=g)
    assert not r.ok


# --- 3. admittance -------------------------------------------------------------------------------


def _eq_24():
    m_t, m_b, mu, m_c, r_c, k_c, alpha = sp.symbols("m_t m_b mu_h m_c r_c k_c alpha")
    p_t, p_b, c = 1 / (m_t * S), 1 / (m_b * S), (m_c * S**2 + r_c * S + k_c) / S
    return p_t * (1 + mu * c * (1 - alpha) * p_b) / (1 + mu * c * p_t + mu * c * (1 - alpha) * p_b)


def test_fig8_admittance_is_eq_24():
    y = admittance(_graph("fig8_impedance"))
    assert sp.cancel(sp.together(y - _eq_24())) == 0


def test_admittance_check_passes(cfg):
    r = check_admittance(cfg)
    assert r.ok, [i for i in r.items if not i.ok]
    labels = [i.label for i in r.items]
    assert sum(lab.startswith("Y_rob numerator") for lab in labels) == 3
    assert sum(lab.startswith("Y_rob denominator") for lab in labels) == 4
    assert r.numbers["y_rob_rel"] < 1e-9


def test_dropping_the_alpha_gain_is_detected(cfg):
    """The body feedback without alpha (f_22 = f_17): Y_rob changes, and so do Eq. 18-19 and Eq. 24."""
    g = _graph("fig8_impedance", lambda t: t.replace("value: alpha*f_17", "value: f_17"))
    y = admittance(g)
    assert sp.cancel(sp.together(y - _eq_24())) != 0
    r = check_admittance(cfg, graph=g)
    assert not r.ok
    failed = {i.label.split(":")[0] for i in r.items if not i.ok}
    assert {"Eq. 18", "Eq. 19", "Eq. 24", "Y_rob(s) of the graph = Eq. 24"} <= failed
    assert not failed & {"Eq. 13", "Eq. 14", "Eq. 15", "Eq. 16", "Eq. 20"}  # the rest of the graph is unchanged


def test_a_missing_amplifier_gain_is_detected(cfg):
    """The motor as e_1 instead of mu_H e_1: Eq. 16 and Eq. 24 fail, term by term."""
    g = _graph("fig8_impedance", lambda t: t.replace("value: mu_h*e_1", "value: e_1"))
    r = check_admittance(cfg, graph=g)
    failed = [i.label for i in r.items if not i.ok]
    assert any(lab.startswith("Eq. 16") for lab in failed)
    assert any(lab.startswith("Y_rob numerator") or lab.startswith("Y_rob denominator") for lab in failed)
