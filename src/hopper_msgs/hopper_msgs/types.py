"""Plain data exchanged between plant, reference and controller (ROS-free).

These are the core's view of one control sample; :mod:`hopper_msgs.ros.conversions` maps them to and
from the standard messages of the topic contract. They are immutable named tuples rather than frozen
dataclasses: three are built every control sample, and a tuple is built several times faster.
"""

from __future__ import annotations

from typing import NamedTuple


class RobotState(NamedTuple):
    """One sample of the robot as a controller sees it (Eq. 11-12 state plus the force sensor).

    Heights are in the ground frame {A} (m, + up), velocities in m/s, ``f_contact`` is the ground
    reaction on the toe F_env (N, + up) as the force sensor reads it.
    """

    t: float
    z_b: float
    v_b: float
    z_t: float
    v_t: float
    f_contact: float


class ToeReference(NamedTuple):
    """Toe reference at time ``t``: position y (Eq. 26) and velocity command f_ref (Eq. 27)."""

    t: float
    z: float
    v: float


class ControlOutput(NamedTuple):
    """What the controller computed for one sample: motor force F_m (N, + on the toe) and alpha."""

    t: float
    f_motor: float
    alpha: float
