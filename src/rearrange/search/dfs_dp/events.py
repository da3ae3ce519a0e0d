"""Events of one directed DFS_DP search and their static precedences.

Each object ``o`` has the route ``R_o = (current[o], *routes[o], goals[o])`` (repeated poses
collapsed) and so ``K_o = len(R_o) - 1`` *events* (moves).  Object ``o``'s last event has id
``o``; intermediate events get ids ``n, n + 1, ...``, so that a state, the bit mask of events
done, is for the plain monotone problem the set of objects at their goals, as in the paper.
An object's events happen in route order: these chains are the *static* precedences every
search starts from (the propagator adds the forced ones).  The overlap masks say which poses
can never be held at the same time; rule 1 of :mod:`~rearrange.search.dfs_dp.propagator`
turns them into forced precedences.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (the state encoding of DFS_DP).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from rearrange.bits import bits

__all__ = ["Events", "PoseGraph", "build_events", "overlap_masks"]


class PoseGraph(Protocol):
    """The part of :class:`~rearrange.geometry.region_graph.RegionGraph` the search uses.

    :class:`~rearrange.radius_graphs.RadiusGraphs` (discs of different sizes) takes the moving
    disc as a fourth argument of ``query`` and gives ``pose_overlaps`` and ``discs_overlap``
    instead of one graph's labels (:func:`overlap_masks`).
    """

    n_poses: int
    labels: Sequence[int]
    pose_face: Sequence[int]

    def query(self, src_pose: int, dst_pose: int, occupied: int) -> Any: ...


@dataclass(slots=True)
class Events:
    """The events of a search from an arrangement along routes to its targets.

    Lists are indexed by event id (``obj``, ``rank``, ``src``, ``dst``, ``pred``) or by object
    (``routes``, ``ids``); none of them is changed after :func:`build_events` (not frozen only
    because a frozen dataclass is slower to build, once per search).
    """

    routes: tuple[tuple[int, ...], ...]  #: ``routes[o]``: the poses ``o`` visits, in order
    ids: tuple[tuple[int, ...], ...]  #: ``ids[o][k - 1]``: id of ``o``'s ``k``-th event
    obj: list[int]  #: ``obj[e]``: the object moving in event ``e``
    rank: list[int]  #: ``rank[e] = k``: ``e`` is its object's ``k``-th event
    src: list[int]  #: ``src[e]``: the pose event ``e`` leaves
    dst: list[int]  #: ``dst[e]``: the pose event ``e`` enters
    pred: list[int]  #: ``pred[e]``: mask of the same object's earlier events
    root: int  #: the start state: the objects with no event at all
    full: int  #: the state with every event done

    @property
    def n_events(self) -> int:
        return len(self.src)


def build_events(
    cur: Sequence[int], targets: Sequence[int], routes: Mapping[int, Sequence[int]]
) -> Events:
    """The events of the search from ``cur`` along ``routes`` to ``targets``."""
    n = len(cur)
    route_of: list[tuple[int, ...]] = []
    event_ids: list[tuple[int, ...]] = []
    ev_obj: list[int] = [0] * n
    ev_rank: list[int] = [0] * n
    extra = n
    for o in range(n):
        r = [cur[o]]
        for p in (*routes.get(o, ()), targets[o]):
            if int(p) != r[-1]:
                r.append(int(p))
        route_of.append(tuple(r))
        ids = []
        for k in range(1, len(r)):
            if k == len(r) - 1:
                ids.append(o)
                ev_obj[o], ev_rank[o] = o, k
            else:
                ids.append(extra)
                ev_obj.append(o)
                ev_rank.append(k)
                extra += 1
        event_ids.append(tuple(ids))
    n_events = extra
    src = [0] * n_events
    dst = [0] * n_events
    for o in range(n):
        for k, e in enumerate(event_ids[o], start=1):
            src[e], dst[e] = route_of[o][k - 1], route_of[o][k]
    root = 0
    for o in range(n):
        if not event_ids[o]:
            root |= 1 << o
    pred = [0] * n_events
    for o in range(n):
        chain = event_ids[o]
        for k in range(1, len(chain)):
            pred[chain[k]] |= pred[chain[k - 1]] | (1 << chain[k - 1])
    return Events(
        routes=tuple(route_of),
        ids=tuple(event_ids),
        obj=ev_obj,
        rank=ev_rank,
        src=src,
        dst=dst,
        pred=pred,
        root=root,
        full=(1 << n_events) - 1,
    )


def overlap_masks(graph: PoseGraph) -> list[int]:
    """``overlap[p]``: the poses whose disc and ``p``'s can never stand at the same time.

    Pose ``q`` covers ``p`` when ``p``'s centre face lies in ``q``'s 2r-disc (the graph then
    refuses to enter one while the other is held); the overlap is the symmetric part, plus
    ``p`` itself.  Discs that merely touch (centres 2r apart) may stand side by side.

    Discs of different sizes (a graph with ``pose_overlaps``): the poses closer than the sum
    of their obstacle radii, a superset of every overlap that rule 1 narrows to certain ones
    with the graph's ``discs_overlap`` (who stands where is known there).
    """
    pose_overlaps = getattr(graph, "pose_overlaps", None)
    if pose_overlaps is not None:
        return list(pose_overlaps())
    n_poses = int(graph.n_poses)
    cover = []
    touch = getattr(graph, "touch", None) or [0] * n_poses
    for p in range(n_poses):
        f = int(graph.pose_face[p])
        cover.append(int(graph.labels[f]) & ~int(touch[p]) if f >= 0 else 1 << p)
    return [
        sum(1 << q for q in bits(cover[p]) if (cover[q] >> p) & 1) | (1 << p)
        for p in range(n_poses)
    ]
