"""The three checks of the paper's bond graphs against its equations and against the core's code.

1. :func:`check_ball` (Fig. 3): the derived equations are Eq. 1-10 symbolically; integrated exactly
   per contact mode they reproduce the core's closed-form contact (``hopper_sim.physics.ball.contact_closed_form``)
   and its simulated bounces (``simulate_ball``, ``bounces``) to 1e-9.
2. :func:`check_hopper` (Fig. 6): per contact mode the derived equations are the core's Eq. 11-12 plant
   (the force laws evaluated symbolically from ``hopper_sim.physics.dynamics.Stop.force`` of a ``HopperPlant``);
   driven by the motor force a ``hopper sim`` run applied (zero-order hold), the derived plant follows
   that run within 1e-6.
3. :func:`check_admittance` (Fig. 8): Y_rob(s) from the graph against Eq. 24 (and against
   ``hopper_controller.admittance.y_rob``), term by term, and every step Eq. 13-23 of the paper's
   algebra as an identity between the graph's bond variables.

Each check returns a :class:`CheckResult`; ``ok`` is False when the graph and the paper (or the core)
disagree. Symbolic equality is ``simplify(a - b) == 0`` (``cancel`` for rational functions of s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from . import graph_path
from .equations import StateEquations, derive, initial_state, mode, swi
from .integrate import ExactIntegrator
from .model import Graph
from .transfer import S, port_model
from .yamlio import read_graph

BALL_TOL = 1e-9
HOPPER_TOL = 1e-6
ADMITTANCE_TOL = 1e-9
HOP_DURATION = 1.2
"""Seconds of the hop run: the first landing, the flight and the second touchdown (Eq. 26: 1 Hz)."""


@dataclass(frozen=True)
class Item:
    label: str
    ok: bool
    detail: str = ""


@dataclass(frozen=True)
class CheckResult:
    name: str
    title: str
    items: list[Item]
    numbers: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return all(i.ok for i in self.items)


def _zero(expr: sp.Expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


def _rational_zero(expr: sp.Expr) -> bool:
    return sp.cancel(sp.together(expr)) == 0


def ddt(eqs: StateEquations, expr: sp.Expr) -> sp.Expr:
    """Time derivative of ``expr`` along the state equations (inputs held)."""
    return sum((sp.diff(expr, x) * r for x, r in zip(eqs.states, eqs.rhs, strict=True)), sp.Integer(0))


def values_for(graph: Graph, cfg) -> dict[str, float]:
    """Numeric parameter values of ``graph`` from a RunConfig (its dotted names)."""
    flat = cfg.as_dict()
    return {sym: float(flat[name]) for sym, name in graph.parameters.items()}


def _cfg(cfg):
    if cfg is None:
        from ..report.runs import base_config

        return base_config()
    return cfg


# --- 1. the ball, Fig. 3 -----------------------------------------------------------------------


def ball_symbolic(eqs: StateEquations) -> list[Item]:
    """Eq. 1-10 with y_r = y_B = q_ground (ground at rest, V_G = 0: Eq. 2-4) and V_B = p_ball / m."""
    n = eqs.names
    m, k, b, g = (n[x] for x in ("m", "k", "b", "g"))
    p, y = n["p_ball"], n["q_ground"]
    v = p / m
    rhs = eqs.as_dict()
    f = -(b * swi(0, y) * v + k * swi(0, y) * y)  # Eq. 6 with Eq. 7-8, y_G -> y_r
    items = [
        Item("Eq. 1-4: dy_r/dt = V_B - V_G = V_B (V_G = 0)", _zero(rhs[y] - v)),
        Item("Eq. 5: m dV_B/dt = -m g + F", _zero(rhs[p] - (-m * g + eqs.outputs["F"]))),
        Item("Eq. 6-8: F = -(b swi(0,y_r) dy_r/dt + k swi(0,y_r) y_r)", _zero(eqs.outputs["F"] - f)),
    ]
    flight, contact = mode(eqs, 0), mode(eqs, 1)
    acc_f = ddt(flight, flight.as_dict()[y])
    acc_c = ddt(contact, contact.as_dict()[y])
    items.append(Item("Eq. 9 (swi = 0): m d2y_B/dt2 = -m g", _zero(m * acc_f + m * g)))
    items.append(Item("Eq. 10 (swi = 1): m y'' + b y' + k y = -m g", _zero(m * acc_c + b * v + k * y + m * g)))
    return items


def ball_single_contact(eqs: StateEquations, values: dict[str, float], v_in: float) -> tuple[float, float, float]:
    """One contact entered at ``v_in`` from y = 0, integrated exactly: (exit speed / v_in, duration, peak F)."""
    ex = ExactIntegrator(eqs, values)
    idx = {s.name: i for i, s in enumerate(eqs.states)}
    x = np.zeros(len(eqs.states))
    x[idx["p_ball"]] = -values["m"] * v_in
    force = _lambdify_output(eqs, values, "F")
    m, t, dt, peak = ex.mode_of(x), 0.0, 1e-5, 0.0
    for _ in range(100000):
        x_new, m_new, events = ex.step(x, [], dt, m)
        if events:
            te, xe, _ = events[0]
            return xe[idx["p_ball"]] / values["m"] / v_in, t + te, max(peak, abs(force(*xe)))
        x, m, t = x_new, m_new, t + dt
        peak = max(peak, abs(force(*x)))
    raise RuntimeError("the contact did not end")


def _lambdify_output(eqs: StateEquations, values: dict[str, float], name: str):
    num = {eqs.parameters[k]: v for k, v in values.items() if k in eqs.parameters}
    return sp.lambdify(eqs.states, eqs.outputs[name].xreplace(num), modules=[{"swi": _swi_num}, "math"])


def _swi_num(a: float, b: float) -> float:
    return 1.0 if a - b >= 0.0 else 0.0


def simulate_ball_derived(eqs: StateEquations, values: dict[str, float], duration: float, dt: float):
    """The derived Fig. 3 equations integrated exactly, sampled as ``hopper_sim.physics.ball.simulate_ball``
    samples (force peaks at the step end and just after every switch) -> a ``BallRun``."""
    from ..physics.ball import BallRun

    ex = ExactIntegrator(eqs, values)
    idx = {s.name: i for i, s in enumerate(eqs.states)}
    force = _lambdify_output(eqs, values, "F")
    x = np.array(initial_state(eqs, values))
    n = int(round(duration / dt)) + 1
    y, v, f, fp = (np.empty(n) for _ in range(4))
    m = ex.mode_of(x)
    for i in range(n):
        y[i], v[i], f[i] = x[idx["q_ground"]], x[idx["p_ball"]] / values["m"], force(*x)
        if i + 1 < n:
            x, m, events = ex.step(x, [], dt, m)
            fp[i] = max([abs(force(*x))] + [abs(force(*e[1])) for e in events])
        else:
            fp[i] = abs(f[i])
    return BallRun(np.arange(n) * dt, y, v, f, fp)


def check_ball(cfg=None, graph: Graph | None = None, duration: float = 2.0, dt: float = 1e-4) -> CheckResult:
    from ..physics.ball import bounces, contact_closed_form, simulate_ball

    cfg = _cfg(cfg)
    graph = read_graph(graph_path("fig3_ball")) if graph is None else graph
    eqs = derive(graph)
    items = ball_symbolic(eqs)
    values = values_for(graph, cfg)
    ball, g = cfg.ball, cfg.scenario.g
    v_in = math.sqrt(2.0 * g * ball.h)
    cf = contact_closed_form(ball, g, v_in)
    e, dur, _ = ball_single_contact(eqs, values, v_in)
    err_e, err_d = abs(e / cf.restitution - 1.0), abs(dur / cf.duration - 1.0)
    items.append(Item("one contact vs contact_closed_form: restitution", err_e < BALL_TOL, f"rel {err_e:.0e}"))
    items.append(Item("one contact vs contact_closed_form: duration", err_d < BALL_TOL, f"rel {err_d:.0e}"))
    core = simulate_ball(ball, g, duration, dt)
    mine = simulate_ball_derived(eqs, values, duration, dt)
    b_core, b_mine = bounces(core), bounces(mine)
    same_count = len(b_core) == len(b_mine) and len(b_core) > 0
    rel = max(
        (abs(getattr(p, a) / getattr(q, a) - 1.0) for p, q in zip(b_mine, b_core, strict=False)
         for a in ("apex_m", "contact_s", "peak_force_n")),
        default=math.inf,
    )
    err_y = float(np.abs(mine.y - core.y).max())
    flight = (core.y > 0.0) & (mine.y > 0.0)
    err_v_flight = float(np.abs(mine.v - core.v)[flight].max())
    err_v = float(np.abs(mine.v - core.v).max())
    items.append(Item(f"bounces vs simulate_ball ({len(b_core)} bounces: apex, contact time, peak force)",
                      same_count and rel < BALL_TOL, f"rel {rel:.0e}"))
    items.append(Item("height y_B vs simulate_ball, every sample", err_y < BALL_TOL, f"{err_y:.0e} m"))
    items.append(Item("velocity V_B vs simulate_ball, samples in flight", err_v_flight < BALL_TOL,
                      f"{err_v_flight:.0e} m/s"))
    numbers = {"restitution_rel": err_e, "duration_rel": err_d, "bounce_rel": rel, "y_abs": err_y,
               "v_flight_abs": err_v_flight, "v_abs_all": err_v, "bounces": float(len(b_core))}
    return CheckResult("ball", "Fig. 3 ball vs Eq. 1-10 and hopper_sim.physics.ball", items, numbers)


# --- 2. the hopper, Fig. 6 ---------------------------------------------------------------------

TOE_MODES = ("free", "ground", "upper stop")
BODY_MODES = ("free", "lower stop", "upper stop")


def core_stop_forces(robot, g: float, sym: dict[str, sp.Symbol]):
    """The stops of a core ``HopperPlant`` with their numbers replaced by the graph's symbols, and the
    force law ``Stop.force`` of each, evaluated symbolically when engaged: {mass: [(stop, force(z, v))]}."""
    from ..physics.plant import HopperPlant, InitialState

    plant = HopperPlant(robot, g, 1e-3, 1, InitialState(0.5, 0.0, 1.0, 0.0))
    by_value = {0.0: sp.Integer(0), robot.z_tus: sym["z_tus"], robot.z_bls: sym["z_bls"], robot.z_bus: sym["z_bus"]}
    out = {}
    for mass, pm in (("toe", plant.toe), ("body", plant.body)):
        laws = []
        for stop in pm.stops:
            if stop.k != robot.k_g or stop.r != robot.r_g or stop.p not in by_value:
                raise ValueError(f"core stop {stop} does not use K_g, R_g and a limiter height")
            s = replace(stop, p=by_value[stop.p], k=sym["k_g"], r=sym["r_g"])
            z, v, d = sp.Symbol("z"), sp.Symbol("v"), sp.Symbol("d", nonnegative=True)
            engaged = sp.sympify(s.force(s.p - s.side * d, v)).xreplace({d: s.side * (s.p - z)})
            free = sp.sympify(s.force(s.p + s.side * (d + 1), v))  # strictly outside the stop
            laws.append((s, sp.expand(engaged), free))
        out[mass] = laws
    return out


def hopper_modes(eqs: StateEquations) -> dict[tuple[str, str], dict[sp.Expr, int]]:
    """The nine contact modes (toe x body) as swi assignments of the Fig. 6 equations."""
    n = eqs.names
    ground, toe_stop = swi(0, n["q_ground"]), swi(n["q_toe_stop"], 0)
    floor, ceiling = swi(0, n["q_body_floor"]), swi(n["q_body_ceiling"], 0)
    toe = {"free": (0, 0), "ground": (1, 0), "upper stop": (0, 1)}
    body = {"free": (0, 0), "lower stop": (1, 0), "upper stop": (0, 1)}
    return {(a, b): {ground: toe[a][0], toe_stop: toe[a][1], floor: body[b][0], ceiling: body[b][1]}
            for a in TOE_MODES for b in BODY_MODES}


def hopper_symbolic(eqs: StateEquations, cfg) -> list[Item]:
    """Per mode: m_t z_t'' and m_b z_b'' of the graph equal Eq. 11-12 with the core's stop forces."""
    n = eqs.names
    m_t, m_b, g, f_m = n["m_t"], n["m_b"], n["g"], n["F_m"]
    z_t, v_t, z_b, v_b = sp.symbols("z_t v_t z_b v_b")
    to_core = {n["q_ground"]: z_t, n["q_toe_stop"]: z_t - n["z_tus"], n["q_body_floor"]: z_b - n["z_bls"],
               n["q_body_ceiling"]: z_b - n["z_bus"], n["p_toe"]: m_t * v_t, n["p_body"]: m_b * v_b}
    laws = core_stop_forces(cfg.robot, cfg.scenario.g, n)
    idx_toe = {"free": None, "ground": 0, "upper stop": 1}
    idx_body = {"free": None, "lower stop": 0, "upper stop": 1}
    items = []
    for (tm, bm), table in hopper_modes(eqs).items():
        eq = mode(eqs, table).as_dict()
        ok = True
        for name, (p, z, v, i, ext) in {
            "toe": (n["p_toe"], z_t, v_t, idx_toe[tm], f_m - m_t * g),  # Eq. 12
            "body": (n["p_body"], z_b, v_b, idx_body[bm], -f_m - m_b * g),  # Eq. 11
        }.items():
            stops = laws[name]
            force = sum((law[1] if j == i else law[2] for j, law in enumerate(stops)), sp.Integer(0))
            core_rhs = ext + force.xreplace({sp.Symbol("z"): z, sp.Symbol("v"): v})
            ok &= _zero(eq[p].xreplace(to_core) - core_rhs)  # m z'' = dp/dt
        for q, v in ((n["q_ground"], v_t), (n["q_toe_stop"], v_t), (n["q_body_floor"], v_b),
                     (n["q_body_ceiling"], v_b)):
            ok &= _zero(eq[q].xreplace(to_core) - v)  # dz/dt = v
        items.append(Item(f"Eq. 11-12, toe {tm}, body {bm}", bool(ok)))
    return items


