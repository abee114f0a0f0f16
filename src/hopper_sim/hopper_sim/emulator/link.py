"""Device side of the emulated link: a pty pair or a UDP socket on 127.0.0.1, and a lossy channel.

The pty's slave is what a host opens like a real serial port (pyserial); the emulator keeps the
master and one slave fd open itself, so the pty survives the host closing and reopening the port.
:class:`LossyChannel` delays frames by the link latency and drops or corrupts (one bit flipped)
a share of them, in both directions, from its own seeded random numbers.
"""

from __future__ import annotations

import contextlib
import errno
import heapq
import itertools
import os
import socket
import tty
from abc import ABC, abstractmethod

import numpy as np


class DeviceLink(ABC):
    where: str = ""

    @abstractmethod
    def fileno(self) -> int: ...

    @abstractmethod
    def read(self) -> list[bytes]:
        """The chunks that arrived (non-blocking)."""

    @abstractmethod
    def write(self, data: bytes) -> bool:
        """Send; False if the bytes were lost (no host, buffer full)."""

    @abstractmethod
    def close(self) -> None: ...


class PtyLink(DeviceLink):
    """``os.openpty()``, raw; :attr:`where` is the slave's path."""

    def __init__(self) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self.master, False)
        self.where = os.ttyname(self._slave)

    def fileno(self) -> int:
        return self.master

    def read(self) -> list[bytes]:
        try:
            data = os.read(self.master, 65536)
        except (BlockingIOError, InterruptedError):
            return []
        except OSError as exc:
            if exc.errno == errno.EIO:
                return []
            raise
        return [data] if data else []

    def write(self, data: bytes) -> bool:
        try:
            return os.write(self.master, data) == len(data)
        except (BlockingIOError, InterruptedError):
            return False  # the host does not read: its input queue is full

    def close(self) -> None:
        for fd in (self.master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)


class UdpLink(DeviceLink):
    """A UDP socket bound to 127.0.0.1; answers the address the last host frame came from."""

    def __init__(self, port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.setblocking(False)
        self.peer: tuple[str, int] | None = None
        self.where = f"127.0.0.1:{self.sock.getsockname()[1]}"

    def fileno(self) -> int:
        return self.sock.fileno()

    def read(self) -> list[bytes]:
        out = []
        while True:
            try:
                data, self.peer = self.sock.recvfrom(2048)
            except (BlockingIOError, InterruptedError):
                return out
            except ConnectionRefusedError:
                continue  # ICMP for an earlier datagram to a host that has gone
            out.append(data)

    def write(self, data: bytes) -> bool:
        if self.peer is None:
            return False
        try:
            self.sock.sendto(data, self.peer)
        except (BlockingIOError, ConnectionRefusedError):
            return False
        return True

    def close(self) -> None:
        self.sock.close()


class LossyChannel:
    """Latency, loss and single-bit corruption for the frames of one direction."""

    def __init__(self, latency: float, drop: float, corrupt: float, rng: np.random.Generator):
        self.latency, self.drop, self.corrupt, self.rng = latency, drop, corrupt, rng
        self._queue: list[tuple[float, int, bytes]] = []
        self._order = itertools.count()

    def send(self, data: bytes, now: float) -> str:
        """Queue ``data``; returns 'ok', 'dropped' or 'corrupted'."""
        u = self.rng.random(2)
        if u[0] < self.drop:
            return "dropped"
        fate = "ok"
        if u[1] < self.corrupt:
            buf = bytearray(data)
            bit = int(self.rng.integers(len(buf) * 8))
            buf[bit // 8] ^= 1 << (bit % 8)
            data, fate = bytes(buf), "corrupted"
        heapq.heappush(self._queue, (now + self.latency, next(self._order), data))
        return fate

    def next_due(self) -> float:
        return self._queue[0][0] if self._queue else float("inf")

    def due(self, now: float) -> list[bytes]:
        out = []
        while self._queue and self._queue[0][0] <= now:
            out.append(heapq.heappop(self._queue)[2])
        return out
