"""Termination conditions: a wall-clock deadline that long computations poll, and a memory cap.

Modelled on OMPL's ``PlannerTerminationCondition``: code that may run long calls
:meth:`Deadline.check` (cheap) at regular points; it raises :class:`DeadlineExceeded`,
which planners turn into the ``timeout`` status.

The same poll enforces a *memory cap*: inside ``with memory_cap(mib):`` every deadline's
:meth:`~Deadline.check` also reads the process's resident memory (at most every
:data:`MEMORY_POLL_SECONDS`) and raises :class:`MemoryCapExceeded` (a
:class:`DeadlineExceeded`, so every planner ends as it does on a timeout, with its best plan
so far) once it is above the cap.  The cap is a context, not a field of one deadline, so the
deadlines a planner derives for its phases are covered too.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import psutil

#: Seconds between two reads of the resident memory (a read costs about 20 microseconds).
MEMORY_POLL_SECONDS = 0.05


class DeadlineExceeded(Exception):
    """Raised by :meth:`Deadline.check` once the deadline has passed."""


class MemoryCapExceeded(DeadlineExceeded):
    """Raised by :meth:`Deadline.check` once the process's resident memory passed the cap."""


class MemoryGuard:
    """The cap of one :func:`memory_cap` block: polled by every :meth:`Deadline.check`."""

    def __init__(self, cap_mib: float) -> None:
        self.cap_mib = cap_mib
        self.reached = False
        self.peak_mib = 0.0
        self.next_poll = 0.0
        self._process = psutil.Process()

    def message(self) -> str:
        return f"memory cap of {self.cap_mib:g} MiB reached"

    def poll(self, now: float) -> None:
        """Raise :class:`MemoryCapExceeded` if the cap was (or is now) passed."""
        if not self.reached:
            self.next_poll = now + MEMORY_POLL_SECONDS
            rss_mib = self._process.memory_info().rss / 2**20
            self.peak_mib = max(self.peak_mib, rss_mib)
            self.reached = rss_mib > self.cap_mib
        if self.reached:
            raise MemoryCapExceeded(self.message())


_GUARD: contextvars.ContextVar[MemoryGuard | None] = contextvars.ContextVar(
    "rearrange_memory_guard", default=None
)


@contextlib.contextmanager
def memory_cap(cap_mib: float | None) -> Iterator[MemoryGuard | None]:
    """Within the block, :meth:`Deadline.check` refuses to go on past ``cap_mib`` MiB resident.

    ``None`` or ``0``: no cap.  Yields the guard (``guard.reached`` says whether it fired).
    """
    guard = MemoryGuard(cap_mib) if cap_mib else None
    token = _GUARD.set(guard)
    try:
        yield guard
    finally:
        _GUARD.reset(token)


@dataclass
class Deadline:
    """A point in ``time.perf_counter()`` time after which work must stop.

    ``Deadline.never()`` never expires; ``Deadline.after(seconds)`` expires that many seconds
    from now.  ``check()`` is cheap enough to call every few hundred operations.
    """

    at: float = math.inf
    started: float = field(default_factory=time.perf_counter)

    @classmethod
    def after(cls, seconds: float | None) -> Deadline:
        now = time.perf_counter()
        if seconds is None or math.isinf(seconds):
            return cls(math.inf, now)
        return cls(now + max(0.0, float(seconds)), now)

    @classmethod
    def never(cls) -> Deadline:
        return cls(math.inf)

    def expired(self) -> bool:
        guard = _GUARD.get()
        return time.perf_counter() >= self.at or (guard is not None and guard.reached)

    def check(self) -> None:
        """Raise :class:`DeadlineExceeded` if the deadline has passed (or the memory cap)."""
        now = time.perf_counter()
        if now >= self.at:
            raise DeadlineExceeded
        guard = _GUARD.get()
        if guard is not None and (guard.reached or now >= guard.next_poll):
            guard.poll(now)

    def remaining(self) -> float:
        guard = _GUARD.get()
        if guard is not None and guard.reached:
            return 0.0
        return max(0.0, self.at - time.perf_counter())

    def elapsed(self) -> float:
        return time.perf_counter() - self.started
