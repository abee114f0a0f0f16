"""Hosts in network namespaces for DDS tests across a network: the robot in one, the PC in another.

* :class:`Hosts`: network namespaces joined by a veth pair (two hosts), a bridge in a switch namespace
  (three or more), or, with ``wire=True``, two TAP devices joined by :mod:`netns_wire`, a user-space
  cable that adds delay and loss (this kernel has no ``sch_netem``). Addresses 10.213.0.<i+1>/24,
  loopback up in each namespace. Names carry this process's PID and a counter, so parallel runs never
  collide; :func:`remove_leftovers` deletes those of dead processes. :meth:`Hosts.close` deletes every
  namespace and link it made (nothing of it is left in the root namespace either).
* :func:`discovery_env`: what a host's nodes need to find the others (ROS_AUTOMATIC_DISCOVERY_RANGE,
  ROS_STATIC_PEERS), as the README tells users.
* :class:`HostNodeSet`: a :class:`~hopper_sim.system.processes.NodeSet` that starts each node inside its
  host's namespace (``ip netns exec NS env VAR=... python -m module``: ``ip`` execs, so the PID is the
  node's and the node is stopped by it).
* fixture ``lab`` (needs ``ros_domain`` of :mod:`ros_helpers`): a :class:`Lab` that makes hosts and node
  sets and, when the test ends, stops every node by its PID, then deletes every host.

Every namespace operation needs root and the ``ip`` command; :func:`netns_unavailable` says why not.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import pytest

from hopper_sim.system.processes import NodeSet, ros_env

PREFIX = "hnet"
"""Namespace names: ``hnet<pid>-<n>-<role>``."""
IFACE_PREFIX = "hn"
"""Interface names: ``hn<pid>_<n><tag>`` (at most 15 characters)."""
SUBNET = "10.213.0"
WIRE = Path(__file__).with_name("netns_wire.py")
_NS_RE = re.compile(rf"^{PREFIX}(\d+)-\d+-\w+$")
_IF_RE = re.compile(rf"^{IFACE_PREFIX}(\d+)_\w+$")
_counter = 0


def netns_unavailable() -> str | None:
    """Why namespaces cannot be made here (None: they can)."""
    if shutil.which("ip") is None:
        return "no 'ip' command (iproute2) on this machine"
    if os.geteuid() != 0:
        return "network namespaces need root (ip netns add)"
    probe = f"{PREFIX}{os.getpid()}-0-probe"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if made.returncode != 0:
        return f"cannot create a network namespace: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


def wire_unavailable() -> str | None:
    """Why :mod:`netns_wire` cannot run here (None: it can)."""
    if not os.path.exists("/dev/net/tun"):
        return "no /dev/net/tun (TAP devices) for the delay/loss wire"
    return netns_unavailable()


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run ``ip ARGS``; raise with its stderr when ``check`` and it fails."""
    done = subprocess.run(["ip", *args], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {done.stderr.strip()}")
    return done


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def our_namespaces() -> list[str]:
    """Every namespace named by this module (any PID)."""
    out = ip("netns", "list", check=False).stdout
    return [line.split()[0] for line in out.splitlines() if line.split() and _NS_RE.match(line.split()[0])]


def our_root_links() -> list[str]:
    """Links in the root namespace named by this module (any PID): only while a Hosts is being built."""
    out = ip("-o", "link", "show", check=False).stdout
    names = [line.split(":")[1].strip().split("@")[0] for line in out.splitlines() if line.count(":") >= 2]
    return [n for n in names if _IF_RE.match(n)]


def remove_leftovers() -> list[str]:
    """Delete the namespaces and root links of processes that are gone (a killed test run); the names."""
    removed = []
    for name in our_namespaces():
        m = _NS_RE.match(name)
        if m and not _alive(int(m.group(1))):
            ip("netns", "del", name, check=False)
            removed.append(name)
    for link in our_root_links():
        m = _IF_RE.match(link)
        if m and not _alive(int(m.group(1))):
            ip("link", "del", link, check=False)
            removed.append(link)
    return removed


class Hosts:
    """Named hosts, each a network namespace with one interface on a shared /24."""

    def __init__(self, roles: Sequence[str], wire: bool = False, seed: int = 13) -> None:
        global _counter
        _counter += 1
        if len(set(roles)) != len(roles) or len(roles) < 2:
            raise ValueError(f"need two or more distinct roles, got {roles}")
        if wire and len(roles) != 2:
            raise ValueError("the delay/loss wire joins exactly two hosts")
        self.roles = tuple(roles)
        self.n = _counter
        self.tag = f"{os.getpid()}-{self.n}"
        self.ns = {r: f"{PREFIX}{self.tag}-{r}" for r in roles}
        self.addr = {r: f"{SUBNET}.{i + 1}" for i, r in enumerate(roles)}
        self.iface: dict[str, str] = {}
        self.switch: str | None = None
        self.wire: subprocess.Popen | None = None
        self.wire_log: list[str] = []
        self.closed = False
        try:
            self._build(wire, seed)
        except BaseException:
            self.close()
            raise

    def _ifname(self, tag: str) -> str:
        name = f"{IFACE_PREFIX}{os.getpid()}_{self.n}{tag}"
        assert len(name) <= 15, name
        return name

    def _build(self, wire: bool, seed: int) -> None:
        for r in self.roles:
            ip("netns", "add", self.ns[r])
            ip("-n", self.ns[r], "link", "set", "lo", "up")
        if wire:
            a, b = (self._ifname(f"t{i}") for i in range(2))
            self.wire = subprocess.Popen(
                [sys.executable, str(WIRE), a, b, "--seed", str(seed)],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
                start_new_session=True,
            )
            self._wire_line("ready")
            for r, dev in zip(self.roles, (a, b), strict=True):
                ip("link", "set", dev, "netns", self.ns[r])
                self.iface[r] = dev
        elif len(self.roles) == 2:
            a, b = (self._ifname(f"v{i}") for i in range(2))
            ip("link", "add", a, "type", "veth", "peer", "name", b)
            for r, dev in zip(self.roles, (a, b), strict=True):
                ip("link", "set", dev, "netns", self.ns[r])
                self.iface[r] = dev
        else:
            self.switch = f"{PREFIX}{self.tag}-switch"
            ip("netns", "add", self.switch)
            bridge = self._ifname("br")
            ip("-n", self.switch, "link", "add", bridge, "type", "bridge")
            ip("-n", self.switch, "link", "set", bridge, "up")
            for i, r in enumerate(self.roles):
                host, port = self._ifname(f"h{i}"), self._ifname(f"s{i}")
                ip("link", "add", host, "type", "veth", "peer", "name", port)
                ip("link", "set", host, "netns", self.ns[r])
                ip("link", "set", port, "netns", self.switch)
                ip("-n", self.switch, "link", "set", port, "master", bridge)
                ip("-n", self.switch, "link", "set", port, "up")
                self.iface[r] = host
        for r in self.roles:
            ip("-n", self.ns[r], "addr", "add", f"{self.addr[r]}/24", "dev", self.iface[r])
            ip("-n", self.ns[r], "link", "set", self.iface[r], "up")

    def _wire_line(self, expect: str, timeout: float = 10.0) -> str:
        assert self.wire is not None and self.wire.stdout is not None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.wire.stdout.readline()
            if not line:
                raise RuntimeError(f"netns_wire exited: {''.join(self.wire_log)}")
            self.wire_log.append(line)
            if line.startswith(expect):
                return line.strip()
        raise RuntimeError(f"netns_wire did not answer '{expect}' in {timeout} s")

    def impair(self, delay_ms: float = 0.0, loss: float = 0.0) -> None:
        """Delay (each direction) and loss (each direction) on the wire from now on."""
        if self.wire is None or self.wire.stdin is None:
            raise RuntimeError("impairments need Hosts(..., wire=True)")
        self.wire.stdin.write(f"set {delay_ms} {loss}\n")
        self.wire.stdin.flush()
        self._wire_line("ok")

    def link(self, role: str, up: bool) -> None:
        """``ip link set dev IFACE up|down`` on ``role``'s interface, inside its namespace."""
        ip("-n", self.ns[role], "link", "set", "dev", self.iface[role], "up" if up else "down")

    def command(self, role: str, cmd: Sequence[str], env: Mapping[str, str] | None = None) -> list[str]:
        """``cmd`` run inside ``role``'s namespace with ``env`` added to the environment."""
        extra = [f"{k}={v}" for k, v in (env or {}).items()]
        return ["ip", "netns", "exec", self.ns[role], "env", *extra, *cmd]

    def run(self, role: str, *cmd: str) -> subprocess.CompletedProcess:
        """Run a short command in ``role``'s namespace (e.g. ``ip addr``); its output."""
        return subprocess.run(self.command(role, cmd), capture_output=True, text=True, timeout=30)

    def close(self) -> None:
        """Stop the wire, delete every namespace (their links go with them) and any root link left."""
        if self.closed:
            return
        self.closed = True
        if self.wire is not None:
            with contextlib.suppress(OSError, ValueError):
                assert self.wire.stdin is not None
                self.wire.stdin.write("quit\n")
                self.wire.stdin.flush()
            try:
                out, _ = self.wire.communicate(timeout=5)
                self.wire_log.append(out)
            except subprocess.TimeoutExpired:
                self.wire.kill()
                self.wire.wait()
        for ns in [*self.ns.values(), *([self.switch] if self.switch else [])]:
            ip("netns", "del", ns, check=False)
        mine = re.compile(rf"^{IFACE_PREFIX}{os.getpid()}_{self.n}\D")
        for link in our_root_links():
            if mine.match(link):
                ip("link", "del", link, check=False)

    def wire_stats(self) -> str:
        """The wire's ``stats forwarded=N dropped=M`` line (after :meth:`close`)."""
        hits = [line for text in self.wire_log for line in text.splitlines() if line.startswith("stats")]
        return hits[-1] if hits else ""

    def __enter__(self) -> Hosts:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def discovery_env(hosts: Hosts, role: str, how: str = "static") -> dict[str, str]:
    """Discovery settings for ``role``'s nodes.

    * ``static``: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_STATIC_PEERS`` = the other hosts'
      addresses (no multicast leaves the host; the peers are contacted by unicast).
    * ``subnet``: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (multicast discovery on the link), no peers.
    * ``off``: ``OFF`` with the static peers (measured: it discovers nothing, the peers are ignored).
    """
    peers = ";".join(a for r, a in hosts.addr.items() if r != role)
    if how == "static":
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_STATIC_PEERS": peers}
    if how == "subnet":
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "ROS_STATIC_PEERS": ""}
    if how == "off":
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF", "ROS_STATIC_PEERS": peers}
    raise ValueError(f"unknown discovery setting {how!r}")


