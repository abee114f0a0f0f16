"""The private APIs the suite relies on, each behind one module, each function tested here:
rclpy's start-up overrides (hopper_msgs.ros.overrides) and rosbags' writer internals
(hopper_sim.bag.rosbags_compat); and the installed params file a colcon install is found by."""

from __future__ import annotations

import sqlite3
import sys
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node
from rosbags.rosbag2 import Writer

from hopper_msgs import contract as c
from hopper_msgs.ros import overrides
from hopper_sim.bag import rosbags_compat
from hopper_sim.bag.repair import recover_mcap
from hopper_sim.bag.writer import PLUGINS, TYPESTORE, offered_qos
from hopper_sim.config import SOURCE_PARAMS_FILE, installed_params_file


@pytest.fixture
def ros_context():
    context = rclpy.Context()
    rclpy.init(args=["test", "--ros-args", "-p", "alpha.f_lim:=50", "-p", "use_sim_time:=true"], context=context)
    yield context
    rclpy.shutdown(context=context)


def test_start_overrides_reads_the_command_line_values(ros_context):
    node = Node("overrides_probe", context=ros_context)
    try:
        got = overrides.start_overrides(node)
        assert got["alpha.f_lim"] == 50 and isinstance(got["alpha.f_lim"], int)  # as given: widened later
        assert got["use_sim_time"] is True
    finally:
        node.destroy_node()


def test_start_overrides_refuses_loudly_when_rclpy_moved_the_attribute(ros_context, monkeypatch):
    node = Node("overrides_probe2", context=ros_context)
    try:
        monkeypatch.setattr(overrides, "ATTRIBUTE", "_renamed_in_a_future_rclpy")
        with pytest.raises(overrides.OverridesUnavailable, match="cannot be read safely"):
            overrides.start_overrides(node)
    finally:
        node.destroy_node()


def test_the_installed_rclpy_is_a_tested_release():
    assert overrides.INSTALLED is not None and overrides.INSTALLED.startswith(overrides.TESTED)


def test_the_installed_rosbags_is_a_tested_release():
    assert ".".join(rosbags_compat.INSTALLED.split(".")[:2]) in rosbags_compat.TESTED


def _writer(path: Path, storage: str) -> tuple[Writer, object]:
    w = Writer(path, version=9, storage_plugin=PLUGINS[storage])
    w.open()
    msgtype = "std_msgs/msg/Float64"
    conn = w.add_connection(
        "/hopper/controller/alpha", msgtype, msgdef=TYPESTORE.generate_msgdef(msgtype, ros_version=2)[0],
        rihs01=TYPESTORE.hash_rihs01(msgtype), offered_qos_profiles=[offered_qos(c.COMMAND_QOS)],
    )
    return w, conn


def test_flush_makes_mcap_messages_durable_before_close(tmp_path):
    w, conn = _writer(tmp_path / "bag", "mcap")
    data = TYPESTORE.serialize_cdr(TYPESTORE.types["std_msgs/msg/Float64"](data=0.5), "std_msgs/msg/Float64")
    w.write(conn, 1, data)
    file = next((tmp_path / "bag").glob("*.mcap"))
    before = file.stat().st_size
    rosbags_compat.flush(w, "mcap")
    assert file.stat().st_size > before  # the chunk holding the message is on disk now
    assert data in file.read_bytes()
    w.close()


def test_flush_commits_sqlite3_rows_before_close(tmp_path):
    w, conn = _writer(tmp_path / "bag", "sqlite3")
    w.write(conn, 1, b"\x00\x01\x00\x00" + b"\x00" * 8)
    file = next((tmp_path / "bag").glob("*.db3"))
    count = lambda: sqlite3.connect(f"file:{file}?mode=ro", uri=True).execute("SELECT COUNT(*) FROM messages").fetchone()[0]  # noqa: E501, E731
    assert count() == 0
    rosbags_compat.flush(w, "sqlite3")
    assert count() == 1
    w.close()


def test_message_counts_are_per_connection(tmp_path):
    w, conn = _writer(tmp_path / "bag", "mcap")
    for k in range(3):
        w.write(conn, k, b"\x00\x01\x00\x00" + b"\x00" * 8)
    assert rosbags_compat.message_counts(w) == {conn.id: 3}
    w.close()


def test_qos_parsers_read_back_what_the_writer_offered(tmp_path):
    w, _ = _writer(tmp_path / "bag", "sqlite3")
    w.close()
    file = next((tmp_path / "bag").glob("*.db3"))
    (text,) = sqlite3.connect(file).execute("SELECT offered_qos_profiles FROM topics").fetchone()
    (q,) = rosbags_compat.offered_qos_from_text(text)
    assert q.depth == c.COMMAND_QOS.depth and q.reliability.name == "RELIABLE"
    w, _ = _writer(tmp_path / "bag2", "mcap")
    w.close()
    (topic,) = recover_mcap(next((tmp_path / "bag2").glob("*.mcap"))).topics.values()
    meta = topic.qos_yaml  # the channel's metadata record, as the repair reads it
    (q,) = rosbags_compat.offered_qos_from_mcap(meta)
    assert q.depth == c.COMMAND_QOS.depth and q.durability.name == "VOLATILE"


def test_installed_params_file_is_found_through_the_ament_index(tmp_path):
    prefix = tmp_path / "install" / "hopper_sim"
    (prefix / "share" / "hopper_sim" / "config").mkdir(parents=True)
    (prefix / "share" / "hopper_sim" / "config" / "hopper.yaml").write_text("/**: {ros__parameters: {}}\n")
    other = tmp_path / "install" / "other"
    other.mkdir(parents=True)
    prefixes = f"{other}:{prefix}"
    assert installed_params_file(prefixes) is None  # not registered in the ament index yet
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    (index / "hopper_sim").write_text("")
    assert installed_params_file(prefixes) == prefix / "share" / "hopper_sim" / "config" / "hopper.yaml"
    assert installed_params_file("") is None and SOURCE_PARAMS_FILE.is_file()


def test_rosbags_compat_refuses_an_untested_release(monkeypatch):
    import importlib
    import importlib.metadata

    real = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version", lambda d: "0.99.0" if d == "rosbags" else real(d))
    monkeypatch.delitem(sys.modules, "hopper_sim.bag.rosbags_compat")
    with pytest.raises(ImportError, match=r"tested with rosbags 0\.11"):
        importlib.import_module("hopper_sim.bag.rosbags_compat")
    monkeypatch.undo()
    sys.modules.pop("hopper_sim.bag.rosbags_compat", None)
    importlib.import_module("hopper_sim.bag.rosbags_compat")
