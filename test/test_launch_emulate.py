"""``hopper launch --backend hopper_hw --emulate --record``: the closed loop through the driver and the device
emulator in realtime at 1 kHz (one ``control_loop`` process, the recorder, the emulator on a pty), then
``hopper analyze`` of its bag: the estimated state the controller used against the emulator's ground truth.

The emulator runs its 'sync' clock (one device period per command), so the robot's physics is 1 kHz of
device time however often this loaded machine lets the loop run: the bounds below come from the physics
of the drop and the sensors, not from the machine's speed. No timed assertions; every process started
(the launcher, and through it the loop, the recorder and the emulator) is stopped by PID by the fixture.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from ros_helpers import REPO, node_set_fixture, ros_domain_fixture  # noqa: F401 (fixtures)

from hopper_sim.analysis.landings import predict_drop
from hopper_sim.bag.reader import read_run
from hopper_sim.bag.truth import read_truth
from hopper_sim.cli import main
from hopper_sim.config import load_config

HOPPER = str(Path(sys.executable).with_name("hopper"))
DROP = ["--controller-mode", "force_limit", "--set", "scenario.name=drop", "--set", "emulator.clock=sync"]
SAFE = ["--set", "hardware.read_timeout=1.0", "--set", "hardware.device_watchdog_timeout=2.0",
        "--set", "hardware.connect_timeout=10.0"]
"""A loaded machine may not schedule the emulator or the loop for tens of ms: the link-loss and watchdog
timeouts are not what this test checks (test_hardware_faults does)."""
RUN_TIMEOUT_S = 240.0
MIN_SAMPLES = 250
"""Device periods the run must have: the landing (0.13 s) and the body's stop (0.21 s) inside. 3 wall seconds
give 1000-3000 here (the sync clock runs at the loop's pace: 30-90 % of 1 kHz on this loaded machine)."""
BAND = 0.15
"""The issue's target through driver + emulator with the default noise: F_lim +- 15 %."""


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, ros_domain):
    """One recorded drop (module scope: the launch takes ~10 s here); (bag, launcher output)."""
    from hopper_sim.system.processes import NodeSet, ros_env

    bag = tmp_path_factory.mktemp("emulate") / "bag"
    with NodeSet(env=ros_env(ros_domain), out=None, cwd=str(REPO)) as nodes:
        nodes.start("launch", [HOPPER, "launch", "--backend", "hopper_hw", "--emulate", "--record", str(bag),
                               "--duration", "3", *DROP, *SAFE])
        rc = nodes.wait("launch", RUN_TIMEOUT_S)
        out = "\n".join(nodes.children["launch"].lines)
    assert rc == 0, out[-5000:]
    return bag, out


def test_the_launch_runs_the_loop_through_the_driver_and_records_the_truth(recorded):
    bag, out = recorded
    assert "device emulator (pid" in out and "on serial /dev/pts/" in out
    assert "robot running: on the system clock" in out and "controller in this process" in out
    assert "ground truth added:" in out and "watchdog trips 0" in out
    assert "Traceback" not in out and "link lost" not in out
    # the order of the stop: the loop (0 N, motor disabled) before the emulator, the recorder last
    deactivated = out.index("robot deactivated: motor at 0 N")
    assert deactivated < out.index("device_emulator:") < out.index("ground truth added:") < out.index("bag closed")
    run = read_run(bag)
    truth, summary = read_truth(bag)
    assert run.signals["t"][0] > 1e9  # stamped on the system clock (no /clock)
    assert run.params["node.backend"] == "hopper_hw" and run.params["controller.mode"] == "force_limit"
    assert summary["samples"] > MIN_SAMPLES and not summary["limiter_hit_enabled"]
    # the recorder had the run from its first sample: the robot is still at the drop height, at rest
    cfg = load_config(None, ["scenario.name=drop"])
    h = cfg.scenario.drop_height
    assert run.signals["z_t"][0] == pytest.approx(h, abs=1e-3) and abs(run.signals["v_t"][0]) < 0.05
    assert truth["z_t"][0] == pytest.approx(h, abs=1e-3)


