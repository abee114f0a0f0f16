"""``hopper analyze`` and ``hopper bag info|repair`` on bags written from an offline run (no DDS)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import write_log_bag

from hopper_sim.analysis.metrics import format_table, run_metrics
from hopper_sim.cli import main
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config


@pytest.fixture(scope="module")
def drop_bag(tmp_path_factory):
    cfg = load_config(None, ["scenario.name=drop", "sim.duration=0.5", "alpha.f_lim=70"])
    log = simulate(cfg)
    bag = tmp_path_factory.mktemp("a") / "bag"
    write_log_bag(bag, log, cfg)
    return bag, cfg, log


def test_table_and_json_are_the_offline_metrics(drop_bag, tmp_path, capsys):
    bag, cfg, log = drop_bag
    assert main(["analyze", str(bag), "--metrics-json", str(tmp_path / "m.json")]) == 0
    r = cfg.robot
    expected = run_metrics(vars(log), "drop", (r.z_bls, r.z_bus, r.z_tus))  # offline path, no bag
    out = capsys.readouterr().out
    assert format_table(expected) in out
    assert "mode paper" in out and "scenario drop" in out  # parameters came from the bag
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["landing_peaks_N"] == pytest.approx([lg.peak_n for lg in expected.landings], abs=0)
    assert doc["landing_force_max_N"] == expected.extra["landing_force_max_N"]
    assert doc["params"]["alpha.f_lim"] == 70.0


def test_figures_and_compare_offline(drop_bag, tmp_path, capsys):
    bag, _, _ = drop_bag
    figs = tmp_path / "figs"
    assert main(["analyze", str(bag), "--figures", str(figs), "--compare-offline", "--metrics-json",
                 str(tmp_path / "m.json")]) == 0
    names = sorted(p.name for p in figs.glob("*.png"))
    assert names == ["compare_offline.png", "fig10_body_alpha.png", "fig9_force_toe.png"]
    assert all((figs / n).stat().st_size > 10_000 for n in names)
    diffs = json.loads((tmp_path / "m.json").read_text())["compare_offline"]["max_abs_diff"]
    assert set(diffs) >= {"z_b", "f_contact", "alpha"} and max(diffs.values()) == 0.0  # the bag is that run


def test_compare_offline_sees_a_different_run(tmp_path, capsys):
    cfg = load_config(None, ["sim.duration=0.3"])
    log = simulate(cfg.with_values({"alpha.f_lim": 30.0}))  # recorded with other F_lim than it claims
    write_log_bag(tmp_path / "bag", log, cfg)
    args = ["analyze", str(tmp_path / "bag"), "--compare-offline", "--metrics-json", str(tmp_path / "m.json")]
    assert main(args) == 0
    diffs = json.loads((tmp_path / "m.json").read_text())["compare_offline"]["max_abs_diff"]
    assert diffs["f_contact"] > 1.0


def _cli(*args: str) -> subprocess.CompletedProcess:
    hopper = Path(sys.executable).with_name("hopper")
    return subprocess.run([str(hopper), *args], capture_output=True, text=True)


def test_bad_inputs_one_line_error_no_traceback(tmp_path, drop_bag):
    _, cfg, log = drop_bag
    (tmp_path / "file.txt").write_text("hello")
    write_log_bag(tmp_path / "noforce", log, cfg, skip=("toe/force",))
    write_log_bag(tmp_path / "cut", log, cfg)
    data = (tmp_path / "cut" / "cut.mcap").read_bytes()
    (tmp_path / "cut" / "cut.mcap").write_bytes(data[: len(data) // 2])
    cases = {
        "missing": (tmp_path / "missing", "no such file"),
        "file": (tmp_path / "file.txt", "not a rosbag2 bag"),
        "noforce": (tmp_path / "noforce", "toe/force"),
        "cut": (tmp_path / "cut", "repair"),
    }
    for name, (path, words) in cases.items():
        for verb in (["analyze"], ["bag", "info"]):
            if verb == ["bag", "info"] and name == "noforce":
                continue  # a bag without toe/force is a fine bag to list
            p = _cli(*verb, str(path))
            assert p.returncode == 2, (name, verb, p.stderr)
            assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, (name, p.stderr)
            assert words in p.stderr, (name, verb, p.stderr)


def test_repair_cli_then_analyze(tmp_path, drop_bag):
    _, cfg, log = drop_bag
    writer = write_log_bag(tmp_path / "open", log, cfg, flush_every=100)  # left open: 5 chunks, no footer
    p = _cli("bag", "repair", str(tmp_path / "open"))
    assert p.returncode == 2 and "being written by a running recorder" in p.stderr  # the writer is alive
    writer._lock.close()  # as if the recorder died: its lock is released, the file stays torn
    p = _cli("bag", "repair", str(tmp_path / "open"))
    assert p.returncode == 0 and "4500 messages kept" in p.stdout, p.stdout + p.stderr
    assert "the original is kept as" in p.stdout and (tmp_path / "open.orig").is_dir()
    p = _cli("bag", "info", str(tmp_path / "open"))
    assert "Messages:          4500" in p.stdout
    assert "Duration:          0.499000000s" in p.stdout
    del writer


def test_a_bag_with_missing_samples_is_reported_and_refused_with_strict(tmp_path, drop_bag):
    """A recorder that matched late lost the first 174 samples (the touchdown among them): analyze says how
    many samples it used and warns, and --strict refuses; a gap inside is counted as well."""
    import dataclasses

    _, cfg, log = drop_bag
    keep = np.r_[174:300, 301:len(log.t)]  # late start, and one sample lost inside
    late = dataclasses.replace(log, **{f.name: getattr(log, f.name)[keep] for f in dataclasses.fields(log)})
    write_log_bag(tmp_path / "late", late, cfg)
    p = _cli("analyze", str(tmp_path / "late"), "--metrics-json", str(tmp_path / "m.json"))
    assert p.returncode == 0, p.stderr
    assert f"{len(keep)} complete samples, t = 0.174 .. 0.499 s" in p.stdout
    assert "175 samples missing (174 missing at the start (first sample t = 0.174 s), 1 missing inside)" in p.stderr
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["samples"]["missing_start"] == 174 and doc["samples"]["missing_inside"] == 1
    p = _cli("analyze", str(tmp_path / "late"), "--strict")
    assert p.returncode == 2 and "175 samples missing" in p.stderr and "Traceback" not in p.stderr
    full = _cli("analyze", str(drop_bag[0]), "--strict")
    assert full.returncode == 0 and "warning" not in full.stderr  # a complete bag passes --strict
