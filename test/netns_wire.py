"""A user-space "cable" between two TAP devices with added delay and loss (a stand-in for ``tc netem``).

This machine's kernel has no ``sch_netem`` (``tc qdisc add ... netem`` answers "Specified qdisc kind is
unknown") and no tc actions (``gact``, ``police``), so delay and loss cannot be put on a veth here. This
script creates two TAP devices in the namespace it starts in and copies every Ethernet frame from one
to the other; :mod:`netns_helpers` moves each TAP into its host's namespace. Closing the TAPs (this
process ending, however it ends) deletes them.

Each frame is delayed by ``delay_ms`` (both directions, so the round trip gains twice that: what
``tc qdisc add dev X root netem delay D`` on both ends of a veth gives) and dropped with probability
``loss`` (each direction, independently; a seeded generator). Frames keep their order.

Protocol: prints ``ready`` once both TAPs exist. Standard input takes lines ``set DELAY_MS LOSS``
(answered ``ok``) and ``quit``; on ``quit``, end of input or SIGINT/SIGTERM it prints ``stats
forwarded=N dropped=M`` and exits 0.

Usage: python netns_wire.py TAP_A TAP_B [--seed S]
"""

from __future__ import annotations

import argparse
import fcntl
import heapq
import os
import random
import select
import signal
import struct
import sys
import time

TUNSETIFF = 0x400454CA
IFF_TAP = 0x0002
IFF_NO_PI = 0x1000
MAX_FRAME = 65536


def open_tap(name: str) -> int:
    """A new TAP device ``name`` (no packet-info header, no vnet header: the kernel hands over frames
    with their checksums complete); deleted when the returned fd is closed."""
    fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
    fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", name.encode(), IFF_TAP | IFF_NO_PI))
    return fd


class Wire:
    """Frames between two fds, each delayed and maybe dropped."""

    def __init__(self, a: int, b: int, seed: int) -> None:
        self.peer = {a: b, b: a}
        self.delay = 0.0
        self.loss = 0.0
        self.rng = random.Random(seed)
        self.queue: list[tuple[float, int, int, bytes]] = []
        self.seq = 0
        self.forwarded = 0
        self.dropped = 0

    def set(self, delay_ms: float, loss: float) -> None:
        if delay_ms < 0 or not 0.0 <= loss <= 1.0:
            raise ValueError(f"bad impairment: delay {delay_ms} ms, loss {loss}")
        self.delay, self.loss = delay_ms * 1e-3, loss

    def receive(self, fd: int) -> None:
        """Read every frame waiting on ``fd`` and queue (or drop) it for the other side."""
        while True:
            try:
                frame = os.read(fd, MAX_FRAME)
            except (BlockingIOError, OSError):
                return
            if not frame:
                return
            if self.loss and self.rng.random() < self.loss:
                self.dropped += 1
                continue
            self.seq += 1
            heapq.heappush(self.queue, (time.monotonic() + self.delay, self.seq, self.peer[fd], frame))

    def send_due(self) -> float | None:
        """Write the frames that are due; seconds until the next one (None: nothing queued)."""
        now = time.monotonic()
        while self.queue and self.queue[0][0] <= now:
            _, _, fd, frame = heapq.heappop(self.queue)
            try:
                os.write(fd, frame)
                self.forwarded += 1
            except OSError:  # the TAP is down (a link-down fault) or its queue is full: the frame is lost
                self.dropped += 1
        return max(0.0, self.queue[0][0] - now) if self.queue else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tap_a")
    ap.add_argument("tap_b")
    ap.add_argument("--seed", type=int, default=13)
    args = ap.parse_args(argv)
    a, b = open_tap(args.tap_a), open_tap(args.tap_b)
    wire = Wire(a, b, args.seed)
    stop = False

    def on_signal(*_: object) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    print("ready", flush=True)
    stdin = sys.stdin.fileno()
    watched = [a, b, stdin]
    while not stop:
        wait = wire.send_due()
        try:
            readable, _, _ = select.select(watched, [], [], 0.2 if wait is None else wait)
        except InterruptedError:
            continue
        for fd in readable:
            if fd == stdin:
                line = sys.stdin.readline()
                words = line.split()
                if not line or words[:1] == ["quit"]:
                    stop = True
                elif words[:1] == ["set"] and len(words) == 3:
                    wire.set(float(words[1]), float(words[2]))
                    print("ok", flush=True)
                else:
                    print(f"error: unknown command {line.strip()!r}", flush=True)
            else:
                wire.receive(fd)
    print(f"stats forwarded={wire.forwarded} dropped={wire.dropped}", flush=True)
    os.close(a)
    os.close(b)
    return 0


if __name__ == "__main__":
    sys.exit(main())
