"""Process management for the nodes: start them as child processes, stream their logs, stop them.

:class:`NodeSet` is what ``hopper launch``, ``hopper demo`` and the tests use::

    with NodeSet(env=ros_env()) as nodes:
        nodes.start("plant", node_command("hopper_sim", "plant", ["--ros-args", ...]))
        nodes.wait("plant", timeout=30.0)
    # every node stopped here (SIGINT, then SIGTERM, then SIGKILL), even on an exception

Each child gets its own session (the terminal's Ctrl-C goes to the launcher, which stops the
children by their own PIDs) and, on Linux, dies with the launcher (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import contextlib
import ctypes
import fcntl
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import TextIO

DISTRIBUTIONS = ("hopper_sim", "hopper_controller", "hopper_msgs")
"""Distributions whose console scripts are ROS executables (``hopper run <package> <executable>``)."""
STOP_TIMEOUT_S = 5.0
_PR_SET_PDEATHSIG = 1


DOMAIN_LIMIT = 101
"""ROS domain ids 0..100 (Fast DDS port mapping stays clear of the Linux ephemeral range)."""
_held_domain_locks: list = []


def reserve_domains(count: int, first: int = 0, candidates: Sequence[int] = range(DOMAIN_LIMIT)) -> list[int]:
    """``count`` ROS domain ids that no cooperating hopper process holds, searched from ``first``.

    A domain is held by an exclusive ``flock`` on ``/tmp/hopper-ros-domain-<id>.lock`` until this process
    exits, so parallel test runs and demos never share a domain (and never cross-talk).
    """
    n = len(candidates)
    got: list[int] = []
    for i in range(n):
        domain = candidates[(first + i) % n]
        fh = open(f"/tmp/hopper-ros-domain-{domain}.lock", "w")  # noqa: SIM115 (held until exit)
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _held_domain_locks.append(fh)
        got.append(domain)
        if len(got) == count:
            return got
    raise LaunchError(f"no {count} free ROS_DOMAIN_ID(s) among {n}")


class LaunchError(Exception):
    """An unknown package/executable or a node that cannot be started."""


def executable_target(package: str, executable: str) -> str:
    """``module:function`` of a package's executable, from the console scripts of the distribution."""
    scripts = entry_points(group="console_scripts")
    for ep in scripts:
        if ep.name == executable and ep.dist is not None and _dist_name(ep.dist) == package:
            return ep.value
    ours = [ep for ep in scripts if ep.dist is not None and _dist_name(ep.dist) in DISTRIBUTIONS]
    ours = [ep for ep in ours if ep.name != "hopper"]  # the CLI itself is not a node
    known = sorted(f"{_dist_name(ep.dist)} {ep.name}" for ep in ours)
    raise LaunchError(f"no executable '{executable}' in package '{package}' (known: {'; '.join(known)})")


def _dist_name(dist) -> str:
    return dist.metadata["Name"].replace("-", "_")


def node_command(package: str, executable: str, args: Sequence[str] = ()) -> list[str]:
    """The command line running ``package executable`` with this interpreter, through
    :mod:`hopper_msgs.entry` as the console script does (a signal during start-up is a quiet exit)."""
    return [sys.executable, "-m", ENTRY_MODULE, executable_target(package, executable), *args]


DOMAIN_ID_MAX = 232
"""The largest ROS_DOMAIN_ID rmw accepts."""


def domain_from_env(env: Mapping[str, str] | None = None) -> int | None:
    """``ROS_DOMAIN_ID`` of the environment (None if unset), or a one-line :class:`LaunchError`."""
    text = (os.environ if env is None else env).get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return None
    if not text.isdigit() or int(text) > DOMAIN_ID_MAX:
        raise LaunchError(f"ROS_DOMAIN_ID={text!r} is not a ROS domain id (an integer from 0 to {DOMAIN_ID_MAX})")
    return int(text)


def ros_env(domain_id: int | None = None, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for nodes: discovery kept to this host unless the caller's environment says otherwise."""
    env = dict(os.environ if base is None else base)
    if domain_id is None:
        domain_from_env(env)  # refuse a bad one before any node starts
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    env["PYTHONUNBUFFERED"] = "1"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    return env


STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _die_with_parent() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _node_setup() -> None:
    """In a node's child before exec: die with the launcher, and start with SIGINT/SIGTERM blocked, so a
    stop requested while the interpreter starts stays pending until :func:`hopper_msgs.entry.launch` has
    its handler and unblocks them (a clean exit 0, not Python's KeyboardInterrupt inside its start-up).
    Only for commands that run through ``hopper_msgs.entry``: anything else would never unblock them."""
    _die_with_parent()
    signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)


