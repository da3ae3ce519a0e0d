"""Termination conditions: a wall-clock deadline that long computations poll.

Modelled on OMPL's ``PlannerTerminationCondition``: code that may run long calls
:meth:`Deadline.check` (cheap) at regular points; it raises :class:`DeadlineExceeded`,
which planners turn into the ``timeout`` status.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field


class DeadlineExceeded(Exception):
    """Raised by :meth:`Deadline.check` once the deadline has passed."""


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
        return time.perf_counter() >= self.at

    def check(self) -> None:
        """Raise :class:`DeadlineExceeded` if the deadline has passed."""
        if time.perf_counter() >= self.at:
            raise DeadlineExceeded

    def remaining(self) -> float:
        return max(0.0, self.at - time.perf_counter())

    def elapsed(self) -> float:
        return time.perf_counter() - self.started