class HostNodeSet(NodeSet):
    """Nodes started inside their host's namespace: ``placement`` maps a node name to a role."""

    def __init__(self, hosts: Hosts, placement: Mapping[str, str], domain: int, how: str = "static",
                 extra: Mapping[str, str] | None = None, out=None) -> None:
        """``how``: :func:`discovery_env`; ``extra``: more environment for every node (e.g. a Fast DDS profile)."""
        super().__init__(env=ros_env(domain), out=out)
        self.hosts = hosts
        self.placement = dict(placement)
        self.how = how
        self.extra = dict(extra or {})

    def start(self, name: str, command: Sequence[str]):
        role = self.placement[name]
        env = {**discovery_env(self.hosts, role, self.how), **self.extra}
        return super().start(name, self.hosts.command(role, command, env))


class Lab:
    """The hosts and node sets of one test; :meth:`close` stops every node, then deletes every host."""

    def __init__(self, domain: int) -> None:
        self.domain = domain
        self.made: list[Hosts] = []
        self.node_sets: list[NodeSet] = []

    def hosts(self, roles: Sequence[str], wire: bool = False) -> Hosts:
        if wire and (why := wire_unavailable()):
            pytest.skip(why)
        h = Hosts(roles, wire=wire)
        self.made.append(h)
        return h

    def nodes(self, hosts: Hosts, placement: Mapping[str, str], how: str = "static",
              extra: Mapping[str, str] | None = None) -> HostNodeSet:
        ns = HostNodeSet(hosts, placement, self.domain, how, extra)
        self.node_sets.append(ns)
        return ns

    def close(self) -> None:
        for nodes in self.node_sets:
            nodes.stop_all(timeout=3.0)
        for h in self.made:
            h.close()


@pytest.fixture(name="lab")
def lab_fixture(ros_domain: int) -> Iterator[Lab]:
    """A :class:`Lab` on the test's reserved domain; skipped where namespaces cannot be made. Leftovers of
    dead runs are deleted first; after the test nothing of this one may be left (asserted)."""
    reason = netns_unavailable()
    if reason:
        pytest.skip(reason)
    remove_leftovers()
    lab = Lab(ros_domain)
    try:
        yield lab
    finally:
        lab.close()
        left = [n for n in our_namespaces() if n.startswith(f"{PREFIX}{os.getpid()}-")]
        links = [n for n in our_root_links() if n.startswith(f"{IFACE_PREFIX}{os.getpid()}_")]
        assert not left and not links, f"left behind: {left + links}"
