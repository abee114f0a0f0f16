"""hopper sweep: study spec syntax, the table (incremental, resume, failed runs), the CLI's errors,
equality with hopper sim's metrics, the maps and the progress output."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from hopper_msgs.params import ParamError
from hopper_sim.cli import main
from hopper_sim.config import load_config
from hopper_sim.sweep import SweepError, build_spec, parse_axis, parse_range, read_table, run_study
from hopper_sim.sweep.spec import Sampling, sample_points

DROP = ["--set", "scenario.name=drop", "--set", "controller.mode=force_limit", "--set", "sim.duration=0.3"]


def _drop_base(*extra: str):
    return load_config(None, ["scenario.name=drop", "controller.mode=force_limit", "sim.duration=0.3", *extra])


# --- spec ----------------------------------------------------------------------------------------


def test_grid_syntax_linear_log_and_lists():
    a = parse_axis("scenario.drop_height=0.03:0.30:10")
    assert a.scale == "lin" and len(a.values) == 10
    assert a.values[0] == 0.03 and a.values[-1] == pytest.approx(0.30) and a.values[1] == pytest.approx(0.06)
    b = parse_axis("impedance.k_c=log:1e2:1e4:5")
    assert b.scale == "log" and b.values == pytest.approx((100.0, 316.227766, 1000.0, 3162.27766, 10000.0))
    c = parse_axis("controller.mode=paper,force_limit")
    assert c.values == ("paper", "force_limit")
    d = parse_axis("timing.command_delay_samples=0:3:4")
    assert d.values == (0, 1, 2, 3) and all(type(v) is int for v in d.values)
    assert parse_axis("alpha.f_lim=40,60").values == (40.0, 60.0)  # floats for a float parameter


@pytest.mark.parametrize(
    "text, match",
    [
        ("alpha.flim=1:2:3", "unknown parameter 'alpha.flim'.*did you mean 'alpha.f_lim'"),
        ("alpha.f_lim=1:2", "expected lo:hi:n"),
        ("alpha.f_lim=1:2:x", "must be an integer"),
        ("alpha.f_lim=1:2:0", ">= 1"),
        ("alpha.f_lim=log:0:2:3", "lo, hi > 0"),
        ("alpha.f_lim", "expects name="),
        ("timing.command_delay_samples=0:1:3", "is an integer; 0.5 is not"),
        ("controller.mode=0:1:2", "takes a list"),
        ("alpha.f_lim=1,,2", "empty value"),
    ],
)
def test_bad_grid_is_a_param_error(text, match):
    with pytest.raises(ParamError, match=match):
        parse_axis(text)


def test_latin_hypercube_is_stratified_seeded_and_in_range():
    ranges = (parse_range("scenario.drop_height=0.03:0.3"), parse_range("impedance.k_c=log:100:10000"))
    pts = sample_points(Sampling("lhs", 20, 7, ranges))
    h = np.array([p["scenario.drop_height"] for p in pts])
    k = np.array([p["impedance.k_c"] for p in pts])
    assert ((h >= 0.03) & (h <= 0.3)).all() and ((k >= 100) & (k <= 10000)).all()
    # one sample per stratum in each dimension (the log range is stratified in log space)
    assert sorted(np.floor((h - 0.03) / 0.27 * 20).astype(int)) == list(range(20))
    assert sorted(np.floor(np.log10(k / 100) / 2 * 20).astype(int)) == list(range(20))
    assert sample_points(Sampling("lhs", 20, 7, ranges)) == pts
    assert sample_points(Sampling("lhs", 20, 8, ranges)) != pts
    rnd = sample_points(Sampling("random", 5, 7, ranges))
    assert len(rnd) == 5 and rnd != pts[:5]


def test_spec_points_grid_times_samples():
    spec = build_spec(_drop_base(), ["controller.mode=paper,force_limit"], "lhs:3", ["alpha.f_lim=40:80"], seed=1)
    pts = spec.points()
    assert len(pts) == 6
    assert [p["controller.mode"] for p in pts] == ["paper"] * 3 + ["force_limit"] * 3
    assert [p["alpha.f_lim"] for p in pts[:3]] == [p["alpha.f_lim"] for p in pts[3:]]
    with pytest.raises(ParamError, match="varied twice"):
        build_spec(_drop_base(), ["alpha.f_lim=1,2", "alpha.f_lim=3,4"])
    with pytest.raises(ParamError, match="nothing to vary"):
        build_spec(_drop_base())
    with pytest.raises(ParamError, match="needs --sample"):
        build_spec(_drop_base(), ranges=["alpha.f_lim=1:2"])


# --- rows equal hopper sim -------------------------------------------------------------------------


def test_row_equals_hopper_sim_metrics(tmp_path, capsys):
    """The sweep's row for a point has the numbers hopper sim --metrics-json gives for the same values."""
    table = tmp_path / "s.csv"
    args = [*DROP, "--set", "timing.command_delay_samples=1"]
    assert main(["sweep", *args, "--grid", "scenario.drop_height=0.05,0.2", "--grid", "alpha.f_lim=45,80",
                 "--out", str(table), "--jobs", "1", "--quiet"]) == 0
    rows = read_table(table)
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    row = next(r for r in rows if r["scenario.drop_height"] == 0.2 and r["alpha.f_lim"] == 45.0)
    out = tmp_path / "m.json"
    assert main(["sim", *args, "--set", "scenario.drop_height=0.2", "--set", "alpha.f_lim=45",
                 "--metrics-json", str(out)]) == 0
    doc = json.loads(out.read_text())
    for key in ("landing_force_max_N", "body_stopped_s", "alpha_min", "toe_rms_m", "toe_rms_flight_m",
                "landing_peaks_N", "landing_controlled_max_N", "touchdowns_s", "hop_apex_m", "limiter_hit"):
        assert row[key] == pytest.approx(doc[key], abs=1e-9), key
    assert row["force_ratio"] == pytest.approx(doc["landing_force_max_N"] / 45.0, rel=1e-12)
    assert row["n_landings"] == len(doc["landing_peaks_N"])


