"""Start the device emulator as a child process and learn where it listens (for hopper launch and tests).

::

    with start_emulator({"emulator.clock": "sync", "scenario.name": "drop"}) as emu:
        values = emu.hardware_values()   # {"hardware.transport": "serial", "hardware.port": "/dev/pts/7"}
        ...                              # give these to the plant node (node.backend: hopper_hw)

:meth:`EmulatorProcess.stop` sends SIGTERM (the emulator writes ``emulator.truth`` and exits), then
SIGKILL by PID if it has not exited within the timeout.
"""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class EmulatorStartError(RuntimeError):
    """The emulator did not start or did not print its port; one line."""


@dataclass
class EmulatorProcess:
    proc: subprocess.Popen
    transport: str
    """'serial' or 'udp'."""
    where: str
    """The pty slave path, or '127.0.0.1:<port>'."""

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def port(self) -> str | int:
        """The serial port path, or the UDP port number."""
        return int(self.where.rsplit(":", 1)[1]) if self.transport == "udp" else self.where

    def hardware_values(self) -> dict[str, Any]:
        """The ``hardware.*`` parameters that point the hopper_hw driver at this emulator."""
        if self.transport == "udp":
            return {"hardware.transport": "udp", "hardware.address": "127.0.0.1", "hardware.udp_port": self.port}
        return {"hardware.transport": "serial", "hardware.port": self.where}

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 10.0) -> int:
        """SIGTERM, wait up to ``timeout`` s, then SIGKILL; the exit code."""
        if self.proc.poll() is None:
            try:
                os.kill(self.proc.pid, signal.SIGTERM)
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
            except ProcessLookupError:
                pass
        if self.proc.stdout is not None:
            self.proc.stdout.close()
        return self.proc.wait()

    def __enter__(self) -> EmulatorProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def emulator_command(values: Mapping[str, Any] | None = None, params_file: str | Path | None = None) -> list[str]:
    cmd = [sys.executable, "-m", "hopper_sim.emulator.main"]
    if params_file is not None:
        cmd += ["--params", str(params_file)]
    for name, value in (values or {}).items():
        cmd += ["--set", f"{name}={json.dumps(value)}"]
    return cmd


def start_emulator(
    values: Mapping[str, Any] | None = None,
    params_file: str | Path | None = None,
    timeout: float = 20.0,
    stderr: Any = None,
) -> EmulatorProcess:
    """Start ``device_emulator`` with these parameters (dotted names); returns once it listens."""
    # its own session: a Ctrl-C in the terminal goes to the launcher, which stops the emulator after the
    # loop (0 N first); it still stops by itself when its parent dies
    proc = subprocess.Popen(emulator_command(values, params_file), stdout=subprocess.PIPE, stderr=stderr,
                            stdin=subprocess.DEVNULL, text=True, start_new_session=True)
    end = time.monotonic() + timeout
    line = ""
    while not line.endswith("\n"):
        ready, _, _ = select.select([proc.stdout], [], [], max(end - time.monotonic(), 0.0))
        chunk = os.read(proc.stdout.fileno(), 4096).decode() if ready else ""
        if not chunk:
            break
        line += chunk
    words = line.split()
    if len(words) != 3 or words[0] != "device_emulator":
        EmulatorProcess(proc, "", "").stop(timeout=2.0)
        raise EmulatorStartError(f"device emulator did not start (exit {proc.returncode}, printed {line!r})")
    return EmulatorProcess(proc, words[1], words[2])
