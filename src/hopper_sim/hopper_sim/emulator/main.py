"""The device emulator process (``device_emulator``, ``hopper emulate``): serve the board on a link.

The first line on stdout is ``device_emulator <serial|udp> <where>`` (the pty's slave path, or
127.0.0.1:port); nothing else is printed there. SIGTERM/SIGINT stop it (the ground truth is then
written to ``emulator.truth``), SIGUSR1 presses the emergency stop (FAULT_ESTOP until CLEAR_FAULT).
It also stops when its parent process dies.
"""

from __future__ import annotations

import argparse
import os
import select
import signal
import sys
import time
from pathlib import Path

import numpy as np

from hopper_hardware import protocol as pr

from ..config import DEFAULT_PARAMS_FILE, RunConfig, load_config
from .device import Device
from .link import DeviceLink, LossyChannel, PtyLink, UdpLink

HOST_TYPES = {pr.MsgType.COMMAND, pr.MsgType.ENABLE, pr.MsgType.SET_WATCHDOG, pr.MsgType.CLEAR_FAULT,
              pr.MsgType.SET_REPORT, pr.MsgType.PING}
IDLE = 0.005
"""Sync clock: longest select wait (s) without a host frame (the watchdog is checked this often)."""


class Emulator:
    """The board of :class:`Device` on a :class:`DeviceLink`, its clock and the lossy channel."""

    def __init__(self, cfg: RunConfig, link: DeviceLink):
        ep = cfg.emulator
        self.cfg, self.link = cfg, link
        self.device = Device(cfg, np.random.default_rng([ep.seed, 0]))
        link_rng = np.random.default_rng([ep.seed, 1])
        self.up = LossyChannel(ep.latency, ep.drop_rate, ep.corrupt_rate, link_rng)
        self.down = LossyChannel(ep.latency, ep.drop_rate, ep.corrupt_rate, link_rng)
        self.parser = pr.FrameParser()
        self.sync = ep.clock == "sync"
        self.stop = False
        self.estop = False
        self.overruns = 0
        self.clock_offset = time.time() - time.monotonic()
        """System clock minus monotonic clock (s), as the host's stamps map one onto the other."""

    def _emit(self, frame: bytes, now: float) -> None:
        seq = int.from_bytes(frame[5:7], "little")
        fate = self.up.send(frame, now)
        if fate != "ok" and frame[3] in (pr.MsgType.SENSORS, pr.MsgType.TRUE_STATE):
            (self.device.counters.dropped if fate == "dropped" else self.device.counters.corrupted).append(seq)

    def _host_frames(self, now: float) -> None:
        for chunk in self.down.due(now):
            for frame in self.parser.feed(chunk):
                if frame.kind not in HOST_TYPES:
                    continue
                answer = self.device.handle(frame, now)
                if answer is not None:
                    self._emit(answer, now)
                if self.sync and frame.kind != pr.MsgType.PING:
                    self._emit(self.device.tick(now, step=frame.kind == pr.MsgType.COMMAND), now)

    def run(self) -> None:
        period = self.cfg.timing.period
        next_tick = time.monotonic() + period
        parent, next_parent_check = os.getppid(), time.monotonic() + 1.0
        fd = self.link.fileno()
        while not self.stop:
            now = time.monotonic()
            wake = min(now + IDLE if self.sync else next_tick, self.up.next_due(), self.down.next_due())
            ready, _, _ = select.select([fd], [], [], max(wake - now, 0.0))
            now = time.monotonic()
            if ready:
                for chunk in self.link.read():
                    self.down.send(chunk, now)
            self._host_frames(now)
            if self.estop:
                self.estop = False
                self.device.estop()
            if self.sync:
                trips = self.device.counters.watchdog_trips
                self.device.check_watchdog(now)
                if self.device.counters.watchdog_trips != trips:
                    self._emit(self.device.tick(now, step=False), now)
            else:
                next_tick = self._ticks(now, next_tick, period)
            for data in self.up.due(time.monotonic()):
                self.link.write(data)
            if now > next_parent_check:
                next_parent_check = now + 1.0
                if os.getppid() != parent:
                    break

    def _ticks(self, now: float, next_tick: float, period: float) -> float:
        while now >= next_tick:
            self._emit(self.device.tick(now), now)
            next_tick += period
            if now - next_tick > 50 * period:  # suspended or starved: resume the clock, count it
                self.overruns += 1
                next_tick = now + period
        return next_tick

    def save_truth(self, path: str) -> None:
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        np.savez(out, overruns=np.array(self.overruns), clock_offset=np.array(self.clock_offset),
                 **self.device.truth_arrays())


def open_link(cfg: RunConfig) -> DeviceLink:
    return UdpLink(cfg.emulator.udp_port) if cfg.emulator.transport == "udp" else PtyLink()


def serve(cfg: RunConfig) -> int:
    """Run the emulator of ``cfg`` until SIGTERM/SIGINT (or the parent dies)."""
    link = open_link(cfg)
    emu = Emulator(cfg, link)

    def _stop(signum, frame):
        emu.stop = True

    def _estop(signum, frame):
        emu.estop = True

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    signal.signal(signal.SIGUSR1, _estop)
    print(f"device_emulator {cfg.emulator.transport} {link.where}", flush=True)
    try:
        emu.run()
    finally:
        link.close()
        if cfg.emulator.truth:
            emu.save_truth(cfg.emulator.truth)
        c = emu.device.counters
        print(f"device_emulator: {c.frames_sent} frames sent, {len(c.dropped)} dropped, {len(c.corrupted)} corrupted,"
              f" {c.commands} commands, {c.watchdog_trips} watchdog trips, {emu.parser.stats.crc_errors} CRC errors"
              " received", file=sys.stderr)
    return 0


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    p = parser or argparse.ArgumentParser(prog="device_emulator", description=__doc__.splitlines()[0])
    p.add_argument("--params", metavar="FILE", help="ROS 2 params file (default: the package's hopper.yaml)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter")
    return p


def main(argv: list[str] | None = None) -> int:
    from hopper_msgs.params import ParamError

    args = build_parser().parse_args(argv)
    try:
        params = args.params or (DEFAULT_PARAMS_FILE if DEFAULT_PARAMS_FILE.exists() else None)
        cfg = load_config(params, args.set)
    except ParamError as exc:
        print(f"device_emulator: error: {exc}", file=sys.stderr)
        return 2
    return serve(cfg)


if __name__ == "__main__":
    sys.exit(main())
