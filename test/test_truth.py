"""The emulator's ground truth in a bag and ``hopper analyze``'s estimation error, without DDS.

The truth's stamps against the driver's mapping, its round trip through a bag, the pairing of estimated
and true samples (also when the two clocks' offset exceeds half a period), and the analysis of a bag
whose estimate differs from its truth by known amounts.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from bag_fixtures import write_log_bag

from hopper_hardware.protocol import Status
from hopper_sim.analysis.estimation import pair
from hopper_sim.analysis.metrics import format_table, run_metrics
from hopper_sim.bag.truth import TRUTH_KEY, TRUTH_QOS, TRUTH_TOPICS, read_truth, truth_messages
from hopper_sim.cli import main
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config
from hopper_sim.emulator.truth import TruthSamples, summary_json, truth_samples

T = 0.001
WALL = 1.8e9
"""A system-clock stamp (s), as the hardware driver's."""


def _npz(n: int = 6) -> dict[str, np.ndarray]:
    """An emulator truth of ``n`` frames: two before the release, a handshake frame repeating a device
    period, device time 0.5 s after boot, built late by 0.3 ms except one frame built early by 0.1 ms."""
    t_dev = 0.5 + T * np.array([0, 0, 1, 1, 2, 3][:n], dtype=float)
    late = np.full(n, 3e-4)
    late[4] = 1e-4
    released = np.array([0, 0, 1, 1, 1, 1][:n], dtype=float)
    status = np.array([0, 0, 1, 1, 1, 0][:n], dtype=float) * int(Status.ENABLED)
    truth = {
        "t": T * np.arange(n, dtype=float), "t_dev": t_dev, "t_sent": 100.0 + t_dev + late, "clock_offset": np.array(
            WALL), "released": released, "status": status, "seq": np.arange(1, n + 1, dtype=float),
        "limiter": np.array([0, 0, 0, 0, 0, 1][:n], dtype=float), "f_peak": np.arange(n, dtype=float) * 10.0,
    }
    for k, name in enumerate(("z_b", "v_b", "z_t", "v_t", "f_contact", "f_applied")):
        truth[name] = np.arange(n, dtype=float) + 10.0 * k
    return truth


