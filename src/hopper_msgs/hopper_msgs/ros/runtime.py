"""The ``main()`` of every hopper node: init, spin on a SingleThreadedExecutor, clean exit codes.

Exit codes: 0 after Ctrl-C / SIGTERM or when the node finishes its run, 2 on invalid parameters
(one line on stderr through the node's logger, no traceback), 1 if the node reports a failure.
"""

from __future__ import annotations

import gc
import signal
import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from ..params import ParamError

EXIT_OK, EXIT_FAILED, EXIT_BAD_PARAMS = 0, 1, 2


class NodeFinished(Exception):
    """Raised from a callback when the node's run is over; ``code`` is the exit code."""

    def __init__(self, code: int = EXIT_OK):
        super().__init__(code)
        self.code = code


def run_node(name: str, factory: Callable[[], Node], argv: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` and spin it until shutdown; return the exit code."""
    args = list(sys.argv if argv is None else argv)
    rclpy.init(args=args)
    node = None
    executor = SingleThreadedExecutor()
    try:
        try:
            node = factory()
        except (ParamError, ParameterException) as exc:
            rclpy.logging.get_logger(name).fatal(f"invalid parameters: {exc}")
            return EXIT_BAD_PARAMS
        executor.add_node(node)
        try:
            executor.spin()
        except NodeFinished as done:
            return done.code
        return EXIT_OK
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_OK
    finally:
        # A second Ctrl-C (or a launcher's SIGINT after the terminal's) must not cut the clean-up short.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        gc.collect()  # finalise rclpy futures now, not at interpreter exit (avoids 'Exception ignored' noise)
