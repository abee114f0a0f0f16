"""Bag writing, reading, info and crash repair without DDS (offline run serialized as the nodes do)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import write_log_bag
from rosbags.rosbag2 import Reader

from hopper_sim.bag.errors import BagError
from hopper_sim.bag.info import bag_info
from hopper_sim.bag.reader import read_run
from hopper_sim.bag.repair import repair
from hopper_sim.bag.writer import PARAMS_KEY
from hopper_sim.closed_loop import simulate
from hopper_sim.config import load_config

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def run():
    cfg = load_config(None, ["sim.duration=0.6"])
    return cfg, simulate(cfg)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_roundtrip_signals_and_params(tmp_path, run, storage):
    cfg, log = run
    write_log_bag(tmp_path / "b", log, cfg, storage)
    got = read_run(tmp_path / "b")
    np.testing.assert_allclose(got.signals["t"], log.t, rtol=0, atol=1e-9)
    for name in ("z_b", "v_b", "z_t", "v_t", "f_contact", "z_ref", "v_ref", "f_motor", "alpha"):
        np.testing.assert_array_equal(got.signals[name], getattr(log, name), err_msg=name)
    assert got.params == json.loads(json.dumps(cfg.as_dict()))


@pytest.mark.parametrize("where", ["first", "last"])
def test_alpha_with_messages_missing_is_matched_by_receive_time_and_said_so(tmp_path, run, where):
    """alpha has no stamp. With 5 of its first messages missing (a realtime recorder that matched its writer
    late), matching by order from the first command shifted every alpha by 5 samples, silently; with its
    last ones missing (a recorder killed between the command's write and alpha's), matching from the end
    would have. The offset at which the receive times agree is the right one in both cases."""
    from hopper_msgs import contract

    cfg, log = run
    n = len(log.t)
    write_log_bag(tmp_path / "b", log, cfg, **{f"skip_{where}": {contract.ALPHA: 5}})
    got = read_run(tmp_path / "b")
    kept = slice(5, n) if where == "first" else slice(0, n - 5)
    np.testing.assert_array_equal(got.signals["t"], np.round(log.t[kept] * 1e9) * 1e-9)
    np.testing.assert_array_equal(got.signals["alpha"], log.alpha[kept])
    assert len(got.notes) == 1 and f"{n - 5} messages for {n} motor commands" in got.notes[0]
    write_log_bag(tmp_path / "complete", log, cfg)
    assert read_run(tmp_path / "complete").notes == ()  # nothing to say about a complete bag


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_metadata_as_rosbag2_writes_it(tmp_path, run, storage):
    import yaml

    cfg, log = run
    write_log_bag(tmp_path / "b", log, cfg, storage)
    meta = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    n = len(log.t)
    assert meta["version"] == 9 and meta["storage_identifier"] == storage
    assert meta["message_count"] == 9 * n
    assert meta["duration"]["nanoseconds"] == int(round(log.t[-1] * 1e9))
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert topics["/hopper/toe/force"]["message_count"] == n
    assert topics["/hopper/toe/force"]["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
    assert topics["/hopper/toe/force"]["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "reliable"
    assert PARAMS_KEY in meta["custom_data"]
    with Reader(tmp_path / "b") as r:  # message definitions are in the storage file
        defs = {c.topic: c.msgdef.data for c in r.connections}
    assert "float64 z" in defs["/hopper/toe/pose"] or "Point position" in defs["/hopper/toe/pose"]


def test_info_lists_topics_counts_duration(tmp_path, run):
    cfg, log = run
    write_log_bag(tmp_path / "b", log, cfg)
    text = bag_info(tmp_path / "b")
    n = len(log.t)
    assert "Storage id:        mcap" in text
    assert f"Messages:          {9 * n}" in text
    assert f"Topic: /hopper/toe/force | Type: geometry_msgs/msg/WrenchStamped | Count: {n} |" in text
    assert f"Duration:          {log.t[-1]:.9f}s" in text


CRASH = textwrap.dedent(
    """
    import os, signal, sys
    from pathlib import Path
    sys.path.insert(0, {here!r})
    from bag_fixtures import write_log_bag
    from hopper_sim.closed_loop import simulate
    from hopper_sim.config import load_config
    cfg = load_config(None, ["sim.duration=0.35"])
    write_log_bag(Path({path!r}), simulate(cfg), cfg, {storage!r}, flush_every=100)
    os.kill(os.getpid(), signal.SIGKILL)  # the last 50 samples were never flushed
    """
)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_repair_after_sigkill_keeps_everything_flushed(tmp_path, run, storage):
    bag = tmp_path / "crashed"
    proc = subprocess.run([sys.executable, "-c", CRASH.format(here=str(HERE), path=str(bag), storage=storage)])
    assert proc.returncode == -9
    with pytest.raises(BagError):
        read_run(bag)  # the provisional metadata lists no topics
    original = {f.name: f.read_bytes() for f in bag.iterdir()}
    done = repair(bag)
    kept = done.kept
    assert kept == 9 * 300  # 3 flushes of 100 samples, 9 topics
    assert done.backup == tmp_path / "crashed.orig"  # the original is never destroyed
    assert {f.name: f.read_bytes() for f in done.backup.iterdir()} == original
    got = read_run(bag)
    _, log = run
    np.testing.assert_array_equal(got.signals["z_b"], log.z_b[:300])
    assert got.params["sim.duration"] == 0.35
    assert f"Messages:          {kept}" in bag_info(bag)


def test_repair_of_torn_tail_drops_only_the_partial_chunk(tmp_path, run):
    cfg, log = run
    bag = tmp_path / "b"
    write_log_bag(bag, log, cfg)
    f = bag / "b.mcap"
    whole = f.read_bytes()
    f.write_bytes(whole[: len(whole) // 3])  # cut inside the first 1 MiB-or-less chunk: nothing complete
    done = repair(bag)
    assert done.kept == 0 and done.dropped_bytes > 0 and done.backup is not None
    assert (done.backup / "b.mcap").read_bytes() == whole[: len(whole) // 3]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_repair_leaves_a_healthy_bag_untouched(tmp_path, run, storage):
    cfg, log = run
    bag = tmp_path / "healthy"
    write_log_bag(bag, log, cfg, storage)
    before = {f.name: (f.stat().st_mtime_ns, f.read_bytes()) for f in bag.iterdir()}
    done = repair(bag)
    assert done.backup is None and done.dropped_bytes == 0 and done.kept > 0
    assert {f.name: (f.stat().st_mtime_ns, f.read_bytes()) for f in bag.iterdir()} == before
    assert not (tmp_path / "healthy.orig").exists()


def test_repair_refuses_a_bag_that_is_being_written(tmp_path):
    from hopper_sim.bag.writer import LOCK_FILE, BagWriter

    writer = BagWriter(tmp_path / "live")
    try:
        assert (tmp_path / "live" / LOCK_FILE).exists()
        with pytest.raises(BagError, match=r"being written by a running recorder \(pid \d+\)"):
            repair(tmp_path / "live")
    finally:
        writer.close()
    assert not (tmp_path / "live" / LOCK_FILE).exists()  # released at close: repair may run now
    assert repair(tmp_path / "live").backup is None  # an empty, closed bag is healthy


def test_bad_inputs_are_one_line_errors(tmp_path, run):
    with pytest.raises(BagError, match="no such file"):
        read_run(tmp_path / "nope")
    (tmp_path / "plain").mkdir()
    with pytest.raises(BagError, match="not a rosbag2 bag"):
        read_run(tmp_path / "plain")
    cfg, log = run
    write_log_bag(tmp_path / "noref", log, cfg, skip=("reference/toe_pose",))
    with pytest.raises(BagError, match="reference/toe_pose"):
        read_run(tmp_path / "noref")
    write_log_bag(tmp_path / "cut", log, cfg)
    data = (tmp_path / "cut" / "cut.mcap").read_bytes()
    (tmp_path / "cut" / "cut.mcap").write_bytes(data[: len(data) - 200])
    with pytest.raises(BagError) as err:
        read_run(tmp_path / "cut")
    assert "\n" not in str(err.value)