def _preexec(command: Sequence[str]):
    if not sys.platform.startswith("linux"):
        return None
    return _node_setup if ENTRY_MODULE in command else _die_with_parent


ENTRY_MODULE = "hopper_msgs.entry"


@dataclass
class Child:
    """One started node: its process and the lines it printed."""

    name: str
    process: subprocess.Popen
    lines: list[str] = field(default_factory=list)
    stopping: bool = False
    reader: threading.Thread | None = None

    @property
    def returncode(self) -> int | None:
        return self.process.poll()


class NodeSet:
    """Child processes with prefixed, streamed logs; stopped by their own PIDs on exit."""

    def __init__(self, env: Mapping[str, str] | None = None, out: TextIO | None = sys.stdout, cwd: str | None = None):
        self.env = dict(ros_env() if env is None else env)
        self.out = out
        self.cwd = cwd
        self.children: dict[str, Child] = {}
        self._lock = threading.Lock()

    def __enter__(self) -> NodeSet:
        return self

    def __exit__(self, *exc) -> None:
        self.stop_all()

    def start(self, name: str, command: Sequence[str]) -> Child:
        """Start ``command`` as node ``name`` (a name may be started again once its process ended)."""
        old = self.children.get(name)
        if old is not None and old.returncode is None:
            raise LaunchError(f"node '{name}' is already running (pid {old.process.pid})")
        proc = subprocess.Popen(
            list(command),
            env=self.env,
            cwd=self.cwd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
            start_new_session=True,
            preexec_fn=_preexec(command),
        )
        child = Child(name, proc)
        child.reader = threading.Thread(target=self._stream, args=(child,), daemon=True)
        child.reader.start()
        self.children[name] = child
        return child

    def _stream(self, child: Child) -> None:
        assert child.process.stdout is not None
        for line in child.process.stdout:
            line = line.rstrip("\n")
            child.lines.append(line)
            if self.out is not None:
                with self._lock:
                    print(f"[{child.name}] {line}", file=self.out, flush=True)

    def signal(self, name: str, sig: int) -> None:
        """Send ``sig`` to node ``name`` by its PID (e.g. SIGKILL to simulate a crash)."""
        child = self.children[name]
        if child.returncode is None:
            child.stopping = sig in (signal.SIGINT, signal.SIGTERM)
            os.kill(child.process.pid, sig)

    def wait(self, name: str, timeout: float | None = None) -> int | None:
        """Wait for node ``name`` to exit; its return code, or None on timeout."""
        try:
            return self.children[name].process.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def wait_any(self, timeout: float | None = None, poll: float = 0.05) -> Child | None:
        """Wait until any node exits (it is returned) or ``timeout`` elapses (None)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while deadline is None or time.monotonic() < deadline:
            for child in self.children.values():
                if child.returncode is not None and not child.stopping:
                    return child
            time.sleep(poll)
        return None

    def stop(self, name: str, timeout: float = STOP_TIMEOUT_S) -> int:
        """SIGINT, then SIGTERM, then SIGKILL after ``timeout`` each; the return code."""
        child = self.children[name]
        child.stopping = True
        proc = child.process
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if proc.poll() is not None:
                break
            try:
                os.kill(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                continue
        rc = proc.wait()
        if child.reader is not None:
            child.reader.join(1.0)
        return rc

    def stop_all(self, timeout: float = STOP_TIMEOUT_S) -> dict[str, int]:
        """Stop every node (SIGINT to all first, so they shut down in parallel); ``{name: return code}``."""
        for child in self.children.values():
            child.stopping = True
            if child.returncode is None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(child.process.pid, signal.SIGINT)
        return {name: self.stop(name, timeout) for name in list(self.children)}

    def failed(self, codes: Mapping[str, int]) -> dict[str, int]:
        """The nodes of ``codes`` that exited with a non-zero code."""
        return {name: rc for name, rc in codes.items() if rc != 0}
