"""Faults of the link and the board, each with the emulator as a child process (killed by PID)."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest
from hardware_helpers import driver, emulator

from hopper_hardware import protocol as pr
from hopper_hardware.driver import HardwareRobot
from hopper_hardware.params import HardwareParams
from hopper_msgs.robot_interface import RobotInterfaceError, backend_class

SYNC = {"scenario.name": "drop", "emulator.clock": "sync"}
FREE = {"scenario.name": "drop", "emulator.clock": "free"}
GENEROUS = 2.0
"""Upper bound (s) for 'detected at all' on a loaded machine; the 20 ms figure is measured by the bench."""


def _until_error(robot: HardwareRobot, write: bool = True, limit: float = 10.0) -> tuple[str, float]:
    start = time.monotonic()
    while time.monotonic() - start < limit:
        try:
            robot.read(time.monotonic())
            if write:
                robot.write(0.0)
        except RobotInterfaceError as exc:
            return str(exc), time.monotonic() - start
    raise AssertionError("no RobotInterfaceError")


def test_the_driver_is_an_entry_point_backend():
    cls = backend_class("hopper_hw")
    assert cls is HardwareRobot and HardwareParams in cls.parameter_groups and not cls.simulated_time


def test_corrupted_and_dropped_frames_are_counted_and_never_applied(tmp_path):
    values = {**SYNC, "emulator.drop_rate": 0.03, "emulator.corrupt_rate": 0.03}
    with emulator(tmp_path, values) as emu, driver(emu) as robot:
        robot.record_samples = True
        # one command per new sample, as a control loop answers (a lost command is sent again after 20 ms):
        # a loop writing on every read filled the pty while a loaded emulator was not scheduled (write timeout)
        written, last_write, deadline = 0, 0.0, time.monotonic() + 120.0
        while len(robot.samples) < 1500 and time.monotonic() < deadline:
            robot.read(time.monotonic())
            if len(robot.samples) > written or time.monotonic() - last_write > 0.02:
                robot.write(0.0)
                written, last_write = len(robot.samples), time.monotonic()
        stats = robot.stats
        emu.stop()
    with np.load(tmp_path / "truth.npz") as truth:
        dropped, corrupted, sent = set(truth["dropped"]), set(truth["corrupted"]), truth["seq"].astype(int)
    applied = [seq for seq, _ in robot.samples]
    first, last = applied[0], applied[-1]  # (frames before recording began went to configure)
    assert dropped and corrupted  # the link did lose and corrupt frames
    assert not set(applied) & (dropped | corrupted)
    lost = {int(s) for s in dropped | corrupted if first < s < last}
    assert set(applied) | lost == {int(s) for s in sent if first <= s <= last}  # every frame accounted for
    assert stats["frames_lost"] >= len(lost)
    assert stats["crc_errors"] + stats["version_errors"] + stats["length_errors"] >= 0.8 * len(corrupted)
    assert stats["seq_gaps"] > 0


@pytest.mark.parametrize("reconnect", [False, True])
def test_a_killed_emulator_is_detected_and_reported_in_one_line(tmp_path, reconnect):
    with emulator(tmp_path, FREE) as emu, driver(emu, reconnect=reconnect) as robot:
        robot.activate()
        for _ in range(50):
            robot.read(time.monotonic())
            robot.write(0.0)
        os.kill(emu.pid, signal.SIGKILL)
        message, took = _until_error(robot)
        assert "link lost" in message and "\n" not in message
        assert took < GENEROUS
        assert not robot.active
        with pytest.raises(RobotInterfaceError) as again:
            robot.read(time.monotonic())
        assert ("reconnect is false" in str(again.value)) == (not reconnect)


def test_a_silent_link_times_out_and_reconnects_per_parameter(tmp_path):
    hardware = {"reconnect": True, "reconnect_period": 0.05, "read_timeout": 0.02}
    with emulator(tmp_path, FREE) as emu, driver(emu, **hardware) as robot:
        robot.activate()
        robot.read(time.monotonic())
        os.kill(emu.pid, signal.SIGSTOP)
        try:
            message, _ = _until_error(robot, write=False)
        finally:
            os.kill(emu.pid, signal.SIGCONT)
        assert "no valid frame for 20 ms" in message
        end = time.monotonic() + 10.0
        while time.monotonic() < end:
            try:
                robot.read(time.monotonic())
                break
            except RobotInterfaceError:
                time.sleep(0.01)
        assert robot.stats["reconnects"] == 1
        assert not robot.active and not robot.status & pr.Status.ENABLED  # the motor stays off until activate
        robot.activate()
        assert robot.status & pr.Status.ENABLED


def test_a_host_stall_trips_the_device_watchdog(tmp_path):
    watchdog = 0.05
    with emulator(tmp_path, FREE) as emu, driver(emu, device_watchdog_timeout=watchdog) as robot:
        robot.activate()
        for _ in range(20):
            robot.read(time.monotonic())
            robot.write(5.0)
        message, _ = _until_error(robot, write=False)  # the host stops commanding, keeps reading
        assert "watchdog" in message
        assert robot.status & pr.Status.FAULT_WATCHDOG and not robot.status & pr.Status.ENABLED
        assert robot.applied_force == 0.0
        emu.stop()
    with np.load(tmp_path / "truth.npz") as truth:
        status, applied = truth["status"].astype(int), truth["f_applied"]
    tripped = np.flatnonzero(status & pr.Status.FAULT_WATCHDOG)
    assert tripped.size and np.all(applied[tripped[0]:] == 0.0)
    assert np.any(applied[: tripped[0]] == 5.0)


def test_a_device_fault_stops_the_motor_until_clear_fault(tmp_path):
    with emulator(tmp_path, FREE) as emu, driver(emu) as robot:
        robot.activate()
        robot.read(time.monotonic())
        robot.write(5.0)
        os.kill(emu.pid, signal.SIGUSR1)  # the e-stop
        message, _ = _until_error(robot)
        assert "e-stop" in message and not robot.active
        robot._send(pr.Enable(1))  # enabling without clear-fault is refused by the drive
        for _ in range(30):
            robot.read(time.monotonic())
        assert robot.status & pr.Status.FAULT_ESTOP and not robot.status & pr.Status.ENABLED
        assert robot.applied_force == 0.0
        robot.activate()  # CLEAR_FAULT, ENABLE
        for _ in range(30):
            robot.read(time.monotonic())
            robot.write(5.0)
        assert robot.status & pr.Status.ENABLED and not robot.status & pr.FAULT_MASK
        assert robot.applied_force == 5.0


def test_no_board_on_the_port_is_one_clear_line(tmp_path):
    master, slave = os.openpty()
    try:
        robot = HardwareRobot()
        params = HardwareParams(port=os.ttyname(slave), connect_timeout=0.2)
        with pytest.raises(RobotInterfaceError, match=r"no valid frame from the board within 0\.2 s"):
            robot.configure({"hardware": params})
        with pytest.raises(RobotInterfaceError, match="cannot open serial /nonexistent/tty"):
            robot.configure({"hardware": HardwareParams(port="/nonexistent/tty")})
    finally:
        os.close(master)
        os.close(slave)


def test_hopper_emulate_prints_where_it_listens():
    import subprocess
    import sys
    from pathlib import Path

    hopper = str(Path(sys.executable).parent / "hopper")
    proc = subprocess.Popen([hopper, "emulate", "--transport", "udp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        words = proc.stdout.readline().split()
        assert words[:2] == ["device_emulator", "udp"] and words[2].startswith("127.0.0.1:")
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
