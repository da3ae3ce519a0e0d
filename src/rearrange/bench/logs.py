"""A run's log: what the run prints, copied from a pipe into a file, capped in size.

The run's stdout and stderr are the write end of a pipe; a thread of the supervising process
copies it into ``logs/<run>.log``.  The first ``limit`` bytes (less a tail) are kept as they
come; past that the output is drained but dropped, except the last bytes (where a traceback
is), which follow a line saying how much was cut.  A planner printing in a loop thus costs a
bounded file, and it is never blocked or killed for printing.
"""

from __future__ import annotations

import contextlib
import os
import threading
from pathlib import Path
from typing import BinaryIO

#: Bytes read from the pipe at a time.
CHUNK = 1 << 20
#: At most this many of the last bytes of a cut log are kept after the cut line.
TAIL = 64 << 10


class LogPump:
    """Copies the pipe ``read_fd`` into ``path`` (created on first output) in a thread."""

    def __init__(self, read_fd: int, path: str | Path, limit_bytes: int) -> None:
        self.path = Path(path)
        self.limit = max(0, int(limit_bytes))
        self.tail_size = min(TAIL, self.limit // 2)
        self.cut_bytes = 0
        self._fd = read_fd
        self._thread = threading.Thread(target=self._pump, daemon=True, name="bench-log")
        self._thread.start()

    def close(self, timeout: float = 5.0) -> None:
        """Wait for the end of the output (every writer closed), then close the pipe."""
        self._thread.join(timeout)
        if not self._thread.is_alive():
            with contextlib.suppress(OSError):
                os.close(self._fd)

    def _pump(self) -> None:
        """Drain the pipe to its end; a log that cannot be written is given up, not the run."""
        head_limit = self.limit - self.tail_size
        written = 0
        tail = bytearray()
        out: BinaryIO | None = None
        broken = False
        while True:
            try:
                chunk = os.read(self._fd, CHUNK)
            except OSError:
                break
            if not chunk:
                break
            room = head_limit - written
            if room > 0:
                head, chunk = chunk[:room], chunk[room:]
                written += len(head)
                if not broken:
                    try:
                        out = out or self.path.open("ab")
                        out.write(head)
                    except OSError:  # disk full, folder gone: keep draining, stop writing
                        broken = True
            if chunk:
                self.cut_bytes += len(chunk)
                tail += chunk
                if len(tail) > self.tail_size:
                    del tail[: len(tail) - self.tail_size]
        self.cut_bytes = max(0, self.cut_bytes - len(tail))
        with contextlib.suppress(OSError):
            if not broken and tail:
                out = out or self.path.open("ab")
                if self.cut_bytes:
                    out.write(
                        f"\n[log cut: {self.cut_bytes} bytes of output dropped here; a log keeps "
                        f"{self.limit} bytes, the start and the last {len(tail)}]\n".encode()
                    )
                out.write(bytes(tail))
        if out is not None:
            with contextlib.suppress(OSError):
                out.close()
