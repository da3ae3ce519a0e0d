"""Minimum-constraint walks from one pose to many at once (one search for every spot).

:func:`~rearrange.search.walks.min_constraint_walk` finds the walk to one pose; a disc that
must leave for *some* parking spot would need one search per spot, and a search that fails
explores every face.  :func:`walks_to_poses` runs the same label-setting Dijkstra once from
the source and reads off the walk to every target pose it settles, so a caller can weigh
each spot's score against the discs standing on the way there.

References
----------
* E. W. Dijkstra, "A note on two problems in connexion with graphs", Numer. Math. 1, 1959
  (one-to-all shortest paths; here with the label-setting interference sets of
  :mod:`rearrange.search.walks`).
"""

from __future__ import annotations

import heapq
from typing import TYPE_CHECKING

from rearrange.search.walks import _end_faces

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph

__all__ = ["walks_to_poses"]


def walks_to_poses(
    graph: RegionGraph,
    src: int,
    targets: list[int],
    counted: int,
    forbidden: int = 0,
    deadline: Deadline | None = None,
) -> dict[int, tuple[tuple[int, ...], int]]:
    """``{target: (walk, touched)}`` for every pose of ``targets`` reachable from ``src``.

    Same costs as :func:`~rearrange.search.walks.min_constraint_walk` (new poses of
    ``counted`` entered, then faces), faces under ``forbidden`` never entered; each walk is
    the one the search settles its target with.
    """
    labels, neighbors = graph.labels, graph.neighbors
    relevant = counted | forbidden
    face_targets: dict[int, list[int]] = {}
    for t in targets:
        for f in _end_faces(graph, t, relevant):
            face_targets.setdefault(f, []).append(t)
    n_faces = len(labels)
    scale = n_faces + 1
    best = [1 << 62] * n_faces
    sets = [0] * n_faces
    parent = [-1] * n_faces
    done = bytearray(n_faces)
    heap = []
    for fs in _end_faces(graph, src, relevant):
        if labels[fs] & forbidden:
            continue
        start_set = labels[fs] & counted
        key = start_set.bit_count() * scale
        if key < best[fs]:
            best[fs], sets[fs] = key, start_set
            heap.append((key, fs))
    heapq.heapify(heap)
    found: dict[int, tuple[tuple[int, ...], int]] = {}
    left = len(set(targets))
    pops = 0
    while heap and left:
        key, f = heapq.heappop(heap)
        if done[f]:
            continue
        done[f] = 1
        pops += 1
        if deadline is not None and not pops % 256:
            deadline.check()
        for t in face_targets.get(f, ()):
            if t in found:
                continue
            walk, touched, g = [], 0, f
            while g >= 0:
                walk.append(g)
                touched |= labels[g]
                g = parent[g]
            walk.reverse()
            found[t] = (tuple(walk), touched)
            left -= 1
        here = sets[f]
        hops = key % scale + 1
        for g in neighbors[f]:
            if done[g] or labels[g] & forbidden:
                continue
            s = here | (labels[g] & counted)
            k = s.bit_count() * scale + hops
            if k < best[g]:
                best[g], sets[g], parent[g] = k, s, f
                heapq.heappush(heap, (k, g))
    return found
