"""exit_process: a node's process ends with its code and its buffered output, without the
interpreter's teardown (no atexit handler runs)."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import atexit, sys
from tss_common.ros import exit_process
atexit.register(lambda: print("teardown ran", flush=True))
sys.stdout.write("last stdout line\\n")      # buffered: a pipe is not a terminal
sys.stderr.write("last stderr line\\n")
exit_process(3)
"""


def test_exit_process_keeps_the_code_and_the_buffered_output_and_skips_teardown():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert done.returncode == 3
    assert done.stdout == "last stdout line\n"      # flushed; the atexit handler did not run
    assert done.stderr == "last stderr line\n"
