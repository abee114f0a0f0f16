"""Bad input from the command line, everywhere: one line on stderr, exit code 2, no traceback, no work
done first; and numbers in every notation YAML and ROS accept. (Issue: fault injection found these.)"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from hopper_msgs.params import ParamError
from hopper_sim.config import load_config

HOPPER = Path(sys.executable).with_name("hopper")
ROOT = Path(__file__).resolve().parents[1]


def _hopper(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([str(HOPPER), *args], capture_output=True, text=True, timeout=120, cwd=ROOT, env=env)


def _one_line_error(p: subprocess.CompletedProcess, *phrases: str) -> None:
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr and "Traceback" not in p.stdout
    lines = [line for line in p.stderr.splitlines() if "error" in line]
    assert len(lines) == 1, p.stderr
    for phrase in phrases:
        assert phrase in lines[0], lines[0]


@pytest.mark.parametrize("text", ["1e3", "1E3", "1.0e3", "+1e3", "1000"])
def test_numbers_in_every_notation_are_numbers(tmp_path, text):
    cfg = load_config(None, [f"alpha.f_lim={text}", f"sim.substeps={text.replace('1', '4', 1)}"])
    assert cfg.alpha.f_lim == 1000.0
    assert cfg.sim.substeps == 4000
    f = tmp_path / "p.yaml"
    f.write_text(f"/**:\n  ros__parameters:\n    alpha:\n      f_lim: {text}\n")
    assert load_config(f).alpha.f_lim == 1000.0
    with pytest.raises(ParamError, match="expected an integer"):
        load_config(None, ["sim.substeps=2.5e0"])


@pytest.mark.parametrize(
    ("args", "phrases"),
    [
        (("sim", "--out", "/nonexistent-dir/x.npz"), ("--out", "does not exist")),
        (("sim", "--out", "/tmp"), ("--out", "is a directory")),
        (("sim", "--metrics-json", "/nonexistent-dir/m.json"), ("--metrics-json", "does not exist")),
        (("sim", "--figures", "/etc/hostname"), ("--figures", "is not a directory")),
        (("analyze", "nobag", "--figures", "/nonexistent-dir/f"), ("--figures", "does not exist")),
        (("demo", "--out", "/etc/hostname"), ("--out", "is not a directory")),
        (("sim", "--set", "timing.control_rate_hz=0.1"), ("sim.duration", "gives no control sample")),
        (("sim", "--duration", "1e9"), ("sim.duration", "at most 2000000")),
        (("sim", "--scenario", "drop", "--drop-height", "1.4"), ("scenario.drop_height", "robot.z_tus")),
        (("sim", "--set", "robot.k_g=1e300", "--duration", "0.05"), ("diverged", "non-finite")),
        (("launch", "--duration", "0"), ("--duration",)),
        (("launch", "--duration", "-3"), ("--duration",)),
        (("launch", "--duration", "nan"), ("--duration",)),
        (("launch", "--set", "node.backend=no_such_robot"), ("node.backend", "unknown robot interface")),
        (("bag", "play", "nobag", "--rate", "nan"), ("--rate",)),
    ],
    ids=lambda v: "-".join(v) if isinstance(v, tuple) and v and v[0] in ("sim", "launch", "bag", "analyze", "demo")
    else None,
)
def test_bad_command_lines_are_one_line_errors_before_any_work(args, phrases):
    _one_line_error(_hopper(*args), *phrases)


def test_a_bad_ros_domain_id_is_one_line(tmp_path):
    env = {**os.environ, "ROS_DOMAIN_ID": "seven"}
    for verb in (("launch",), ("demo", "--out", str(tmp_path))):
        _one_line_error(_hopper(*verb, env=env), "ROS_DOMAIN_ID='seven'")


def test_bag_play_refuses_a_start_offset_past_the_end(tmp_path):
    from bag_fixtures import write_log_bag

    from hopper_sim.closed_loop import simulate

    cfg = load_config(None, ["sim.duration=0.1"])
    write_log_bag(tmp_path / "b", simulate(cfg), cfg)
    _one_line_error(_hopper("bag", "play", str(tmp_path / "b"), "--start-offset", "5"), "past the end", "0.099")
    _one_line_error(_hopper("bag", "play", str(tmp_path / "b"), "--start-offset", "-1"), "--start-offset")


def test_hopper_run_with_an_unreadable_params_file_is_one_line():
    p = _hopper("run", "hopper_sim", "plant", "--ros-args", "--params-file", "/nonexistent.yaml")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "plant: cannot start: " in p.stderr and "params file" in p.stderr
