"""Minimum-constraint walks on the region graph (shared by ``fmrs`` and ``ip``).

A walk's *constraints* are the other discs' start and goal poses whose 2r-discs it enters
(its interference set restricted to ``counted``).  Finding the walk with the fewest is
NP-hard in general (the cost of a set union is not additive), so :func:`min_constraint_walk`
runs a label-setting Dijkstra over faces in which each face keeps the one interference set
it was first settled with: the cost of entering a face is the number of *new* counted poses
in its label.  Ties go to fewer faces.  The result is a good walk, not always the best one.

:func:`candidate_walks` enumerates several walks with different interference sets for the
IP planner: the minimum-constraint walk first, then, breadth-first, walks that forbid one
more of the poses the earlier walks touched (like Yen's ranking of paths, over poses).
"""

from __future__ import annotations

import heapq
from typing import TYPE_CHECKING

from rearrange.bits import bits

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph

__all__ = ["candidate_walks", "min_constraint_walk"]


def min_constraint_walk(
    graph: RegionGraph,
    src: int,
    dst: int,
    counted: int,
    forbidden: int = 0,
    deadline: Deadline | None = None,
) -> tuple[tuple[int, ...], int] | None:
    """A walk from pose ``src`` to pose ``dst`` entering few poses of ``counted``.

    Faces covered by a pose in ``forbidden`` are never entered.  Returns ``(walk, touched)``
    with ``touched`` the OR of the labels along the walk, or ``None`` when no walk avoids
    ``forbidden``.
    """
    labels, neighbors = graph.labels, graph.neighbors
    sources = _end_faces(graph, src, counted | forbidden)
    targets = set(_end_faces(graph, dst, counted | forbidden))
    n_faces = len(labels)
    scale = n_faces + 1  # key = cost * scale + hops: fewer constraints, then fewer faces
    unseen = 1 << 62
    best = [unseen] * n_faces
    sets = [0] * n_faces
    parent = [-1] * n_faces
    done = bytearray(n_faces)
    heap = []
    for fs in sources:
        if labels[fs] & forbidden:
            continue
        start_set = labels[fs] & counted
        key = start_set.bit_count() * scale
        if key < best[fs]:
            best[fs] = key
            sets[fs] = start_set
            parent[fs] = -1
            heap.append((key, fs))
    heapq.heapify(heap)
    pop, push = heapq.heappop, heapq.heappush
    pops = 0
    while heap:
        key, f = pop(heap)
        if done[f]:
            continue
        done[f] = 1
        pops += 1
        if deadline is not None and not pops % 256:
            deadline.check()
        if f in targets:
            walk = []
            touched = 0
            while f >= 0:
                walk.append(f)
                touched |= labels[f]
                f = parent[f]
            walk.reverse()
            return tuple(walk), touched
        here = sets[f]
        hops = key % scale + 1
        for g in neighbors[f]:
            if done[g]:
                continue
            lab = labels[g]
            if lab & forbidden:
                continue
            s = here | (lab & counted)
            k = s.bit_count() * scale + hops
            if k < best[g]:
                best[g] = k
                sets[g] = s
                parent[g] = f
                push(heap, (k, g))
    return None


def _end_faces(graph: RegionGraph, p: int, relevant: int) -> list[int]:
    """The faces a walk may start (or end) in at pose ``p``: its own face, and where a short
    exact step away from the relevant discs that merely touch ``p`` leads (touching is
    allowed, but the region graph's inflated circles put ``p`` inside theirs)."""
    f = graph.pose_face[p]
    if f < 0:
        return []
    touching = graph.labels[f] & relevant & getattr(graph, "touch", [0] * (p + 1))[p]
    if not touching:
        return [f]
    return [f, *graph.escape_faces(p, touching)]


def candidate_walks(
    graph: RegionGraph,
    src: int,
    dst: int,
    counted: int,
    limit: int,
    deadline: Deadline | None = None,
    forbidden: int = 0,
) -> list[tuple[tuple[int, ...], int]]:
    """Up to ``limit`` walks from ``src`` to ``dst`` with pairwise different constraint sets.

    Breadth-first over forbidden sets: start with none; for every walk found, each counted
    pose it touches spawns the forbidden set extended by that pose.  Constraint sets that
    contain an earlier one are dropped (they can only be worse for the IP).  Poses in
    ``forbidden`` are never entered.
    """
    out: list[tuple[tuple[int, ...], int]] = []
    seen_forbidden = {forbidden}
    queue = [forbidden]
    head = 0
    while head < len(queue) and len(out) < limit:
        forbidden = queue[head]
        head += 1
        found = min_constraint_walk(graph, src, dst, counted, forbidden, deadline)
        if found is None:
            continue
        touched = found[1]
        cons = touched & counted
        if not any(c & cons == c for c in (t & counted for _, t in out)):
            out.append(found)
        for p in bits(cons):
            nxt = forbidden | (1 << p)
            if nxt not in seen_forbidden:
                seen_forbidden.add(nxt)
                queue.append(nxt)
    return out


def dependencies(n: int, obj: int, touched: int) -> tuple[set[int], set[int]]:
    """``(before, after)``: discs that must move before / after ``obj`` for this walk."""
    before = {j for j in bits(touched & ((1 << n) - 1)) if j != obj}
    after = {p - n for p in bits(touched >> n << n) if p < 2 * n and p - n != obj}
    return before, after
