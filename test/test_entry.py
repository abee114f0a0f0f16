"""``hopper_msgs.entry``: a stop signal that comes while the node's module is being imported ends the process
quietly with the documented code, whatever the import does with exceptions (issue 9, item 6: a
``test_shutdown[reference]`` run once printed a traceback for a SIGINT during the numpy import)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

MODULE = textwrap.dedent(
    """
    import os, signal, time
    try:  # as some C-extension imports do: whatever went wrong becomes an ImportError
        os.kill(os.getpid(), signal.{sig})
        time.sleep(0.2)
    except BaseException as exc:
        raise ImportError("the extension failed to load") from exc

    def main():
        print("main ran")
        return 3
    """
)


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_during_the_import_ends_quietly_with_exit_0(tmp_path, sig):
    (tmp_path / "slow_node.py").write_text(MODULE.format(sig=sig))
    proc = subprocess.run(
        [sys.executable, "-m", "hopper_msgs.entry", "slow_node:main"],
        cwd=tmp_path, env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"},
        capture_output=True, text=True, timeout=60,
    )
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "", "")


def test_without_a_signal_the_node_runs(tmp_path):
    (tmp_path / "plain_node.py").write_text("def main():\n    print('main ran')\n    return 3\n")
    proc = subprocess.run(
        [sys.executable, "-m", "hopper_msgs.entry", "plain_node:main"],
        cwd=tmp_path, env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"},
        capture_output=True, text=True, timeout=60,
    )
    assert (proc.returncode, proc.stdout.strip()) == (3, "main ran")
