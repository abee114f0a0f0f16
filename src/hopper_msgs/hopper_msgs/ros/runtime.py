"""The ``main()`` of every hopper node: init, spin, and a clean stop whatever ends the run.

Exit codes: 0 after Ctrl-C / SIGTERM or when the node finishes its run, 2 on invalid parameters
(one line through the node's logger, no traceback), 1 if the node reports a failure.

SIGINT and SIGTERM are handled here, not by rclpy (whose handler shuts the context down at once): the
signal only asks the spin loop to stop, so the node's :meth:`on_stop` (a summary, a safe motor
command) still runs with a live context and its log lines reach ``/rosout``; only then are the node,
the executor and the context torn down, in that order. A signal during start-up (before the node
exists) ends the process the same way, with exit code 0 and no traceback.

Before the node's writers go, :func:`~hopper_msgs.ros.delivery.deliver_pending` waits (bounded) until every
matched reliable reader has acknowledged what they wrote: a reader that was starved of CPU near the end
(a recorder on a loaded machine) still gets its repairs, which a deleted writer can no longer send.
"""

from __future__ import annotations

import gc
import signal
import sys
import time
from collections.abc import Callable, Sequence

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..params import ParamError
from ..robot_interface import RobotInterfaceError
from .delivery import deliver_pending, use_prompt_repairs
from .pacing import PacedLoop

EXIT_OK, EXIT_FAILED, EXIT_BAD_PARAMS = 0, 1, 2
SPIN_TIMEOUT_S = 0.1
"""Longest wait for work before the loop looks at the stop flag again."""


class NodeFinished(Exception):
    """Raised from a callback when the node's run is over; ``code`` is the exit code."""

    raised: NodeFinished | None = None
    """The last one raised in this process: rclpy's EventsExecutor (C++) does not hand a callback's
    exception back as it was raised (a ``SystemError``), so the spin loop looks here."""

    def __init__(self, code: int = EXIT_OK, reason: str = ""):
        super().__init__(code, reason)
        self.code = code
        self.reason = reason
        NodeFinished.raised = self


def finish(code: int = EXIT_OK, reason: str = "") -> None:
    """End the run after the current callback (for callbacks of any executor; raising :class:`NodeFinished`
    from an EventsExecutor callback works too, but that executor logs it as a fatal error)."""
    NodeFinished(code, reason)


class StopRequest:
    """Set by SIGINT/SIGTERM; the spin loop polls it."""

    def __init__(self) -> None:
        self.requested = False
        self.signal: int | None = None

    def __call__(self, signum: int, _frame) -> None:
        self.requested = True
        self.signal = signum

    def install(self) -> None:
        signal.signal(signal.SIGINT, self)
        signal.signal(signal.SIGTERM, self)


class StartError(Exception):
    """rclpy could not start (a bad ``--ros-args``: an unreadable params file, a bad remap); one line."""


def init_rclpy(name: str, args: Sequence[str], **kwargs) -> None:
    """``rclpy.init`` with its errors as one :class:`StartError` line instead of a traceback, with Fast DDS's
    prompt-repair timings unless a profile is named (:func:`~hopper_msgs.ros.delivery.use_prompt_repairs`)."""
    use_prompt_repairs()
    try:
        rclpy.init(args=list(args), **kwargs)
    except Exception as exc:  # rclpy raises RCLError (pybind11) with a multi-line text
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise StartError(f"{name}: cannot start: {first}") from None


def run_node(
    name: str,
    factory: Callable[[], Node | Sequence[Node]],
    argv: Sequence[str] | None = None,
    events: Callable[[Sequence[Node]], bool] | None = None,
) -> int:
    """Create the node (or the nodes of one process) with ``factory`` and spin them in one executor until one
    finishes or a signal asks them to stop. A node's ``paced`` :class:`~.pacing.PacedLoop` (if any) is run by
    the spin loop at its deadlines. ``events(nodes)`` true: rclpy's EventsExecutor (C++ event queue, far less
    work per callback than the SingleThreadedExecutor; spun with a finite timeout, as it busy-loops without;
    it cannot call subscription callbacks that take the message info, so only for nodes without them)."""
    NodeFinished.raised = None
    stop = StopRequest()
    stop.install()  # before rclpy.init: a Ctrl-C during start-up is a clean stop too
    args = list(sys.argv if argv is None else argv)
    try:
        init_rclpy(name, args, signal_handler_options=SignalHandlerOptions.NO)
    except StartError as exc:
        print(exc, file=sys.stderr)
        return EXIT_BAD_PARAMS
    nodes: list[Node] = []
    executor = None
    code = EXIT_OK
    try:
        try:
            made = factory()
            nodes = [made] if isinstance(made, Node) else list(made)
        except (ParamError, ParameterException) as exc:
            rclpy.logging.get_logger(name).fatal(f"invalid parameters: {exc}")
            return EXIT_BAD_PARAMS
        except RobotInterfaceError as exc:
            rclpy.logging.get_logger(name).fatal(f"robot: {exc}")
            return EXIT_FAILED
        except NodeFinished as done:
            return done.code
        except Exception as exc:  # e.g. rcl cannot create the node (DDS security requested but not built in)
            first = str(exc).splitlines()[0] if str(exc) else ""
            rclpy.logging.get_logger(name).fatal(f"cannot start: {type(exc).__name__}: {first}")
            return EXIT_FAILED
        executor = EventsExecutor() if events is not None and events(nodes) else SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
        code = _spin(executor, stop, [p for n in nodes if (p := getattr(n, "paced", None)) is not None])
        return code
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_OK
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not cut the clean-up short
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        for node in reversed(nodes):  # the plant of a composed loop is made last and stopped first
            _on_stop(node, code)
            deliver_pending(node)
        for node in reversed(nodes):
            if executor is not None:
                executor.remove_node(node)
            node.destroy_node()
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown()
        gc.collect()  # finalise rclpy futures now, not at interpreter exit (avoids 'Exception ignored' noise)


def _spin(executor: Executor, stop: StopRequest, loops: Sequence[PacedLoop] = ()) -> int:
    """Spin until a stop; between DDS callbacks, run the paced loops whose deadline has come."""
    clock = time.monotonic
    while not stop.requested:
        try:
            timeout = SPIN_TIMEOUT_S
            for loop in loops:
                now = clock()
                loop.run_due(now)
                if (wait := loop.wait(clock())) is not None:
                    timeout = min(timeout, wait)
            executor.spin_once(timeout_sec=timeout)
            if NodeFinished.raised is not None:
                return NodeFinished.raised.code  # finish() called in a callback
        except NodeFinished as done:
            return done.code
        except SystemError:
            if NodeFinished.raised is None:
                raise
            return NodeFinished.raised.code  # raised in a callback of the EventsExecutor
    return EXIT_OK


def _on_stop(node: Node, code: int) -> None:
    """The node's own last words (``on_stop(code)``), logged while the context is still alive."""
    hook = getattr(node, "on_stop", None)
    if hook is None:
        return
    try:
        hook(code)
    except Exception as exc:  # the clean-up must go on: report, do not raise
        node.get_logger().error(f"on_stop failed: {type(exc).__name__}: {exc}")