def test_analyze_shows_the_estimation_error_and_the_metrics_of_both(recorded, tmp_path, capsys):
    bag, _ = recorded
    assert main(["analyze", str(bag), "--metrics-json", str(tmp_path / "m.json")]) == 0
    out = capsys.readouterr().out
    assert "the estimated state the controller used" in out
    assert "estimation error (estimated - true)" in out and "ground truth (device emulator)" in out
    doc = json.loads((tmp_path / "m.json").read_text())
    cfg = load_config(None, ["scenario.name=drop", "controller.mode=force_limit"])
    f_lim, h = cfg.alpha.f_lim, cfg.scenario.drop_height
    truth = doc["truth"]
    pairing = truth["pairing"]
    assert pairing["samples"] > MIN_SAMPLES and pairing["applied_force_agrees"] > 0.95  # its own device period
    assert pairing["largest_deviation_s"] < 0.25 * cfg.timing.period
    # the controlled landing force, true and as the controller saw it: F_lim +- 15 %, no limiter
    for name, window in (("true", truth["landing_force_window_N"]), ("estimated", doc["landing_force_window_N"])):
        low, high = window
        assert (1 - BAND) * f_lim <= low and high <= (1 + BAND) * f_lim, (name, window)
    assert not truth["metrics"]["limiter_hit"] and not doc["limiter_hit"]
    assert not truth["summary"]["limiter_hit_enabled"]
    # the physics of the drop: touchdown after the free fall from h, the robot stopped by F_lim as the
    # momentum balance says (M v_td / (F_lim - M g)); times count from the first sample (the release)
    landing = truth["metrics"]["landings"][0]
    assert landing["touchdown_s"] == pytest.approx(math.sqrt(2 * h / cfg.scenario.g), abs=0.005)
    stop = predict_drop(cfg, h, f_lim).stop_time_s
    assert landing["body_stopped_s"] - landing["touchdown_s"] == pytest.approx(stop, rel=0.2)
    # the estimator's error bounds: heights to a few mm (encoder 10 um, IMU integrated over <= 0.13 s of
    # flight), velocities to a few cm/s, the force to the load cell's noise except where the contact
    # threshold (hardware.contact_on, 5 N) reports 0 for a toe just touching or just leaving
    err = truth["estimation_error"]
    assert err["z_b"]["max_abs"] < 5e-3 and err["z_t"]["max_abs"] < 5e-3
    assert err["z_b"]["rms"] < 1e-3 and err["z_t"]["rms"] < 1e-3
    assert err["v_b"]["rms"] < 0.03 and err["v_t"]["rms"] < 0.05
    noise = cfg.emulator.loadcell_noise
    assert err["f_contact"]["max_abs"] < cfg.hardware.contact_on + 5 * noise
    assert err["f_contact"]["rms"] < 1.0
    est_peak, true_peak = doc["landing_peaks_N"][0], truth["metrics"]["landing_peaks_N"][0]
    assert abs(est_peak - true_peak) < 5 * noise + 0.01
    assert np.isfinite(est_peak)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--backend", "hopper_hw", "--emulate", "--mode", "lockstep"], ("lockstep", "system clock")),
        (["--emulate", "--mode", "realtime"], ("node.backend 'sim'", "--backend hopper_hw")),
        (["--emulate", "--set", "node.backend=fake"], ("node.backend 'fake'", "--backend hopper_hw")),
    ],
    ids=["lockstep", "sim-backend", "another-driver"],
)
def test_emulate_refuses_what_cannot_work_with_one_line(args, words, tmp_path):
    import subprocess

    res = subprocess.run([HOPPER, "launch", *args], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert res.returncode == 2, res.stdout + res.stderr
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and all(w in lines[0] for w in words), res.stderr
    assert "device emulator" not in res.stdout and "[loop]" not in res.stdout  # nothing was started


def test_record_refuses_an_existing_bag(tmp_path):
    import subprocess

    (tmp_path / "bag").mkdir()
    res = subprocess.run([HOPPER, "launch", "--record", str(tmp_path / "bag")], capture_output=True, text=True,
                         timeout=120, cwd=REPO)
    assert res.returncode == 2 and "exists already" in res.stderr and "[loop]" not in res.stdout
