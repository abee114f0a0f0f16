"""The executors of hopper sweep give the same rows: this process, the process pool, a Dask
LocalCluster (127.0.0.1, no dashboard); and Ctrl-C ends a pool study cleanly, ready to resume."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hopper_sim.config import load_config
from hopper_sim.sweep import build_spec, read_table, run_study


@pytest.fixture(scope="module")
def spec():
    base = load_config(None, ["scenario.name=drop", "sim.duration=0.3", "timing.command_delay_samples=1"])
    return build_spec(base, ["controller.mode=paper,force_limit", "alpha.f_lim=40,90", "robot.z_bls=0.2,1.6"],
                      "lhs:4", ["scenario.drop_height=0.03:0.3"], seed=3)


@pytest.fixture(scope="module")
def sequential_rows(spec):
    rows = run_study(spec, jobs=1, progress=False).rows  # one batch: 16 valid runs, the batched engine
    assert len(rows) == 32 and sum(r["status"] == "error" for r in rows) == 16  # z_bls = 1.6 is invalid
    return rows


@pytest.fixture
def dask_address():
    """A LocalCluster of two thread workers on 127.0.0.1, closed even when the test fails."""
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp://", host="127.0.0.1",
                           dashboard_address=None, silence_logs=40)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def test_process_pool_equals_sequential(spec, sequential_rows, tmp_path):
    res = run_study(spec, tmp_path / "pool.csv", jobs=2, batch=5, progress=False)  # small: reference core
    assert res.rows == sequential_rows
    assert read_table(tmp_path / "pool.csv") == sequential_rows


def test_dask_cluster_equals_sequential(spec, sequential_rows, dask_address):
    assert dask_address.startswith("tcp://127.0.0.1:")
    assert run_study(spec, dask=dask_address, batch=7, progress=False).rows == sequential_rows


def test_dask_local_cluster_equals_sequential(spec, sequential_rows):
    rows = run_study(spec, dask="local", dask_processes=False, jobs=2, batch=32, progress=False).rows  # batched
    assert rows == sequential_rows


def test_ctrl_c_stops_a_pool_study_cleanly_and_it_resumes(tmp_path):
    table = tmp_path / "s.csv"
    argv = [str(Path(sys.executable).with_name("hopper")), "sweep", "--set", "sim.duration=1.0",
            "--engine", "reference", "--grid", "alpha.f_lim=40:100:20", "--grid", "reference.amplitude=0.05:0.25:20",
            "--out", str(table), "--jobs", "2"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and (not table.exists() or len(table.read_text().splitlines()) < 3):
            time.sleep(0.05)
        assert proc.poll() is None, "the study ended before it could be interrupted"
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C sends: the whole foreground process group
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130
    assert "Traceback" not in err and "interrupted" in err
    text = table.read_text()
    assert text.endswith("\n")
    done = len(read_table(table))
    assert 1 <= done < 400
    resumed = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert "(400 new" not in resumed.stdout and f"{done} already in the table" in resumed.stdout
    rows = read_table(table)
    assert [r["run"] for r in rows] == list(range(400)) and all(r["status"] == "ok" for r in rows)
