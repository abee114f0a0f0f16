"""``hopper demo`` end to end (short run): folders, bags, figures, metrics equal to the offline core."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ros_helpers import CONFIG, ros_domain_fixture  # noqa: F401 (fixture)

from hopper_sim.analysis.metrics import run_metrics
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config

HOPPER = str(Path(sys.executable).with_name("hopper"))


def test_demo_records_analyzes_and_matches_the_offline_core(ros_domain, tmp_path):
    p = subprocess.run(
        [HOPPER, "demo", "--duration", "0.4", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300, env=dict(os.environ),
    )
    assert p.returncode == 0, p.stdout + p.stderr
    (run,) = tmp_path.iterdir()
    doc = json.loads((run / "metrics.json").read_text())
    assert set(doc) == {"paper", "force_limit"}
    for mode in ("paper", "force_limit"):
        assert (run / mode / "bag" / "metadata.yaml").is_file()
        assert sorted(f.name for f in (run / mode / "figures").glob("*.png")) == [
            "fig10_body_alpha.png", "fig9_force_toe.png"
        ]
        # the demo's default scenario is the drop landing
        cfg = load_config(CONFIG, ["sim.duration=0.4", "scenario.name=drop", f"controller.mode={mode}"])
        r = cfg.robot
        offline = run_metrics(vars(simulate(cfg)), cfg.scenario.name, (r.z_bls, r.z_bus, r.z_tus))
        got = doc[mode]
        assert got["landing_peaks_N"] == pytest.approx([lg.peak_n for lg in offline.landings], abs=1e-6)
        assert got["alpha_min"] == pytest.approx(offline.alpha_min, abs=1e-9)
        assert got["toe_rms_m"] == pytest.approx(offline.toe_rms_m, abs=1e-9)
        assert got["params"]["controller.mode"] == mode
        assert got["params"]["scenario.name"] == "drop"
        assert got["landing_force_max_N"] == pytest.approx(offline.extra["landing_force_max_N"], abs=1e-6)
    assert "controller.mode = paper" in p.stdout and "controller.mode = force_limit" in p.stdout
    assert str(run) in p.stdout


def test_demo_bad_parameter_is_a_one_line_error(tmp_path):
    p = subprocess.run([HOPPER, "demo", "--set", "alpha.f_lim=-1", "--out", str(tmp_path)], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 2 and "alpha.f_lim" in p.stderr and "Traceback" not in p.stderr
    assert not any(tmp_path.iterdir())