def test_hop_rows_and_reference_engine_agree():
    """The batched engine and --engine reference give the same rows (hop scenario, paper law)."""
    base = load_config(None, ["sim.duration=1.2"])
    spec = build_spec(base, ["reference.amplitude=0.1,0.2", "alpha.k_gp=0.0004,0.004"])
    a = run_study(spec, jobs=1, progress=False).rows
    b = run_study(spec, jobs=1, progress=False, engine="reference").rows
    assert a == b
    assert all(r["status"] == "ok" and r["n_landings"] >= 2 for r in a)


# --- table: failed runs, resume ------------------------------------------------------------------


def test_failed_runs_are_rows_with_their_error(tmp_path):
    spec = build_spec(_drop_base(), ["robot.z_bls=0.2,1.6", "scenario.drop_height=0.05,0.1"])
    res = run_study(spec, tmp_path / "s.csv", jobs=1, progress=False)
    bad = [r for r in res.rows if r["robot.z_bls"] == 1.6]
    assert len(bad) == 2 and res.failed == 2
    assert all(r["status"] == "error" and "robot.z_bls" in r["error"] and r["force_ratio"] is None for r in bad)
    good = [r for r in res.rows if r["robot.z_bls"] == 0.2]
    assert all(r["status"] == "ok" and r["force_ratio"] > 0 for r in good)
    assert read_table(tmp_path / "s.csv") == res.rows


def test_resume_skips_done_runs_and_refuses_another_spec(tmp_path):
    table = tmp_path / "s.csv"
    spec = build_spec(_drop_base(), ["scenario.drop_height=0.03:0.2:4", "alpha.f_lim=40,70"])
    first = run_study(spec, table, jobs=1, progress=False, batch=3)
    full = table.read_text()
    assert first.new_runs == 8 and len(full.splitlines()) == 9
    assert json.loads((tmp_path / "s.json").read_text())["axes"][1]["values"] == [40.0, 70.0]
    again = run_study(spec, table, jobs=1, progress=False)
    assert (again.new_runs, again.resumed_runs) == (0, 8) and table.read_text() == full
    # An interrupted study: 3 complete rows (out of order, as a pool writes them) and a torn line.
    lines = full.splitlines(keepends=True)
    table.write_text(lines[0] + lines[5] + lines[2] + lines[7] + lines[3][:20])
    resumed = run_study(spec, table, jobs=1, progress=False)
    assert (resumed.new_runs, resumed.resumed_runs) == (5, 3)
    assert table.read_text() == full and resumed.rows == first.rows
    other = build_spec(_drop_base(), ["scenario.drop_height=0.03:0.2:5", "alpha.f_lim=40,70"])
    with pytest.raises(SweepError, match=r"different study \(axes"):
        run_study(other, table, jobs=1, progress=False)
    changed_base = build_spec(_drop_base("alpha.k_gp=0.001"), ["scenario.drop_height=0.03:0.2:4",
                                                                "alpha.f_lim=40,70"])
    with pytest.raises(SweepError, match=r"different study \(base.alpha.k_gp"):
        run_study(changed_base, table, jobs=1, progress=False)