def core_external_forces(cfg, f_m: float = 13.0) -> tuple[float, float]:
    """(toe, body) net force of the core plant with both masses free, from one step's velocity change."""
    from ..physics.plant import HopperPlant, InitialState

    r, period = cfg.robot, 1e-3
    plant = HopperPlant(r, cfg.scenario.g, period, 1, InitialState(0.5, 0.0, 1.0, 0.0))
    plant.step(f_m)
    return r.m_t * plant.toe.v / period, r.m_b * plant.body.v / period


def drive_hopper(eqs: StateEquations, values: dict[str, float], log, robot, substeps: int) -> np.ndarray:
    """The derived Fig. 6 plant driven by ``log.f_applied`` (held per period) from the log's first sample;
    returns per sample |derived - log| of (z_t, v_t, z_b, v_b, F_env) as rows."""
    ex = ExactIntegrator(eqs, values, ("F_m",))
    names = [s.name for s in eqs.states]
    r = robot

    def state(i: int) -> np.ndarray:
        d = {"p_toe": r.m_t * log.v_t[i], "p_body": r.m_b * log.v_b[i], "q_ground": log.z_t[i],
             "q_toe_stop": log.z_t[i] - r.z_tus, "q_body_floor": log.z_b[i] - r.z_bls,
             "q_body_ceiling": log.z_b[i] - r.z_bus}
        return np.array([d[k] for k in names])

    f_env = _lambdify_output(eqs, values, "F_env")
    at = {k: names.index(k) for k in names}
    x, m = state(0), None
    h = float(log.t[1] - log.t[0]) / substeps
    rows = []
    for k in range(len(log.t)):
        rows.append([abs(x[at["q_ground"]] - log.z_t[k]), abs(x[at["p_toe"]] / r.m_t - log.v_t[k]),
                     abs(x[at["q_body_floor"]] + r.z_bls - log.z_b[k]), abs(x[at["p_body"]] / r.m_b - log.v_b[k]),
                     abs(f_env(*x) - log.f_contact[k])])
        for _ in range(substeps):
            x, m, _ = ex.step(x, [log.f_applied[k]], h, m)
    return np.array(rows)


