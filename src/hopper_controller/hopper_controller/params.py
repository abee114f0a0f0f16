"""Parameter groups of the controller (Table 3) and the reference (Eq. 26-27)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hopper_msgs.params import ParamGroup, param


@dataclass(frozen=True)
class ImpedanceParams(ParamGroup):
    """C(s) = (M_c s^2 + R_c s + K_c)/s and the effort amplifier mu_H, Eq. 15-16, Table 3."""

    PREFIX: ClassVar[str] = "impedance"
    mu_h: float = param(4.0, "Effort amplifier gain mu_H", min=0.0, dynamic=True)
    r_c: float = param(100.0, "Controller proportional gain R_c (resistance, N s/m)", min=0.0, dynamic=True)
    m_c: float = param(0.001, "Controller derivative gain M_c (inertia, kg)", min=0.0, dynamic=True)
    k_c: float = param(2000.0, "Controller integral gain K_c (stiffness, N/m)", min=0.0, dynamic=True)


ALPHA_INTEGRATORS = ("reset", "hold", "continuous")


@dataclass(frozen=True)
class AlphaParams(ParamGroup):
    """Body-compensation gain modulation, Eq. 25, Table 3."""

    PREFIX: ClassVar[str] = "alpha"
    f_lim: float = param(60.0, "Limiting force F_lim (N)", min=0.0, dynamic=True)
    k_ini: float = param(0.0, "Initial biasing gain K_ini", min=0.0, max=1.0, dynamic=True)
    k_gp: float = param(0.0004, "Proportional gain K_GP (1/N)", min=0.0, dynamic=True)
    k_gi: float = param(0.0002, "Integral gain K_GI (1/(N s))", min=0.0, dynamic=True)
    integrator: str = param(
        "reset",
        "Integral of (F - F_lim) while F < F_lim (the paper is silent): 'reset' to zero, 'hold' its value,"
        " or 'continuous' (always integrate, literal running integral)",
        choices=ALPHA_INTEGRATORS,
        dynamic=True,
    )
    clamp: bool = param(True, "Clamp alpha to [0, 1]", dynamic=True)


CONTROL_MODES = ("paper", "alpha_fixed", "force_limit")


PREFLIGHT_ACTIONS = ("refuse", "warn", "off")


@dataclass(frozen=True)
class ControllerParams(ParamGroup):
    """Which control law runs. 'paper' is the literal Eq. 15-25 law and the default."""

    PREFIX: ClassVar[str] = "controller"
    mode: str = param(
        "paper",
        "'paper': impedance law with Eq. 25 alpha (literal); 'alpha_fixed': alpha held at alpha_fixed;"
        " 'force_limit': the force-limiting mode (docs/reproduction.md)",
        choices=CONTROL_MODES,
    )
    alpha_fixed: float = param(1.0, "alpha used by mode 'alpha_fixed'", min=0.0, max=1.0, dynamic=True)
    preflight: str = param(
        "refuse",
        "Stability pre-flight of the sampled loop at start (hopper_controller.stability): 'refuse' an unstable"
        " rate/delay/gains (exit 2), 'warn' loudly and run, or 'off'",
        choices=PREFLIGHT_ACTIONS,
    )
    preflight_m_t: float = param(1.0, "Toe mass the pre-flight assumes (kg; Table 1 m_t)", min=0.0, min_exclusive=True)
    preflight_m_b: float = param(1.3, "Body mass the pre-flight assumes (kg; Table 1 m_b)", min=0.0, min_exclusive=True)


@dataclass(frozen=True)
class ReferenceParams(ParamGroup):
    """Toe reference: half-rectified sine of amplitude 2A (Eq. 26) and its derivative (Eq. 27).

    A is not given in the paper; the default 0.2 m (touchdown speed 4 pi A = 2.5 m/s) drives the
    landing force well above F_lim = 60 N, so the force limit is exercised.
    """

    PREFIX: ClassVar[str] = "reference"
    amplitude: float = param(0.2, "A of Eq. 26 (m): the toe rises to 2A", min=0.0, max=0.6, dynamic=True)
    frequency_hz: float = param(
        1.0, "Hop frequency (Hz); Eq. 26 uses 1 (sin(2 pi t + pi))", min=0.0, min_exclusive=True
    )


@dataclass(frozen=True)
class ForceLimitParams(ParamGroup):
    """Admittance loop of the force-limiting mode (controller.mode 'force_limit'; F_lim is alpha.f_lim).

    f_ref = yield_ratio v_t + admittance_gain (F - F_lim) + admittance_integral_gain int (F - F_lim) dt
    while the body falls after touchdown (hopper_controller/force_limit.py).
    """

    PREFIX: ClassVar[str] = "force_limit"
    admittance_gain: float = param(
        0.02, "k_f: reference flow per newton of force error F - F_lim (m/s per N)", min=0.0, max=1.0, dynamic=True
    )
    admittance_integral_gain: float = param(
        3.0, "k_i: reference flow per N s of integrated force error (m/s per N s)", min=0.0, max=100.0, dynamic=True
    )
    yield_ratio: float = param(
        0.5,
        "beta: share of the measured toe velocity the reference follows (0: stiff toe, 1: pure force loop)",
        min=0.0,
        max=1.0,
        dynamic=True,
    )
    contact_force_n: float = param(
        1.0, "Force-sensor reading that counts as touchdown (N)", min=0.0, dynamic=True
    )
