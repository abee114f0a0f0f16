"""The closed loop through a robot interface without DDS: read -> reference -> controller -> write.

With the ``hopper_hw`` driver and the device emulator this runs the controller against the
emulated board exactly as the plant node would (same control law, same reference), in one process;
:func:`truth_log` turns the emulator's ground truth into a :class:`RunLog` for the same analysis as
``hopper sim`` (:func:`hopper_sim.analysis.landings.check_landing`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np

from hopper_controller.controller import HopperController
from hopper_msgs.robot_interface import RobotInterface

from ..closed_loop import SIGNALS, RunLog, _reference_of
from ..config import RunConfig


def run_interface_loop(cfg: RunConfig, robot: RobotInterface, duration: float | None = None) -> RunLog:
    """Activate ``robot``, run the controller for ``duration`` s of its samples, deactivate.

    Time is the robot's own stamp, from its first sample after activation (the release).
    """
    duration = cfg.sim.duration if duration is None else duration
    n = int(round(duration * cfg.timing.control_rate_hz))
    ctrl = HopperController(cfg.controller_config())
    reference = _reference_of(cfg)
    rows: list[tuple] = []
    robot.activate()
    try:
        t0 = None
        for _ in range(n):
            st = robot.read(time.monotonic())
            t0 = st.t if t0 is None else t0
            st = st._replace(t=st.t - t0)
            ref = reference(st.t)
            out = ctrl.step(st, ref)
            robot.write(out.f_motor)
            applied = robot.applied_force
            rows.append((*st, ref.z, ref.v, out.f_motor, out.alpha, 0.0 if applied is None else applied,
                         st.f_contact, False))
    finally:
        robot.deactivate()
    table = np.array(rows, dtype=float).reshape(-1, len(SIGNALS))
    cols = {name: table[:, i].copy() for i, name in enumerate(SIGNALS)}
    cols["limiter"] = cols["limiter"].astype(bool)
    return RunLog(**cols)


def truth_log(truth: Mapping[str, np.ndarray]) -> RunLog:
    """The emulator's ground truth (``emulator.truth`` npz) of the released robot, one row per period."""
    t = np.asarray(truth["t"])
    keep = np.flatnonzero(np.asarray(truth["released"]) > 0)
    _, first = np.unique(t[keep], return_index=True)
    idx = keep[np.sort(first)]
    n = len(idx)
    zeros = np.zeros(n)
    return RunLog(
        t=t[idx], z_b=truth["z_b"][idx], v_b=truth["v_b"][idx], z_t=truth["z_t"][idx], v_t=truth["v_t"][idx],
        f_contact=truth["f_contact"][idx], z_ref=zeros, v_ref=zeros, f_motor=zeros, alpha=zeros + 1.0,
        f_applied=truth["f_applied"][idx], f_peak=truth["f_peak"][idx], limiter=truth["limiter"][idx] > 0,
    )
