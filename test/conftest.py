"""Session set-up for the suite.

A suite started as a background job of a non-interactive shell (``make test &`` in a script, a CI step)
inherits SIGINT ignored: every child it starts would then ignore the SIGINT that stops it, and the tests of
Ctrl-C handling would test the shell instead. The suite restores Python's own handler, so children start
with the default disposition, as they do from a terminal.
"""

from __future__ import annotations

import signal

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
