"""Host side of the link to the board: a serial port (pyserial) or a UDP socket, one interface.

Both read with a timeout and raise :class:`LinkError` (one line) when the link is gone: a serial
port whose other end disappeared (USB unplugged, the emulator's pty closed: pyserial reports it as
readable with no data), or a UDP peer that answers with ICMP port unreachable.
"""

from __future__ import annotations

import contextlib
import select
import socket
from abc import ABC, abstractmethod

from .params import HardwareParams


class LinkError(Exception):
    """The link cannot be opened, read or written; the message is one line."""


class Transport(ABC):
    """A byte link to the board."""

    name: str = ""

    @abstractmethod
    def read(self, timeout: float) -> bytes:
        """Whatever bytes arrive within ``timeout`` s (b'' if none); LinkError if the link is gone."""

    @abstractmethod
    def write(self, data: bytes) -> None:
        """Send the bytes of one frame; LinkError if the link is gone."""

    @abstractmethod
    def close(self) -> None:
        """Release the link (idempotent)."""


class SerialTransport(Transport):
    """A serial port through pyserial, raw 8N1 at ``baud`` (a pty opens the same way)."""

    def __init__(self, port: str, baud: int):
        import serial

        self.name = f"serial {port}"
        self._error = serial.SerialException
        try:
            self._port = serial.Serial(port, baud, timeout=0, write_timeout=0.05, exclusive=True)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"cannot open {self.name}: {_first_line(exc)}") from None

    def read(self, timeout: float) -> bytes:
        port = self._port
        try:
            waiting = port.in_waiting
            if not waiting:
                ready, _, _ = select.select([port.fileno()], [], [], max(timeout, 0.0))
                if not ready:
                    return b""
            data = port.read(max(waiting, 4096))  # timeout 0 (set once: setting it reconfigures the port)
            if not data and not waiting:
                raise LinkError(f"{self.name}: device disconnected (readable but no data)")
            return data
        except (self._error, OSError) as exc:
            raise LinkError(f"{self.name}: {_first_line(exc)}") from None

    def write(self, data: bytes) -> None:
        try:
            self._port.write(data)
        except (self._error, OSError) as exc:
            raise LinkError(f"{self.name}: write failed: {_first_line(exc)}") from None

    def close(self) -> None:
        with contextlib.suppress(self._error, OSError):
            self._port.close()


class UdpTransport(Transport):
    """A UDP socket connected to the board (one frame per datagram)."""

    def __init__(self, address: str, port: int):
        self.name = f"udp {address}:{port}"
        try:
            self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._sock.connect((address, port))
            self._sock.setblocking(False)
        except OSError as exc:
            raise LinkError(f"cannot open {self.name}: {_first_line(exc)}") from None

    def read(self, timeout: float) -> bytes:
        chunks = []
        try:
            ready, _, _ = select.select([self._sock], [], [], max(timeout, 0.0))
            while ready:
                try:
                    chunks.append(self._sock.recv(2048))
                except BlockingIOError:
                    break
        except ConnectionRefusedError:
            raise LinkError(f"{self.name}: connection refused (no board listening)") from None
        except OSError as exc:
            raise LinkError(f"{self.name}: {_first_line(exc)}") from None
        return b"".join(chunks)

    def write(self, data: bytes) -> None:
        try:
            self._sock.send(data)
        except ConnectionRefusedError:
            raise LinkError(f"{self.name}: connection refused (no board listening)") from None
        except BlockingIOError:
            pass  # the socket buffer is full: the frame is lost, as on the wire
        except OSError as exc:
            raise LinkError(f"{self.name}: write failed: {_first_line(exc)}") from None

    def close(self) -> None:
        self._sock.close()


def open_transport(p: HardwareParams) -> Transport:
    """The link ``hardware.transport`` names."""
    if p.transport == "udp":
        return UdpTransport(p.address, p.udp_port)
    return SerialTransport(p.port, p.baud)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
