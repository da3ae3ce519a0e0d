"""The pruning rules 1-4 of DFS_DP, kept to a fixed point along the search, incrementally.

Discs hold a pose during an *interval* between two of their events (the first interval starts
before any move, the last never ends).  Two discs whose poses overlap (each pose's centre face
is covered by the other's 2r-disc, so the graph refuses to enter one while the other is held)
can never hold them at the same time, so their intervals are disjoint in every plan.

1. *Forced precedence.*  If one of the two overlapping intervals is a first one or the other a
   last one, only one order is possible: e.g. goal of ``i`` overlapping start of ``j`` forces
   ``j`` to move before ``i``.  Precedences are kept transitively closed (bit masks); a cycle
   proves that no plan exists.  Only events whose predecessors are done are tried: every other
   move would fail its query anyway, so nothing is lost.
2. *Pairwise path tests to a fixed point.*  When event ``e`` happens, every disc ``j`` whose
   interval at that time is fixed by the precedences certainly stands on that interval's pose:
   call these poses ``C_e``.  If ``e``'s query fails with ``C_e`` plus the pose of ``j``'s
   earliest (latest) still-possible interval, ``e`` cannot happen during it, which forces an
   order between ``e`` and the event ending (starting) that interval.  A failure with a subset
   of the real obstacles is a failure with all of them, so the forced order holds in every
   plan; if ``e`` fails with ``C_e`` alone no plan exists.  Only poses on the walk found for
   ``C_e`` are tested (a pose off that walk cannot make it fail).  The tests repeat until no
   precedence is added.  Interior intervals (two routed discs at buffers) give disjunctions
   and are left to the search.
3. *Dead states.*  Every event still to come must succeed with at least its ``C_e`` (which
   along the search also holds the final poses of the discs that are done and the poses of
   discs whose next event is forced after ``e``).  If one fails, nothing that happens later
   can make it succeed (those poses stay occupied), so the state is dead and not expanded.
   Rules 1-3 are not only applied at the root: a child inherits its parent's precedences and
   certain poses, adds what its move makes certain, and re-runs rule 2 to a fixed point for
   the events whose walks the new poses fall on (:class:`Propagator`).  Everything derived
   in a state holds in all its descendants, so the propagation is incremental and sound.
   3b. The very last move of a plan brings some disc to its final pose with every other disc
   on its own: the discs whose last move fails that way can never be last, and a state in
   which every disc left is such a disc is dead.
4. *Move order* (:mod:`~rearrange.search.dfs_dp.ordering`) reads the walks that rule 2 keeps
   in the node data (``tmask``) and the precedences.

Routes are handled by the same interval reasoning, so all rules stay valid with routed discs.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP; these rules prune its search, keeping it complete
over the region graph).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

from rearrange.bits import bits
from rearrange.deadline import Deadline
from rearrange.search.dfs_dp.caches import PathCache
from rearrange.search.dfs_dp.events import Events

__all__ = ["DeadState", "NodeData", "PropagationTimeout", "Propagator", "RootAnalysis"]


class DeadState(Exception):
    """A rule proved that no plan exists from the current state (the message says which)."""


class PropagationTimeout(Exception):
    """The deadline passed during the propagation."""


class NodeData(NamedTuple):
    """What the propagation knows in one search node; lists indexed by event."""

    pred: list[int]  #: events forced before (transitively closed mask)
    succ: list[int]  #: events forced after (transitively closed mask)
    cert: list[int]  #: poses certainly held by other discs when the event happens
    tmask: list[int]  #: poses touched by the walks that last proved the event and its tests


@dataclass(frozen=True)
class RootAnalysis:
    """Rules 1-4 at the root of a search; it depends on the routes alone, so it is shared."""

    reason: str  #: why no plan exists ("" when the root is alive)
    data: NodeData | None  #: the root's node data (``None`` when it is dead)
    last_ok: int  #: final events that can be the very last move (rule 3b)
    touched: list[int]  #: per event, the ``touched`` mask of its first walk (rule 4)
    order: list[int]  #: the root move order (rule 4)


class Propagator:
    """Rules 1-3 kept to a fixed point along the DFS, incrementally.

    Per search node it keeps a :class:`NodeData`: ``pred``/``succ`` (bit masks of the events
    forced before / after, transitively closed), ``cert`` (poses certainly held by other discs
    when the event happens: discs at their final pose, discs whose interval at that time the
    precedences fix) and ``tmask`` (union of the ``touched`` masks of the walks that last
    proved the event's query and its pairwise tests; while no new certain pose falls on it,
    nothing about the event can have changed).  A child copies the lists, applies its move and
    re-runs rule 2 only for the events whose ``cert`` gained a pose on their ``tmask``.  Any
    contradiction (a cycle, a failed query) raises :class:`DeadState`.
    """

    def __init__(
        self, paths: PathCache, overlap: list[int], events: Events, deadline: Deadline
    ) -> None:
        self.paths = paths
        self.overlap = overlap
        self.route_of = events.routes
        self.event_ids = events.ids
        self.src = events.src
        self.dst = events.dst
        self.pred0 = events.pred
        self.n_events = events.n_events
        self.at = deadline.at
        self.obj_mask = [sum(1 << e for e in ids) for ids in events.ids]
        self.n_ev = [len(ids) for ids in events.ids]
        self.ev_obj = events.obj
        self.ev_rank = events.rank
        # holders[p]: (object, interval) pairs whose pose is p
        self.holders: dict[int, list[tuple[int, int]]] = {}
        for o, r in enumerate(self.route_of):
            for k, p in enumerate(r):
                self.holders.setdefault(p, []).append((o, k))
        self.held_mask = 0
        for p in self.holders:
            self.held_mask |= 1 << p
        #: discs of different sizes: the exact test whether disc i on pose p and disc j on
        #: pose q overlap (the masks are a superset then); ``None``: the masks are exact
        self.discs_overlap = getattr(paths.graph, "discs_overlap", None)
        self.root_touched: list[int] = [0] * self.n_events
        self.last_ok = 0  # final events that can be the very last move (rule 3b)
        # working references of the node being processed
        self.state = 0
        self.pred: list[int] = []
        self.succ: list[int] = []
        self.cert: list[int] = []
        self.tmask: list[int] = []
        self.queue: list[int] = []
        self.inq = 0

    # ------------------------------------------------------------------ helpers
    def add(self, x: int, y: int) -> None:
        """Event ``x`` must happen before event ``y`` (closed transitively, certs updated)."""
        state, pred, succ = self.state, self.pred, self.succ
        if (state >> x) & 1:
            return
        if (state >> y) & 1:
            raise DeadState(f"move {x} would have to precede move {y}, which is done")
        if (pred[y] >> x) & 1:
            return
        if x == y or (pred[x] >> y) & 1:
            raise DeadState(f"precedence cycle through moves {x} and {y}")
        before = pred[x] | (1 << x)
        after = succ[y] | (1 << y)
        ev_obj = self.ev_obj
        # _update_cert inlined (the hot loop of the propagation), same order of updates
        obj_mask, n_ev, route_of = self.obj_mask, self.n_ev, self.route_of
        cert, tmask = self.cert, self.tmask
        for z in bits(after):
            new = before & ~pred[z]
            if new:
                pz = pred[z] | new
                pred[z] = pz
                if (state >> z) & 1:
                    continue
                oz, sz = ev_obj[z], succ[z]
                seen = 1 << oz  # a disc's own events are not obstacles to it
                for u in bits(new & ~state):
                    j = ev_obj[u]
                    if not (seen >> j) & 1:
                        seen |= 1 << j
                        mask = obj_mask[j]
                        lo = (state & mask).bit_count()
                        lp = (pz & mask).bit_count()
                        if lp > lo:
                            lo = lp
                        hi = n_ev[j] - (sz & mask).bit_count()
                        if lo >= hi and (lo > hi or not cert[z] >> route_of[j][lo] & 1):
                            self._set_cert(z, j, lo, hi, cert, tmask)
        for z in bits(before & ~state):
            new = after & ~succ[z]
            if new:
                sz = succ[z] | new
                succ[z] = sz
                oz, pz = ev_obj[z], pred[z]
                seen = 1 << oz
                for v in bits(new):
                    j = ev_obj[v]
                    if not (seen >> j) & 1:
                        seen |= 1 << j
                        mask = obj_mask[j]
                        lo = (state & mask).bit_count()
                        lp = (pz & mask).bit_count()
                        if lp > lo:
                            lo = lp
                        hi = n_ev[j] - (sz & mask).bit_count()
                        if lo >= hi and (lo > hi or not cert[z] >> route_of[j][lo] & 1):
                            self._set_cert(z, j, lo, hi, cert, tmask)

    def _set_cert(
        self, z: int, j: int, lo: int, hi: int, cert: list[int], tmask: list[int]
    ) -> None:
        """Interval ``lo`` of ``j`` is fixed when ``z`` happens (``lo > hi``: none is left)."""
        if lo > hi:
            raise DeadState(f"object {j} has no interval left for move {z}")
        bit = 1 << self.route_of[j][lo]
        if not cert[z] & bit:
            cert[z] |= bit
            if tmask[z] & bit and not (self.inq >> z) & 1:
                self.inq |= 1 << z
                self.queue.append(z)

    def _precede_interval(self, o: int, k: int, j: int, m: int) -> None:
        """Interval ``k`` of object ``o`` must end before interval ``m`` of ``j`` begins."""
        ids_o, ids_j = self.event_ids[o], self.event_ids[j]
        if k >= len(ids_o) or m == 0:
            raise DeadState(
                f"objects {o} and {j} would have to hold overlapping poses "
                f"{self.route_of[o][k]} and {self.route_of[j][m]} at once"
            )
        self.add(ids_o[k], ids_j[m - 1])

    def _overlaps(self) -> None:
        """Rule 1: forced orders of overlapping intervals."""
        overlap = self.overlap
        route_of = self.route_of
        exact = self.discs_overlap
        for o, r in enumerate(route_of):
            last_o = len(r) - 1
            for k, p in enumerate(r):
                for q in bits(overlap[p] & self.held_mask):
                    for j, m in self.holders[q]:
                        if j <= o:
                            continue
                        if exact is not None and not exact(o, p, j, q):
                            continue
                        last_j = len(route_of[j]) - 1
                        a_first = k == 0 or m == last_j  # o's interval goes first
                        b_first = m == 0 or k == last_o  # j's interval goes first
                        if a_first and b_first:
                            raise DeadState(
                                f"objects {o} and {j} would have to hold overlapping poses "
                                f"{p} and {q} at once"
                            )
                        if a_first:
                            self._precede_interval(o, k, j, m)
                        elif b_first:
                            self._precede_interval(j, m, o, k)

    def _process(self, e: int) -> None:
        """Rule 3 (the event's query with the certain poses) and rule 2 for event ``e``."""
        paths = self.paths
        o, a, b = self.ev_obj[e], self.src[e], self.dst[e]
        base = self.cert[e]
        if (base >> a) & 1:
            raise DeadState(
                f"pose {a} is certainly taken by another disc when object {o} leaves it"
            )
        hit = paths.clear(a, b, base, obj=o)
        if hit is None:
            raise DeadState(
                f"object {o} cannot move from pose {a} to pose {b} even with only the discs "
                "certain at that time in place"
            )
        touched = hit.touched
        tmask = touched
        holders, obj_mask, n_ev = self.holders, self.obj_mask, self.n_ev
        state = self.state
        pe, se = self.pred[e], self.succ[e]
        rest = touched & self.held_mask
        while rest:
            low = rest & -rest
            rest ^= low
            p = low.bit_length() - 1
            for j, m in holders[p]:
                if j == o:
                    continue
                mask = obj_mask[j]
                lo = (state & mask).bit_count()
                x = (pe & mask).bit_count()
                if x > lo:
                    lo = x
                hi = n_ev[j] - (se & mask).bit_count()
                if lo >= hi or (m != lo and m != hi):
                    continue
                if p == a:
                    failed = True
                else:
                    test = paths.clear_pair(a, b, base | (1 << p), p, o)
                    if test is None:
                        failed = True
                    else:
                        failed = False
                        tmask |= test.touched
                if not failed:
                    continue
                if m == lo:
                    self.add(self.event_ids[j][lo], e)  # j leaves pose p before e
                else:
                    self.add(e, self.event_ids[j][hi - 1])  # e before j enters pose p
                base = self.cert[e]
                pe, se = self.pred[e], self.succ[e]
        self.tmask[e] = tmask
        if self.root_touched[e] == 0:
            self.root_touched[e] = touched

    def _run_queue(self) -> None:
        queue = self.queue
        while queue:
            if time.perf_counter() >= self.at:
                raise PropagationTimeout
            e = queue.pop()
            self.inq &= ~(1 << e)
            if not (self.state >> e) & 1:
                self._process(e)

    # ------------------------------------------------------------------ entry points
    def root(self, state: int) -> NodeData:
        """Rules 1 and 2 at the root; the node data of the root."""
        n_events = self.n_events
        self.state = state
        self.pred = list(self.pred0)
        self.succ = [0] * n_events
        for e in range(n_events):
            for x in bits(self.pred[e]):
                self.succ[x] |= 1 << e
        self.cert = [0] * n_events
        self.tmask = [0] * n_events
        self.queue, self.inq = [], 0
        self._overlaps()
        route_of, obj_mask, n_ev, ev_obj = self.route_of, self.obj_mask, self.n_ev, self.ev_obj
        for e in range(n_events):
            if (state >> e) & 1:
                continue
            pe, se, o = self.pred[e], self.succ[e], ev_obj[e]
            mask = 0
            for j, r in enumerate(route_of):
                if j == o:
                    continue
                m = obj_mask[j]
                lo = max((state & m).bit_count(), (pe & m).bit_count())
                hi = n_ev[j] - (se & m).bit_count()
                if lo > hi:
                    raise DeadState(f"object {j} has no interval left for move {e}")
                if lo == hi:
                    mask |= 1 << r[lo]
            self.cert[e] = mask
        remaining = [e for e in range(n_events) if not (state >> e) & 1]
        self.queue = list(reversed(remaining))
        self.inq = sum(1 << e for e in remaining)
        self._run_queue()
        # rule 3b: the last move of all happens with every other disc on its final pose
        finals = 0
        for r in route_of:
            finals |= 1 << r[-1]
        self.last_ok = 0
        for ids in self.event_ids:
            if not ids:
                continue
            e = ids[-1]
            a, b = self.src[e], self.dst[e]
            if (finals >> a) & 1 and a != b:
                continue  # another disc ends where this one must leave from
            occ = finals & ~(1 << b) & ~(1 << a)
            if self.paths.clear(a, b, occ, obj=self.ev_obj[e]) is not None:
                self.last_ok |= 1 << e
        if not self.last_ok & ~state:
            raise DeadState("no disc can make the last move with all the others in place")
        return NodeData(self.pred, self.succ, self.cert, self.tmask)

    def advance(self, child: int, e: int, data: NodeData) -> NodeData:
        """The node data of ``child`` = parent + event ``e``; raises :class:`DeadState`."""
        self.state = child
        self.pred = list(data.pred)
        self.succ = list(data.succ)
        self.cert = cert = list(data.cert)
        self.tmask = tmask = list(data.tmask)
        self.queue, self.inq = [], 0
        j = self.ev_obj[e]
        k = self.ev_rank[e]
        bit = 1 << self.route_of[j][k]
        final = k == self.n_ev[j]
        mask_j = self.obj_mask[j]
        queue = self.queue
        remaining = ((1 << self.n_events) - 1) & ~child & ~mask_j
        for z in bits(remaining):
            if cert[z] & bit:
                continue
            if not final and self.n_ev[j] - (self.succ[z] & mask_j).bit_count() != k:
                continue
            cert[z] |= bit
            if tmask[z] & bit:
                queue.append(z)
                self.inq |= 1 << z
        self._run_queue()
        if not self.last_ok & ~child:
            raise DeadState("no disc left that can make the last move")
        return NodeData(self.pred, self.succ, cert, tmask)
