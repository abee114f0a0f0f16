"""Toe reference trajectories: Eq. 26-27 for hopping, a ballistic fall then the ground for a drop."""

from __future__ import annotations

import math

from hopper_msgs.params import ScenarioParams
from hopper_msgs.types import ToeReference

from .params import ReferenceParams

SWITCH_TOL = 1e-12
"""|sin| below this counts as 0 in swi(sin(.), 0) = 1 for sin >= 0, so t = 0, 1/2, 1, ... switch on
regardless of the sign of the rounding error in sin(2 pi t + pi)."""

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_sin, _cos = math.sin, math.cos


def hop_reference(t: float, ref: ReferenceParams) -> ToeReference:
    """Eq. 26-27: y = 2A sin(2 pi f t + pi) swi, y' = 4 A pi f cos(2 pi f t + pi) swi.

    The phase is reduced modulo one period first so that long runs keep the switch instants exact.
    At t = 0 (and every integer period) swi = 1 and y' = -4 pi A f: the toe lands at that speed,
    which is the paper's 'first impact'; at half periods y' = +4 pi A f (lift-off).
    """
    freq = ref.frequency_hz
    phase = _TWO_PI * ((t * freq) % 1.0) + _PI
    s = _sin(phase)
    if s < -SWITCH_TOL:
        return ToeReference(t, 0.0, 0.0)
    two_a = 2.0 * ref.amplitude
    return ToeReference(t, two_a * s if s > 0.0 else 0.0, two_a * (_TWO_PI * freq) * _cos(phase))


def drop_reference(t: float, scenario: ScenarioParams) -> ToeReference:
    """Drop landing: the toe reference falls with the robot from ``drop_height``, then rests on the ground.

    z = max(h - g t^2 / 2, 0), z' = -g t until the touchdown time sqrt(2 h / g), then 0; with the
    robot released at rest the motor has nothing to do in flight, and at touchdown the controller is
    asked to hold the toe on the ground, as in the paper's first impact.
    """
    h, g = scenario.drop_height, scenario.g
    t_touch = math.sqrt(2.0 * h / g) if g > 0.0 else math.inf
    if t < t_touch:
        return ToeReference(t, h - 0.5 * g * t * t, -g * t)
    return ToeReference(t, 0.0, 0.0)


def toe_reference(t: float, scenario: ScenarioParams, ref: ReferenceParams) -> ToeReference:
    """The reference of the scenario (hop: Eq. 26-27; drop: :func:`drop_reference`)."""
    if scenario.name == "drop":
        return drop_reference(t, scenario)
    return hop_reference(t, ref)