def check_hopper(cfg=None, graph: Graph | None = None, duration: float = HOP_DURATION) -> CheckResult:
    from ..closed_loop import simulate

    cfg = _cfg(cfg)
    graph = read_graph(graph_path("fig6_hopper")) if graph is None else graph
    eqs = derive(graph)
    r, g = cfg.robot, cfg.scenario.g
    if r.contact_law != "paper":
        item = Item(f"robot.contact_law is {r.contact_law!r}: the graph has the paper's swi law (Eq. 7-8) only", False)
        return CheckResult("hopper", "Fig. 6 hopper vs Eq. 11-12 and hopper_sim.physics.plant", [item])
    items = hopper_symbolic(eqs, cfg)
    toe_f, body_f = core_external_forces(cfg)
    ok_ext = math.isclose(toe_f, 13.0 - r.m_t * g, rel_tol=1e-9) and math.isclose(body_f, -13.0 - r.m_b * g,
                                                                                  rel_tol=1e-9)
    items.append(Item("core plant: +F_m - m_t g on the toe, -F_m - m_b g on the body (one free step)", ok_ext))
    log = simulate(cfg, duration)
    errs = drive_hopper(eqs, values_for(graph, cfg), log, r, cfg.sim.substeps)
    worst = errs.max(axis=0)
    labels = ("z_t m", "v_t m/s", "z_b m", "v_b m/s", "F_env N")
    motion = float(worst[:4].max())
    items.append(Item(f"{duration:g} s of `hopper sim` (hop, f_applied held): z_t, v_t, z_b, v_b",
                      motion < HOPPER_TOL, f"max {motion:.0e}"))
    items.append(Item("ground force F_env of that run", worst[4] < HOPPER_TOL, f"max {worst[4]:.0e} N"))
    numbers = {f"max_{lab.split()[0]}": float(w) for lab, w in zip(labels, worst, strict=True)}
    numbers["contact_samples"] = float(np.count_nonzero(log.z_t <= 0.0))
    numbers["limiter_samples"] = float(np.count_nonzero(log.limiter))
    return CheckResult("hopper", "Fig. 6 hopper vs Eq. 11-12 and hopper_sim.physics.plant", items, numbers)


