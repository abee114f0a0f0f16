"""``hopper sim`` from the command line: bad input gives one clear line, good input the documented outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

HOPPER = Path(sys.executable).with_name("hopper")
ROOT = Path(__file__).resolve().parents[1]


def _hopper(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([str(HOPPER), *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def _params_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text("/**:\n  ros__parameters:\n" + body)
    return path


@pytest.mark.parametrize(
    ("body", "key"),
    [
        ("    robot:\n      m_b: -1.3\n", "robot.m_b"),
        ("    timing:\n      control_rate_hz: 0\n", "timing.control_rate_hz"),
        ("    robot:\n      mass_body: 1.3\n", "robot.mass_body"),
        ("    robot:\n      m_t: heavy\n", "robot.m_t"),
        ("    sim:\n      substeps: 2.5\n", "sim.substeps"),
    ],
    ids=["negative-mass", "zero-rate", "unknown-key", "wrong-type", "float-for-int"],
)
def test_bad_params_file_gives_one_line_naming_the_key(tmp_path, body, key):
    proc = _hopper("sim", "--duration", "0.1", "--params", str(_params_file(tmp_path, body)))
    assert proc.returncode == 2  # README: a bad parameter is one line on stderr and exit code 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert key in lines[0]
    assert proc.stdout == ""


def test_bad_set_and_missing_file_are_one_line_errors(tmp_path):
    for args, needle in [
        (["--set", "alpha.f_lim=-5"], "alpha.f_lim"),
        (["--set", "alpha.flim=5"], "alpha.flim"),
        (["--params", str(tmp_path / "nope.yaml")], "nope.yaml"),
    ]:
        proc = _hopper("sim", "--duration", "0.1", *args)
        assert proc.returncode == 2, proc.stderr
        assert "Traceback" not in proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1
        assert needle in proc.stderr


def test_hop_run_writes_metrics_json_series_and_figures(tmp_path):
    out = tmp_path / "metrics.json"
    proc = _hopper(
        "sim",
        "--duration",
        "2.2",
        "--metrics-json",
        str(out),
        "--out",
        str(tmp_path / "run.npz"),
        "--figures",
        str(tmp_path / "fig"),
        "--set",
        "alpha.f_lim=70",
    )
    assert proc.returncode == 0, proc.stderr
    assert "alpha min" in proc.stdout
    doc = json.loads(out.read_text())
    assert len(doc["landing_peaks_N"]) == 3
    assert doc["touchdowns_s"][0] == 0.0
    assert 0.0 <= doc["alpha_min"] <= 1.0
    assert doc["toe_rms_m"] > 0.0
    assert len(doc["hop_apex_m"]) == 2
    assert doc["params"]["alpha.f_lim"] == 70.0
    assert (tmp_path / "run.npz").stat().st_size > 0
    pngs = sorted(p.name for p in (tmp_path / "fig").glob("*.png"))
    assert pngs == ["fig10_body_alpha.png", "fig9_force_toe.png"]


def test_drop_and_ball_scenarios_write_their_keys(tmp_path):
    drop = tmp_path / "drop.json"
    proc = _hopper("sim", "--scenario", "drop", "--drop-height", "0.3", "--duration", "1", "--metrics-json", str(drop))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(drop.read_text())
    assert {"landing_force_max_N", "limiter_hit", "body_stopped_s", "landing_peaks_N"} <= set(doc)
    ball = tmp_path / "ball.json"
    proc = _hopper("sim", "--scenario", "ball", "--duration", "1.5", "--metrics-json", str(ball))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(ball.read_text())
    assert len(doc["bounce_heights_m"]) == len(doc["peak_forces_N"]) == len(doc["contact_durations_s"]) >= 1
    assert doc["bounce_heights_m"][0] < 1.0
