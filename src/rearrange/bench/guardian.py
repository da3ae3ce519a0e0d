"""The sweep's guardian: when the sweep's process ends, however it ends, so do its runs.

A small process, started once per sweep process, reads ``+PGID`` / ``-PGID`` lines on its
stdin (a pipe from the sweep) for each run's process group as it starts and ends.  When the
pipe closes (the sweep exited, crashed, or was killed with ``SIGKILL``, which no handler
sees) it kills every group still listed with ``SIGKILL`` and exits, so a run and every
subprocess its planner started die with the sweep.  It ignores ``SIGINT`` and ``SIGTERM``:
a Ctrl-C at the terminal is the sweep's to handle, and the guardian outlives it only until
the pipe closes.  The file runs as a script (``python -I guardian.py``): no package import,
so it starts in milliseconds.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading


class Guardian:
    """The sweep process's handle on its guardian process (started on first use)."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen[bytes] | None = None
        self._lock = threading.Lock()

    def watch(self, pgid: int) -> None:
        """Kill process group ``pgid`` should this process end before :meth:`release`."""
        self._send(f"+{pgid}\n")

    def release(self, pgid: int) -> None:
        """Process group ``pgid`` has been dealt with: forget it."""
        self._send(f"-{pgid}\n")

    def _send(self, line: str) -> None:
        with self._lock:
            if self._proc is None or self._proc.poll() is not None:
                self._proc = subprocess.Popen(
                    [sys.executable, "-I", __file__],
                    stdin=subprocess.PIPE,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    close_fds=True,
                )
            assert self._proc.stdin is not None
            with contextlib.suppress(OSError):
                self._proc.stdin.write(line.encode())
                self._proc.stdin.flush()


_GUARDIAN = Guardian()


def guardian() -> Guardian:
    """This process's guardian."""
    return _GUARDIAN


def main() -> None:
    """The guardian process: track groups from stdin, kill those left when it closes."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    groups: set[int] = set()
    for raw in sys.stdin.buffer:
        line = raw.strip()
        if len(line) > 1 and line[1:].isdigit():
            pgid = int(line[1:])
            if line[:1] == b"+":
                groups.add(pgid)
            else:
                groups.discard(pgid)
    for pgid in groups:
        with contextlib.suppress(OSError):
            os.killpg(pgid, signal.SIGKILL)


if __name__ == "__main__":
    main()
