"""Start a node so that Ctrl-C or SIGTERM at any moment, its imports included, ends it quietly.

A console script imports its node module (rclpy, numpy, ...) before the node's ``main()`` can handle
signals; a Ctrl-C in that second would print a ``KeyboardInterrupt`` traceback. :func:`launch`
installs a handler that exits with code 0 first (before the node exists there is nothing to clean up),
then imports the node and runs its ``main()``, which installs its own handlers (a clean stop).

Console scripts point at :func:`launcher` functions (``hopper_sim.executables``); ``python -m
hopper_msgs.entry module:function [args]`` does the same for any target. This module imports nothing
heavy.
"""

from __future__ import annotations

import importlib
import signal
import sys
from collections.abc import Callable

EXIT_STOPPED = 0
"""Exit code of a node stopped by a signal before it ran (the documented code of a Ctrl-C)."""


def launch(target: str, stopped: int = EXIT_STOPPED, argv: list[str] | None = None) -> int:
    """Import ``module:function`` and return what it returns; a signal during the import exits with
    ``stopped`` (0 for a node, 130 for the ``hopper`` command), no traceback.

    The stop signals are blocked during the import (a launcher may have started us with them blocked
    already, :mod:`hopper_sim.system.processes`): one that comes meanwhile stays pending and is looked at
    once the import is done, so no exception is ever raised inside numpy's or rclpy's import machinery
    (an exception raised there by a handler could surface as a chained traceback)."""
    stops = {signal.SIGINT, signal.SIGTERM}

    def _stop_quietly(_signum: int, _frame) -> None:
        raise SystemExit(stopped)

    signal.pthread_sigmask(signal.SIG_BLOCK, stops)
    previous = signal.signal(signal.SIGINT, _stop_quietly), signal.signal(signal.SIGTERM, _stop_quietly)
    module, _, name = target.partition(":")
    main = getattr(importlib.import_module(module), name)
    if signal.sigpending() & stops:  # stopped during the start-up: discard the signal, end quietly
        for signum in stops:
            signal.signal(signum, signal.SIG_IGN)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, stops)
        return stopped
    signal.pthread_sigmask(signal.SIG_UNBLOCK, stops)  # a signal from here on: SystemExit(stopped)
    signal.signal(signal.SIGINT, previous[0])  # from here on ``main`` handles signals its own way
    signal.signal(signal.SIGTERM, previous[1])
    return int((main() if argv is None else main(argv)) or 0)


def launcher(target: str, stopped: int = EXIT_STOPPED) -> Callable[..., int]:
    """A console-script function that runs ``target`` through :func:`launch` (``argv``: passed on)."""

    def run(argv: list[str] | None = None) -> int:
        return launch(target, stopped, argv)

    run.__qualname__ = run.__name__ = f"launch_{target.rpartition(':')[0].rpartition('.')[2]}"
    return run


def main() -> int:
    """``python -m hopper_msgs.entry module:function [node arguments]``."""
    if len(sys.argv) < 2 or ":" not in sys.argv[1]:
        print("usage: python -m hopper_msgs.entry module:function [args...]", file=sys.stderr)
        return 2
    target = sys.argv[1]
    sys.argv = [target.partition(":")[0], *sys.argv[2:]]
    try:
        return launch(target)
    except KeyboardInterrupt:
        return EXIT_STOPPED


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:  # a Ctrl-C before the handler was installed
        sys.exit(EXIT_STOPPED)
