"""Estimated state vs ground truth: a bag of a run through the hardware driver and the device emulator.

The bag's state topics hold what the controller used (the driver's estimate); its ``truth/*`` topics
(:mod:`hopper_sim.bag.truth`) what the emulated robot did, one sample per device period, stamped with
the driver's mapping of device time onto the host clock, as measured by the emulator. The two mappings
differ by a near-constant offset (how late the host read the frame that set its mapping: 0.05-1 ms),
so each estimated sample is paired with the truth sample nearest in stamp after removing the median
offset of the pairs; how far the pairs stay from that median is reported. An offset near or beyond half
a period would pair every sample with a neighbouring period, so the pairing is then checked on a signal
both sides know exactly: the force the drive reports it held (``plant/applied_force``, from the frame
the state was estimated from, in mN) against the truth's; of the pairings shifted by -50..50 periods the
one where they agree most is taken (no shift on a tie), and the share that agrees is reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .metrics import CONTACT_TOL_M, controlled_window

ERROR_SIGNALS = (
    ("z_b", "body height", "mm", 1e3),
    ("v_b", "body velocity", "m/s", 1.0),
    ("z_t", "toe height", "mm", 1e3),
    ("v_t", "toe velocity", "m/s", 1.0),
    ("f_contact", "contact force", "N", 1.0),
)
"""(signal, name, unit, factor from SI to the unit) of the estimation error table."""


@dataclass
class Pairing:
    """Truth samples paired with the estimated ones."""

    index: np.ndarray
    """Index into the truth arrays of each estimated sample's pair."""
    offset_s: float
    """Median (estimated stamp - truth stamp) of the pairs."""
    deviation_s: float
    """Largest |estimated stamp - truth stamp - offset|."""
    inside: np.ndarray
    """Estimated samples inside the truth's time span (the others have no truth: before the release, after
    the emulator stopped)."""
    shift: int = 0
    """Periods the applied-force check moved the stamp pairing by."""
    applied_agree: float | None = None
    """Share of the pairs whose applied force agrees (None: not checked)."""


@dataclass
class SignalError:
    rms: float
    max_abs: float
    """Largest |estimated - true|."""


SHIFTS = range(-50, 51)
"""Periods by which the stamp pairing may be off, checked with the applied force (up to 24 ms was seen here:
the host read the frame that set its mapping that late, on a machine at load 10)."""
APPLIED_TOL_N = 1e-3
"""The frame reports the applied force in mN: a pair agrees if the bag's and the truth's differ by at most this."""


def pair(
    t_est: np.ndarray, t_true: np.ndarray, period: float, f_est: np.ndarray | None = None,
    f_true: np.ndarray | None = None,
) -> Pairing:
    """The truth sample of each estimated stamp; ``f_est``/``f_true``: the applied force of both, to check the
    pairing (module docstring)."""
    t_est, t_true = np.asarray(t_est, dtype=float), np.asarray(t_true, dtype=float)
    if len(t_true) == 0:
        raise ValueError("the ground truth is empty")
    inside = (t_est >= t_true[0] - period / 2) & (t_est <= t_true[-1] + period / 2)
    first = _nearest(t_true, t_est)
    offset = float(np.median((t_est - t_true[first])[inside])) if inside.any() else 0.0
    index = _nearest(t_true, t_est - offset)
    shift, agree = 0, None
    if f_est is not None and f_true is not None and inside.any():
        f_est, f_true = np.asarray(f_est), np.asarray(f_true)
        last = len(t_true) - 1

        def agreeing(index: np.ndarray, keep: np.ndarray) -> float:
            return float(np.mean(np.abs(f_est[keep] - f_true[np.clip(index[keep], 0, last)]) <= APPLIED_TOL_N))

        shift = max(SHIFTS, key=lambda s: (agreeing(index + s, inside), -abs(s)))
        if shift:  # the offset is that many periods larger: pair again with it
            offset = float(np.median((t_est - t_true[np.clip(index + shift, 0, last)])[inside]))
            index = _nearest(t_true, t_est - offset)
            inside = (t_est - offset >= t_true[0] - period / 2) & (t_est - offset <= t_true[-1] + period / 2)
        agree = agreeing(index, inside)
    residual = (t_est - offset - t_true[index])[inside]
    deviation = float(np.max(np.abs(residual))) if residual.size else 0.0
    return Pairing(index, offset, deviation, inside, shift, agree)