# --- 3. the admittance, Fig. 8 -----------------------------------------------------------------


def paper_y_rob(sym: dict[str, sp.Symbol]) -> sp.Expr:
    """Eq. 24: Y = P_t [1 + mu_H C (1 - alpha) P_b] / [1 + mu_H C P_t + mu_H C (1 - alpha) P_b]."""
    p_t, p_b, c = _paper_blocks(sym)
    mu, al = sym["mu_h"], sym["alpha"]
    return p_t * (1 + mu * c * (1 - al) * p_b) / (1 + mu * c * p_t + mu * c * (1 - al) * p_b)


def _paper_blocks(sym):
    s = S
    p_t, p_b = 1 / (sym["m_t"] * s), 1 / (sym["m_b"] * s)  # Eq. 14, 20
    c = (sym["m_c"] * s**2 + sym["r_c"] * s + sym["k_c"]) / s  # Eq. 15
    return p_t, p_b, c


def paper_algebra(pm) -> list[Item]:
    """Every step of Section 5 (Eq. 13-24) as an identity between the graph's bond variables (Laplace,
    zero initial state, weights and reference left out as the paper does)."""
    n = pm.eqs.names
    p_t, p_b, c = _paper_blocks(n)
    mu, al = n["mu_h"], n["alpha"]
    e, f = (lambda i: pm[f"e_{i}"]), (lambda i: pm[f"f_{i}"])
    steps = [
        ("Eq. 13: E12 = E14 - E15", e(12) - (e(14) - e(15))),
        ("Eq. 14: E14 = M_t s F14 = F14 / P_t", e(14) - f(14) / p_t),
        ("Eq. 15: E1 = F1 (M_c s^2 + R_c s + K_c) / s", e(1) - f(1) * c),
        ("Eq. 16: E15 = mu_H E1", e(15) - mu * e(1)),
        ("Eq. 17: f1 - f2 + f3 + f22 = 0 (f2 = 0)", f(1) - f(2) + f(3) + f(22)),
        ("Eq. 18: F1 = (1 - alpha) F17 - F14", f(1) - ((1 - al) * f(17) - f(14))),
        ("Eq. 19: E15 = mu_H C [(1 - alpha) F17 - F14]", e(15) - mu * c * ((1 - al) * f(17) - f(14))),
        ("Eq. 20: F17 = E17 / (M_b s) = P_b E17", f(17) - p_b * e(17)),
        ("Eq. 21: E17 = -E15", e(17) + e(15)),
        ("Eq. 21: E17 = E12 - E14", e(17) - (e(12) - e(14))),
        ("Eq. 22: F17 = P_b (E12 - E14)", f(17) - p_b * (e(12) - e(14))),
        ("Eq. 23: E12 = F14/P_t - mu_H C [P_b (1 - alpha)(E12 - F14/P_t) - F14]",
         e(12) - (f(14) / p_t - mu * c * (p_b * (1 - al) * (e(12) - f(14) / p_t) - f(14)))),
        ("Eq. 23, simplified: E12 [1 + mu_H C (1-alpha) P_b] = F14 [1/P_t + mu_H C + mu_H C (1-alpha) P_b/P_t]",
         e(12) * (1 + mu * c * (1 - al) * p_b) - f(14) * (1 / p_t + mu * c + mu * c * (1 - al) * p_b / p_t)),
        ("Eq. 24: Y_rob = F14 / E12", f(14) / e(12) - paper_y_rob(n)),
    ]
    return [Item(label, _rational_zero(expr)) for label, expr in steps]


