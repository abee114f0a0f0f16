"""Driving-point admittance of the controlled robot at the toe-ground port, Eq. 24."""

from __future__ import annotations

import numpy as np

from .params import ImpedanceParams


def controller_tf(s: np.ndarray, imp: ImpedanceParams) -> np.ndarray:
    """C(s) = (M_c s^2 + R_c s + K_c) / s, Eq. 15."""
    return (imp.m_c * s * s + imp.r_c * s + imp.k_c) / s


def y_rob(s: np.ndarray | complex, alpha: float, m_b: float, m_t: float, imp: ImpedanceParams) -> np.ndarray:
    """Y_rob(s) = P_t [1 + mu_H C (1 - alpha) P_b] / [1 + mu_H C P_t + mu_H C (1 - alpha) P_b], Eq. 24.

    P_t = 1/(m_t s), P_b = 1/(m_b s) (Eq. 14, 20): toe velocity per unit ground force, weights left
    out as in the paper.
    """
    s = np.asarray(s, dtype=complex)
    p_t = 1.0 / (m_t * s)
    p_b = 1.0 / (m_b * s)
    muc = imp.mu_h * controller_tf(s, imp)
    return p_t * (1.0 + muc * (1.0 - alpha) * p_b) / (1.0 + muc * p_t + muc * (1.0 - alpha) * p_b)
