"""Rule 4 of DFS_DP: the order in which a state's possible moves are tried.

Events whose goal pose lies on few other discs' walks (and whose source lies on many) are
tried first: at the root by the walks of rule 2 (:func:`root_order`), in every later state
by the walks its propagation last used (:func:`order_by_walks`), and (``waiting_first``, the
dfs_dp planner) less the number of other discs' events the precedences force after the event
(a move others wait for goes first: a search otherwise spends its time moving free discs
around a chain of discs that wait for each other, until they are boxed in).  Order changes
only which plan is found first, never whether one is found, so the search stays complete.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP tries objects in index order; this order is ours).
"""

from __future__ import annotations

from rearrange.bits import bits
from rearrange.search.dfs_dp.events import Events
from rearrange.search.dfs_dp.propagator import NodeData

__all__ = ["order_by_walks", "root_order"]


def root_order(
    candidates: list[int], events: Events, touched: list[int], data: NodeData
) -> list[int]:
    """The root order of ``candidates``: fewest other walks blocked by the destination, most
    freed by the source (``touched[e]``: the first walk of ``e``), then fewest forced
    predecessors, then id."""
    ev_obj, src, dst = events.obj, events.src, events.dst
    # count[p]: walks through pose p, per object (a disc's own walks do not count)
    count: dict[int, int] = {}
    own: list[dict[int, int]] = [{} for _ in events.routes]
    for f in candidates:
        mine = own[ev_obj[f]]
        for p in bits(touched[f]):
            count[p] = count.get(p, 0) + 1
            mine[p] = mine.get(p, 0) + 1
    score = {}
    for e in candidates:
        a, b = src[e], dst[e]
        mine = own[ev_obj[e]]
        blocks = count.get(b, 0) - mine.get(b, 0)
        frees = count.get(a, 0) - mine.get(a, 0)
        score[e] = (blocks - frees, data.pred[e].bit_count(), e)
    return sorted(candidates, key=score.__getitem__)


def order_by_walks(
    cands: list[int],
    undone: int,
    data: NodeData,
    src: list[int],
    dst: list[int],
    own: list[int],
    rank: dict[int, int],
    waiting_first: bool,
) -> None:
    """Sort ``cands`` in place: fewest remaining walks through the destination, most through
    the source (the ``data.tmask`` of the ``undone`` events; ``own[e]``, the mask of ``e``'s
    object's events, does not count), with ``waiting_first`` most other discs' events forced
    after it; ties by ``rank`` (the root order)."""
    tm = data.tmask
    # remaining walks through each pose, as a bit-sliced counter: bit p of
    # planes[k] is bit k of the number of walks through pose p
    planes: list[int] = []
    for f in bits(undone):
        carry = tm[f]
        for k, pk in enumerate(planes):
            planes[k] = pk ^ carry
            carry &= pk
            if not carry:
                break
        else:
            if carry:
                planes.append(carry)

    def through(p: int) -> int:
        return sum(((pk >> p) & 1) << k for k, pk in enumerate(planes))

    succ = data.succ
    key = {}
    for e in cands:
        b, a = dst[e], src[e]
        score = through(b) - through(a)
        for f in bits(own[e] & undone):  # a disc's own walks do not count
            t = tm[f]
            score -= ((t >> b) & 1) - ((t >> a) & 1)
        if waiting_first:
            score -= (succ[e] & ~own[e]).bit_count()
        key[e] = (score, rank[e])
    cands.sort(key=key.__getitem__)
