"""Candidate buffers: free-space points overlapping the fewest start, goal and buffer discs.

As in the authors' code: :data:`BUFFER_TRIES` uniform points of the free space are drawn
while allowing 0 overlaps, then 1, and so on, and the first point within the allowance is
taken.  The overlap counts come from :class:`~rearrange.generation.neighbours.OverlapCounter`
(exact, so the sample is the brute-force one), and the candidates of a level are counted in
chunks up to the first one within the allowance.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from rearrange.generation.errors import MAX_BUFFERS, GenerationError
from rearrange.generation.neighbours import OverlapCounter
from rearrange.instance import Instance

#: Candidate draws per allowed-overlap level when sampling buffers (the authors' value).
BUFFER_TRIES = 500
#: Most buffers per disc that fits in the free space: beyond the room, every level of
#: allowance fails 500 times over and the cost explodes (one disc, 1000 buffers: hours).
BUFFERS_PER_ROOM = 10

_BATCH = 256
_CHUNK = 32  # candidates counted at a time, up to the first within the allowance


def uniform_in(
    region: shapely.Geometry, count: int, rng: np.random.Generator, max_batches: int = 1000
) -> np.ndarray:
    """``count`` points uniform in ``region`` (rejection from its bounding box)."""
    x0, y0, x1, y1 = region.bounds
    shapely.prepare(region)
    out: list[np.ndarray] = []
    have = 0
    batch = max(count, _BATCH)
    for _ in range(max_batches):
        cand = rng.uniform((x0, y0), (x1, y1), size=(batch, 2))
        keep = cand[shapely.contains_xy(region, cand[:, 0], cand[:, 1])]
        out.append(keep)
        have += len(keep)
        if have >= count:
            return np.concatenate(out)[:count]
    raise GenerationError("the free space is too thin to sample points in it")


def sample_buffers(
    instance: Instance,
    count: int,
    rng: np.random.Generator,
    extra_avoid: np.ndarray | None = None,
) -> np.ndarray:
    """``count`` candidate buffer centres overlapping the fewest start, goal and buffer discs.

    For each buffer, :data:`BUFFER_TRIES` uniform points of the free space are drawn while
    allowing 0 overlaps, then 1, and so on (an overlap: a centre closer than ``2r`` to a start,
    goal, instance buffer, earlier sampled buffer or a row of ``extra_avoid``); the first
    point within the allowance is taken.  This always ends: at ``len(avoid)`` overlaps any
    point qualifies.  With discs of different sizes a buffer is sized for the smallest disc:
    it lies where that disc fits, and overlaps a pose closer than ``r_min`` plus the radius of
    the disc standing there (starts and goals: their owner's; other buffers: ``r_min``).

    Returns
    -------
    numpy.ndarray
        Shape ``(count, 2)``.

    Raises
    ------
    GenerationError
        When the free space is empty (the discs do not fit), or ``count`` is negative, above
        :data:`~rearrange.generation.errors.MAX_BUFFERS` or above :data:`BUFFERS_PER_ROOM`
        times the number of discs that fit in the free space.
    """
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 0:
        raise GenerationError(f"the number of buffers must be an integer >= 0, got {count!r}")
    if count > MAX_BUFFERS:
        raise GenerationError(f"at most {MAX_BUFFERS} buffers can be sampled, got {count}")
    free = instance.free_space
    if free.is_empty or free.area <= 0:
        raise GenerationError("the free space is empty: no buffer can be placed")
    small = instance.radius if instance.radius is not None else min(instance.radii)
    room = free.area / (math.pi * small**2)
    if count > BUFFERS_PER_ROOM * max(room, 1.0):
        raise GenerationError(
            f"{count} buffers are too many: about {room:.3g} discs of radius {small:.6g} fit "
            f"in the free space, and at most {BUFFERS_PER_ROOM} buffers per disc that fits "
            "can be sampled"
        )
    avoid = [instance.poses()]
    if extra_avoid is not None:
        avoid.append(np.asarray(extra_avoid, dtype=float).reshape(-1, 2))
    pts = np.concatenate(avoid)
    if instance.radius is not None:
        own = (2.0 * instance.radius) ** 2
        min_d2 = np.full(len(pts), own)
    else:
        own = (2.0 * small) ** 2
        owners = np.concatenate([instance.radii, instance.radii])
        owners = np.concatenate([owners, np.full(len(pts) - len(owners), small)])
        min_d2 = (small + owners) ** 2
    counter = OverlapCounter(pts, min_d2)
    out = np.empty((count, 2))
    for b in range(count):
        allowed = 0
        while True:
            cand = uniform_in(free, BUFFER_TRIES, rng)
            pick = _first_within(counter, cand, allowed)
            if pick is not None:
                out[b] = cand[pick]
                break
            allowed += 1
        counter.add(out[b], own)
    return out


def _first_within(counter: OverlapCounter, cand: np.ndarray, allowed: int) -> int | None:
    """Index of the first candidate overlapping at most ``allowed`` poses, or None."""
    for start in range(0, len(cand), _CHUNK):
        ok = np.flatnonzero(counter.counts(cand[start : start + _CHUNK]) <= allowed)
        if len(ok):
            return start + int(ok[0])
    return None
