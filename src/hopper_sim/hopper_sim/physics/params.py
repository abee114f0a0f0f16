"""Parameter groups of the simulated robot (Table 1), the ball of Section 3 and the scenarios."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hopper_msgs.params import ParamError, ParamGroup, param

CONTACT_LAWS = ("paper", "unilateral")


@dataclass(frozen=True)
class RobotParams(ParamGroup):
    """Two-mass hopper of Section 4, Table 1. Limiter heights are in the ground frame {A}."""

    PREFIX: ClassVar[str] = "robot"
    m_b: float = param(1.3, "Body mass m_b (kg)", min=0.0, min_exclusive=True)
    m_t: float = param(1.0, "Toe (leg) mass m_t (kg)", min=0.0, min_exclusive=True)
    k_g: float = param(1.0e4, "Toe-ground (and limiter) spring K_g (N/m)", min=0.0, min_exclusive=True)
    r_g: float = param(40.0, "Toe-ground (and limiter) damper R_g (N s/m)", min=0.0)
    l_b: float = param(0.5, "Body length L_b (m): initial body height above the toe", min=0.0)
    z_bus: float = param(1.5, "Upper limit of body motion Z_bus (m, ground frame)")
    z_bls: float = param(0.2, "Lower limit of body motion Z_bls (m, ground frame)")
    z_tus: float = param(1.3, "Upper limit of toe motion Z_tus (m, ground frame)", min=0.0)
    max_motor_force: float = param(
        5000.0,
        "Motor saturation: applied force is clamped to +/- this (N; not in the paper)",
        min=0.0,
        min_exclusive=True,
    )
    contact_law: str = param(
        "paper",
        "Spring-damper law of ground and limiters: 'paper' (damper may pull) or 'unilateral'",
        choices=CONTACT_LAWS,
    )

    def check(self) -> None:
        if self.z_bls >= self.z_bus:
            raise ParamError(
                f"parameter 'robot.z_bls': lower body limit {self.z_bls:g} must be below robot.z_bus {self.z_bus:g}"
            )


@dataclass(frozen=True)
class BallParams(ParamGroup):
    """Ball on a spring-damper ground, Section 3 (Eq. 1-10)."""

    PREFIX: ClassVar[str] = "ball"
    m: float = param(1.0, "Ball mass m_B (kg)", min=0.0, min_exclusive=True)
    k: float = param(1.0e6, "Ground spring k (N/m)", min=0.0, min_exclusive=True)
    b: float = param(60.0, "Ground damper b (N s/m)", min=0.0)
    h: float = param(1.0, "Initial height h (m)", min=0.0)
    contact_law: str = param("paper", "Ground law: 'paper' or 'unilateral'", choices=CONTACT_LAWS)


@dataclass(frozen=True)
class SimParams(ParamGroup):
    """Integration of the simulated plant."""

    PREFIX: ClassVar[str] = "sim"
    substeps: int = param(
        4, "Physics sub-steps per control period (closed-form steps with event location)", min=1, max=10000
    )
    duration: float = param(5.0, "Simulated time of a run (s)", min=0.0, min_exclusive=True)