# --- CLI -----------------------------------------------------------------------------------------


def _unwritable_dir(tmp_path):
    if os.geteuid() == 0:  # root writes anywhere a mode allows; /proc/self refuses new files
        return "/proc/self"
    d = tmp_path / "ro"
    d.mkdir(mode=0o500)
    return str(d)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--grid", "alpha.flim=1,2"], "unknown parameter 'alpha.flim'"),
        (["--grid", "alpha.f_lim=1:2"], "expected lo:hi:n"),
        (["--sample", "lhs:4"], "needs at least one --range"),
        (["--sample", "sobol:4", "--range", "alpha.f_lim=1:2"], "lhs:N or random:N"),
        (["--grid", "alpha.f_lim=1,2", "--set", "robot.m_b=-1"], "robot.m_b"),
        (["--grid", "alpha.f_lim=1,2", "--jobs", "0"], "--jobs"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, message):
    assert main(["sweep", *args, "--out", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


@pytest.mark.parametrize("kind", ["missing parent", "directory", "unwritable", "not csv"])
def test_bad_output_path_is_one_line_and_exit_2(tmp_path, capsys, kind):
    out = {
        "missing parent": str(tmp_path / "no" / "s.csv"),
        "directory": str(tmp_path),
        "unwritable": f"{_unwritable_dir(tmp_path)}/s.csv",
        "not csv": str(tmp_path / "s.txt"),
    }[kind]
    assert main(["sweep", "--grid", "alpha.f_lim=50,60", *DROP, "--out", out, "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hopper sweep: error:") and "Traceback" not in err


def test_cli_resume_message_and_spec_conflict(tmp_path, capsys):
    table = str(tmp_path / "s.csv")
    argv = ["sweep", *DROP, "--grid", "alpha.f_lim=50,60", "--out", table, "--jobs", "1", "--quiet"]
    assert main(argv) == 0
    assert main(argv) == 0
    assert "(0 new, 2 already in the table)" in capsys.readouterr().out
    assert main([*argv, "--grid", "scenario.drop_height=0.1,0.2"]) == 2
    err = capsys.readouterr().err
    assert "holds a different study" in err and err.count("\n") == 1


def test_progress_is_a_few_plain_lines_off_a_terminal(tmp_path, capsys):
    spec = build_spec(_drop_base(), ["scenario.drop_height=0.03:0.2:12"])
    run_study(spec, tmp_path / "s.csv", jobs=1, batch=1)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("sweep:")]
    assert 1 <= len(lines) <= 3 and "runs/s" in lines[0] and "s left" in lines[0]


# --- maps ----------------------------------------------------------------------------------------


def _is_png(path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


def test_plot_writes_heat_maps_and_line_plots(tmp_path, capsys):
    table = tmp_path / "s.csv"
    assert main(["sweep", *DROP, "--grid", "scenario.drop_height=0.03:0.2:3", "--grid", "alpha.f_lim=40,80",
                 "--out", str(table), "--jobs", "1", "--quiet", "--plot"]) == 0
    maps = sorted(p.name for p in (tmp_path / "s_maps").iterdir())
    assert maps == ["body_stopped_s.png", "force_ratio.png", "limiter_hit.png"]
    assert all(_is_png(tmp_path / "s_maps" / m) for m in maps)
    assert main(["sweep", *DROP, "--grid", "alpha.f_lim=40,60,80", "--out", str(tmp_path / "one.csv"),
                 "--jobs", "1", "--quiet", "--plot", str(tmp_path / "figs")]) == 0
    assert _is_png(tmp_path / "figs" / "alpha.f_lim.png")
    assert "map: " in capsys.readouterr().out


def test_boundary_is_drawn_on_a_drop_height_by_f_lim_map(tmp_path):
    """The touchdown floor R_g sqrt(2 g h) = F_lim crosses this map; the figure's contour is that curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hopper_sim.sweep import maps

    spec = build_spec(_drop_base(), ["scenario.drop_height=0.03:0.3:4", "alpha.f_lim=40:100:3"])
    fig, ax = plt.subplots()
    ax.set_xlim(0.03, 0.3)
    maps._boundaries(ax, spec, "scenario.drop_height", "alpha.f_lim", np.array([0.03, 0.3]), np.array([40, 100.0]))
    paths = [p for c in ax.collections for p in c.get_paths() if len(p.vertices) > 10]
    assert paths, "no boundary drawn"
    h, f = paths[0].vertices.T
    np.testing.assert_allclose(f, 40.0 * np.sqrt(2 * 9.81 * h), rtol=2e-2)
    plt.close(fig)