def coefficients(expr: sp.Expr) -> tuple[list[sp.Expr], list[sp.Expr]]:
    """Numerator and denominator coefficients in s (highest power first) of ``expr`` in sympy's canonical
    cancelled form (polynomial coefficients in the parameters), signed so the denominator leads with +."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    pn, pd = sp.Poly(num, S), sp.Poly(den, S)
    sign = -1 if sp.expand(pd.LC()).could_extract_minus_sign() else 1
    return [sp.expand(sign * c) for c in pn.all_coeffs()], [sp.expand(sign * c) for c in pd.all_coeffs()]


def admittance_terms(y_graph: sp.Expr, y_paper: sp.Expr) -> list[Item]:
    """Term by term: the coefficient of each power of s in numerator and denominator (the paper's form
    scaled by one constant so that the leading denominator coefficients match)."""
    (ng, dg), (np_, dp) = coefficients(y_graph), coefficients(y_paper)
    if len(ng) != len(np_) or len(dg) != len(dp):
        return [Item("Y_rob degrees (numerator, denominator)", False,
                     f"graph {len(ng) - 1}, {len(dg) - 1}; Eq. 24 {len(np_) - 1}, {len(dp) - 1}")]
    scale = sp.cancel(dg[0] / dp[0])
    items = []
    for part, a, b in (("numerator", ng, np_), ("denominator", dg, dp)):
        deg = len(a) - 1
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            same = _rational_zero(x - scale * y)
            items.append(Item(f"Y_rob {part}, s^{deg - i}: {sp.sstr(x)}", same,
                              "" if same else f"Eq. 24 has {sp.sstr(sp.cancel(scale * y))}"))
    return items


def check_admittance(cfg=None, graph: Graph | None = None) -> CheckResult:
    from hopper_controller.admittance import y_rob

    cfg = _cfg(cfg)
    graph = read_graph(graph_path("fig8_impedance")) if graph is None else graph
    pm = port_model(graph)
    n = pm.eqs.names
    y_graph = pm[graph.port.output] / pm["e_12"] if "e_12" in pm._vars else pm[graph.port.output]
    y_paper = paper_y_rob(n)
    items = [Item("Y_rob(s) of the graph = Eq. 24", _rational_zero(y_graph - y_paper),
                  f"graph: {sp.sstr(sp.factor(y_graph))}")]
    items += admittance_terms(y_graph, y_paper)
    items += paper_algebra(pm)
    # The implementation of Eq. 24 against the graph, numerically.
    values = values_for(graph, cfg)
    worst = 0.0
    for alpha in (1.0, 0.5, 0.0):
        num = {n[k]: v for k, v in values.items() if k in n} | {n["alpha"]: alpha}
        yg = sp.lambdify(S, y_graph.xreplace(num), "numpy")
        for freq in (0.1, 1.0, 10.0, 100.0):
            s = 2j * math.pi * freq
            ref = complex(y_rob(s, alpha, cfg.robot.m_b, cfg.robot.m_t, cfg.impedance))
            worst = max(worst, abs(complex(yg(s)) / ref - 1.0))
    items.append(Item("hopper_controller.admittance.y_rob vs the graph (alpha 1, 0.5, 0; 0.1-100 Hz)",
                      worst < ADMITTANCE_TOL, f"rel {worst:.0e}"))
    caus = pm.eqs.causality
    numbers = {"y_rob_rel": worst, "derivative_causality": float(len(caus.derivative))}
    return CheckResult("admittance", "Fig. 8 Y_rob(s) vs Eq. 13-24 and hopper_controller.admittance", items,
                       numbers)


CHECKS = (check_ball, check_hopper, check_admittance)


def run_checks(cfg=None) -> list[CheckResult]:
    cfg = _cfg(cfg)
    return [c(cfg) for c in CHECKS]