def _nearest(t_true: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Index of the element of the sorted ``t_true`` nearest to each ``t``."""
    if len(t_true) == 1:
        return np.zeros(len(t), dtype=int)
    right = np.clip(np.searchsorted(t_true, t), 1, len(t_true) - 1)
    left = right - 1
    return np.where(t - t_true[left] <= t_true[right] - t, left, right)


def landing_force_window(signals: dict, dt: float) -> tuple[float, float] | None:
    """(min, max) sampled ground force over the first landing's controlled window (touchdown + 10 ms until
    the body stops falling, as :mod:`~hopper_sim.analysis.metrics` defines it), or None without one."""
    z_t, v_b, f = (np.asarray(signals[k]) for k in ("z_t", "v_b", "f_contact"))
    contact = np.flatnonzero(z_t <= CONTACT_TOL_M)
    if contact.size == 0:
        return None
    start, stop = controlled_window(v_b, int(contact[0]), len(z_t), dt)
    window = f[start:stop]
    return (float(window.min()), float(window.max())) if window.size else None


def estimation_errors(est: dict, true: dict, pairing: Pairing) -> dict[str, SignalError]:
    """RMS and largest |estimated - true| of each :data:`ERROR_SIGNALS` signal over the paired samples."""
    out = {}
    for name, *_ in ERROR_SIGNALS:
        e = np.asarray(est[name])[pairing.inside] - np.asarray(true[name])[pairing.index[pairing.inside]]
        out[name] = SignalError(float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e)))) if e.size else SignalError(
            float("nan"), float("nan"))
    return out


def true_signals(est: dict, true: dict, pairing: Pairing) -> dict[str, np.ndarray]:
    """The truth on the estimated samples (inside the truth's span), with the bag's reference and alpha:
    what :func:`~hopper_sim.analysis.metrics.run_metrics` needs for the metrics of the true motion."""
    keep = pairing.inside
    idx = pairing.index[keep]
    out = {name: np.asarray(true[name])[idx] for name in ("z_b", "v_b", "z_t", "v_t", "f_contact")}
    out["t"] = np.asarray(est["t"])[keep]
    out["f_applied"] = np.asarray(true["f_applied"])[idx]
    for name in ("z_ref", "v_ref", "f_motor", "alpha"):
        if name in est:
            out[name] = np.asarray(est[name])[keep]
    return out


def format_errors(errors: dict[str, SignalError], pairing: Pairing, period: float) -> str:
    n = int(pairing.inside.sum())
    lines = [
        f"estimation error (estimated - true) over {n} samples the controller used; paired by stamp with the"
        f" truth of their device period (offset {pairing.offset_s * 1e3:.3f} ms, largest deviation"
        f" {pairing.deviation_s * 1e3:.3f} ms of the {period * 1e3:g} ms period"
        + ("" if pairing.applied_agree is None else f"; the drive's reported force equals the truth's in"
           f" {pairing.applied_agree * 100:.1f} % of the pairs" + (f", shifted {pairing.shift:+d}" if pairing.shift
                                                                 else ""))
        + ")",
        f"{'signal':<15} {'RMS':>10} {'max':>10}",
    ]
    for name, label, unit, factor in ERROR_SIGNALS:
        e = errors[name]
        lines.append(f"{label + ' ' + unit:<15} {e.rms * factor:>10.3f} {e.max_abs * factor:>10.3f}")
    return "\n".join(lines)
