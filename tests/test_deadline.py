"""The deadline and the memory cap that every deadline poll enforces."""

from __future__ import annotations

import pytest

from rearrange.deadline import Deadline, DeadlineExceeded, MemoryCapExceeded, memory_cap


def test_an_expired_deadline_raises_and_a_fresh_one_does_not():
    Deadline.after(60).check()
    with pytest.raises(DeadlineExceeded):
        Deadline.after(0).check()
    assert Deadline.never().remaining() == float("inf")


def test_a_tiny_memory_cap_stops_every_deadline_inside_its_block_only():
    with memory_cap(1) as guard:  # this process holds far more than 1 MiB
        for deadline in (Deadline.never(), Deadline.after(60)):
            with pytest.raises(MemoryCapExceeded, match="memory cap of 1 MiB reached"):
                deadline.check()
            assert deadline.expired() and deadline.remaining() == 0.0
    assert guard is not None and guard.reached and guard.peak_mib > 1
    Deadline.never().check()  # the cap ends with its block
    assert not Deadline.never().expired()


def test_a_generous_or_absent_cap_never_fires():
    with memory_cap(10**7) as guard:
        for _ in range(1000):
            Deadline.never().check()
    assert guard is not None and not guard.reached
    with memory_cap(0) as none:
        Deadline.never().check()
    assert none is None


def test_a_memory_cap_is_a_deadline_so_planners_end_as_on_a_timeout():
    assert issubclass(MemoryCapExceeded, DeadlineExceeded)