def test_truth_is_stamped_as_the_driver_stamps_the_same_frames():
    """t_dev + min(t_sent - t_dev) + clock_offset: the driver's smallest receive offset, measured at sending;
    one sample per device period after the release (the first frame of a period)."""
    got = truth_samples(_npz())
    offset = 100.0 + 1e-4 + WALL
    np.testing.assert_allclose(got.signals["t"], 0.5 + T * np.array([1, 2, 3]) + offset, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(got.signals["z_b"], [2.0, 4.0, 5.0])  # frames 2, 4, 5 (3 repeats period 1)
    assert got.summary["samples"] == 3 and got.summary["stamp_offset_s"] == pytest.approx(offset, abs=1e-6)
    # the limiter of frame 5 came after the motor was disabled: the run proper did not hit it
    assert got.summary["limiter_hit"] and not got.summary["limiter_hit_enabled"]
    assert got.summary["peak_force_enabled_n"] == 40.0
    device = truth_samples(_npz(), stamp="device")  # hardware.stamp device: the board's clock
    np.testing.assert_allclose(device.signals["t"], 0.5 + T * np.array([1, 2, 3]), rtol=0, atol=1e-12)
    old = {k: v for k, v in _npz().items() if k != "t_sent"}
    with pytest.raises(ValueError, match="t_sent"):
        truth_samples(old)


def test_truth_round_trips_through_a_bag_written_after_the_run(tmp_path):
    """The recorder adds the truth after the recorded messages (stamps in the past): read back by stamp."""
    cfg = load_config(None, ["scenario.name=drop", "sim.duration=0.05"])
    log = simulate(cfg)
    writer = write_log_bag(tmp_path / "bag", log, cfg, flush_every=10**9)  # left open, as the recorder at close
    samples = truth_samples(_npz())
    for rel, (msgtype, _) in TRUTH_TOPICS.items():
        writer.add_topic(f"/hopper/{rel}", msgtype, TRUTH_QOS)
    for rel, ns, data in truth_messages(samples.signals):
        writer.write(f"/hopper/{rel}", ns, data)
    writer.set_custom_data(TRUTH_KEY, summary_json(samples))
    writer.close()
    signals, summary = read_truth(tmp_path / "bag")
    np.testing.assert_allclose(signals["t"], samples.signals["t"], rtol=0, atol=1e-6)
    for name in ("z_b", "v_b", "z_t", "v_t", "f_contact", "f_applied"):
        np.testing.assert_array_equal(signals[name], samples.signals[name], err_msg=name)
    assert summary == json.loads(summary_json(samples))
    assert read_truth(_plain_bag(tmp_path, cfg, log)) is None  # a bag without truth


def _plain_bag(tmp_path, cfg, log):
    write_log_bag(tmp_path / "plain", log, cfg)
    return tmp_path / "plain"


@pytest.mark.parametrize("offset_ms", [0.05, 0.45, 1.3, -1.7, 3.3, 12.6])
def test_pairing_finds_each_samples_device_period(offset_ms):
    """Estimated stamps = truth stamps + an offset (how late the host read the frame that set its mapping) +
    jitter, with samples missing; an offset beyond half a period fools the stamps alone, the applied force
    (reported in mN by both) finds the period."""
    rng = np.random.default_rng(4)
    t_true = WALL + T * np.arange(400)
    f_true = np.round(rng.normal(20.0, 5.0, 400), 3)
    used = np.sort(rng.choice(np.arange(5, 395), 300, replace=False))
    t_est = t_true[used] + offset_ms * 1e-3 + rng.uniform(-5e-5, 5e-5, used.size)
    got = pair(t_est - WALL, t_true - WALL, T, f_true[used], f_true)
    np.testing.assert_array_equal(got.index, used)
    assert got.applied_agree == 1.0 and got.offset_s == pytest.approx(offset_ms * 1e-3, abs=6e-5)
    assert got.deviation_s < 1e-4
    if abs(offset_ms) > 0.5:  # stamps alone pair every sample with a neighbour
        assert not np.array_equal(pair(t_est - WALL, t_true - WALL, T).index, used)


def test_analyze_prints_the_estimation_error_and_the_metrics_of_both(tmp_path, capsys):
    """An estimate that is the truth + 2 mm of body height, + 0.03 m/s of body velocity and + 0.5 N of contact
    force: the table shows exactly these (RMS = max), the truth's metrics are its own (landing peak 0.5 N
    lower), the times count from the first sample."""
    cfg = load_config(None, ["scenario.name=drop", "controller.mode=force_limit", "sim.duration=0.4"])
    true = simulate(cfg)
    est = dataclasses.replace(true, t=true.t + WALL, z_b=true.z_b + 0.002, v_b=true.v_b + 0.03,
                              f_contact=true.f_contact + 0.5)
    writer = write_log_bag(tmp_path / "bag", est, cfg, flush_every=10**9)
    signals = {"t": true.t + WALL - 4e-4, **{k: getattr(true, k) for k in ("z_b", "v_b", "z_t", "v_t", "f_contact")},
               "f_applied": true.f_applied}
    samples = TruthSamples(signals, {"samples": len(true.t), "limiter_hit_enabled": False,
                                     "peak_force_enabled_n": 123.0})
    for rel, (msgtype, _) in TRUTH_TOPICS.items():
        writer.add_topic(f"/hopper/{rel}", msgtype, TRUTH_QOS)
    for rel, ns, data in truth_messages(samples.signals):
        writer.write(f"/hopper/{rel}", ns, data)
    writer.set_custom_data(TRUTH_KEY, summary_json(samples))
    writer.close()
    assert main(["analyze", str(tmp_path / "bag"), "--metrics-json", str(tmp_path / "m.json")]) == 0
    out = capsys.readouterr().out
    assert "times below are seconds from the first sample" in out
    assert "body height mm       2.000      2.000" in out
    assert "body velocity m/s      0.030      0.030" in out
    assert "toe height mm        0.000      0.000" in out
    assert "contact force N      0.500      0.500" in out
    r = cfg.robot
    t0 = dataclasses.replace(true, t=true.t + WALL - (true.t[0] + WALL))  # what analyze shows: from sample 0
    truth_table = format_table(run_metrics(vars(t0), "drop", (r.z_bls, r.z_bus, r.z_tus)))
    assert truth_table.splitlines()[1] in out  # the truth's landing line
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["truth"]["estimation_error"]["z_b"]["rms"] == pytest.approx(0.002, abs=1e-9)
    assert doc["truth"]["pairing"]["offset_s"] == pytest.approx(4e-4, abs=1e-6)
    assert doc["truth"]["metrics"]["landing_peaks_N"][0] == pytest.approx(doc["landing_peaks_N"][0] - 0.5, abs=1e-9)
    low, high = doc["truth"]["landing_force_window_N"]
    assert low <= cfg.alpha.f_lim * 1.1 and high >= cfg.alpha.f_lim * 0.9
