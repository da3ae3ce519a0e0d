"""One directed DFS_DP search, stepped one reached state at a time.

The depth-first search over states (masks of events done) from one arrangement along routes
to its targets.  A state reached once is never expanded again: what can follow an
arrangement does not depend on how it was reached (the paper's dynamic-programming argument),
so DFS_DP is complete.  Event ``e`` from pose ``a`` to pose ``b`` is possible in a state when
its object's earlier events are done (with pruning: every event forced before it) and a
walk from ``a`` to ``b`` avoids the occupied poses (``occupied & ~bit(a)``; the occupied mask
is kept along the DFS).  With pruning, each state carries the propagator's
:class:`~rearrange.search.dfs_dp.propagator.NodeData` and a dead state is not expanded.

The driver runs several such searches side by side (the dive, both directions, the bounded
searches of the layers), so a search is an object with explicit state rather than one call:
:meth:`DirectedSearch.step` runs until the next newly reached state and returns it (before
that state is checked or expanded, which the next step does), or ``None`` once the search
ended with :attr:`DirectedSearch.outcome`.  Interleaving the steps keeps every search's
order of graph queries, so the shared caches and hence the plans are the same as one run.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from rearrange.deadline import Deadline
from rearrange.problem import Move
from rearrange.search.dfs_dp.caches import PathCache
from rearrange.search.dfs_dp.events import build_events
from rearrange.search.dfs_dp.ordering import order_by_walks, root_order
from rearrange.search.dfs_dp.propagator import (
    DeadState,
    NodeData,
    PropagationTimeout,
    Propagator,
    RootAnalysis,
)
from rearrange.search.dfs_dp.result import SearchResult

__all__ = ["MAX_ROOTS", "DirectedSearch"]

MAX_ROOTS = 8  # root analyses kept per MonotoneSearch


# A stack frame is a list [state, occupied mask, node data (pruning) or None, candidate events
# in rule 4's order, index of the next candidate to try]: a plain list, read and written by
# position in the DFS loop (a slots dataclass costs a few per cent on small searches).


class DirectedSearch:
    """The DFS from ``cur`` along ``routes`` to ``targets``; see the module docstring.

    ``paths`` and ``overlap`` are the owner's caches and overlap masks, ``roots`` its shared
    :class:`RootAnalysis` per route tuple.  ``prune``: apply the propagator (rules 1-4).
    ``blockers``: use the blocking-set cache (default: ``prune``).  ``max_depth``: states with
    that many events done are not expanded (a search that left one unexpanded ends with status
    ``"depth"``, not ``"exhausted"``).  ``alive`` collects every reached state not proved dead,
    mapped to its number of events done.  ``dead``: a sound test, applied to every reached
    state before it is expanded (rule 7).  ``result`` is live: its ``nodes`` and reached
    states grow with the steps.
    """

    def __init__(
        self,
        paths: PathCache,
        overlap: list[int],
        roots: dict[tuple[tuple[int, ...], ...], RootAnalysis],
        cur: tuple[int, ...],
        targets: Sequence[int],
        routes: Mapping[int, Sequence[int]],
        deadline: Deadline,
        *,
        prune: bool,
        waiting_first: bool = False,
        blockers: bool | None = None,
        max_depth: int | None = None,
        alive: dict[int, int] | None = None,
        dead: Callable[[int], bool] | None = None,
    ) -> None:
        self.paths = paths
        self.overlap = overlap
        self.roots = roots
        self.deadline = deadline
        self.prune = prune
        self.waiting_first = waiting_first
        self.use_blockers = prune if blockers is None else blockers
        self.max_depth = max_depth
        self.alive = alive
        self.dead = dead
        self.events = ev = build_events(cur, targets, routes)
        self.result = SearchResult(
            status="exhausted",
            moves=None,
            nodes=0,
            current=cur,
            routes=ev.routes,
            event_obj=tuple(ev.obj),
            event_rank=tuple(ev.rank),
            root=ev.root,
        )
        self.parents: dict[int, tuple[int, Move] | None] = {ev.root: None}
        self.result.parents = self.parents
        self._counters0 = (paths.queries, paths.path_hits, paths.block_hits, time.perf_counter())
        #: the final result once the search has ended (``None`` while it runs)
        self.outcome: SearchResult | None = None
        # explicit DFS state: the root is analysed at the first step
        self.started = False
        self.prop: Propagator | None = None
        self.order: list[int] = []
        self.rank: dict[int, int] = {}
        self.own: list[int] = []
        self.stack: list[list[Any]] = []
        self.cut = False  # a state was left unexpanded at max_depth
        # the state the last step returned, expanded at the next: (child, event, parent data,
        # occupied in child)
        self.pending: tuple[int, int, NodeData | None, int] | None = None
        if ev.root == ev.full:
            self.result.moves = []
            self.outcome = self.finish("solved")

    def finish(
        self, status: str, reason: str = "", nodes: int | None = None, direction: str = "forward"
    ) -> SearchResult:
        """Close :attr:`result` with ``status`` (``nodes`` overrides the count), its stats."""
        result, paths = self.result, self.paths
        q0, h0, b0, t0 = self._counters0
        result.status = status
        result.reason = reason
        if nodes is not None:
            result.nodes = nodes
        result.stats = {
            "queries": paths.queries - q0,
            "path_cache_hits": paths.path_hits - h0,
            "blocker_cache_hits": paths.block_hits - b0,
            "reached": len(self.parents),
            "events": self.events.n_events - self.events.root.bit_count(),
            "seconds": time.perf_counter() - t0,
            "direction": direction,
        }
        return result

    def _end(self, status: str, reason: str = "") -> None:
        self.outcome = self.finish(status, reason)

    # ------------------------------------------------------------------ the root
    def _start(self) -> bool:
        """Analyse the root (pruning: rules 1-4, shared per route tuple) and push it."""
        ev = self.events
        root, n_events = ev.root, ev.n_events
        order = [e for e in range(n_events) if not (root >> e) & 1]
        node_data: NodeData | None = None
        if self.prune:
            prop = self.prop = Propagator(self.paths, self.overlap, ev, self.deadline)
            # the root analysis depends on the routes alone: the searches of rule 7 and the
            # backward search of rule 5 share it (a few entries kept, oldest dropped first)
            roots = self.roots
            cached = roots.get(ev.routes)
            if cached is None:
                try:
                    node_data = prop.root(root)
                except DeadState as err:
                    cached = RootAnalysis(str(err), None, 0, [], [])
                except PropagationTimeout:
                    self._end("timeout")
                    return False
                else:
                    order = root_order(order, ev, prop.root_touched, node_data)
                    cached = RootAnalysis(
                        "", node_data, prop.last_ok, list(prop.root_touched), order
                    )
                roots[ev.routes] = cached
                while len(roots) > MAX_ROOTS:
                    del roots[next(iter(roots))]
            node_data, prop.last_ok = cached.data, cached.last_ok
            if node_data is None:
                self._end("exhausted", cached.reason)
                return False
            prop.root_touched = list(cached.touched)
            order = list(cached.order)
        self.order = order
        self.rank = {e: i for i, e in enumerate(order)}
        own = [0] * n_events  # events of the same object as e
        for ids in ev.ids:
            m = 0
            for x in ids:
                m |= 1 << x
            for x in ids:
                own[x] = m
        self.own = own
        occ0 = 0
        for p in self.result.current:
            occ0 |= 1 << p
        root_pred = node_data.pred if node_data is not None else ev.pred
        self.stack = [[root, occ0, node_data, self._candidates(root, root_pred, node_data), 0]]
        self.result.nodes = 1
        if self.alive is not None:
            self.alive[0] = 0
        return True

    def _candidates(self, state: int, pr: list[int], data: NodeData | None) -> list[int]:
        """The events possible in ``state`` (predecessors ``pr`` done), in rule 4's order."""
        cands = [e for e in self.order if not (state >> e) & 1 and not pr[e] & ~state]
        if data is None or len(cands) <= 1 or not self.prune:
            return cands
        ev = self.events
        undone = ev.full & ~state
        order_by_walks(cands, undone, data, ev.src, ev.dst, self.own, self.rank, self.waiting_first)
        return cands

    # ------------------------------------------------------------------ the DFS
    def _expand(self, child: int, e: int, data: NodeData | None, occ: int) -> bool:
        """Check and push the reached ``child``; ``False`` when the search timed out."""
        if self.dead is not None and self.dead(child):
            return True
        child_data = None
        if self.prop is not None:
            try:
                child_data = self.prop.advance(child, e, data)  # type: ignore[arg-type]
            except DeadState:
                return True
            except PropagationTimeout:
                self._end("timeout")
                return False
        if self.max_depth is not None:
            done = child & ~self.events.root
            depth = done.bit_count()
            if self.alive is not None:
                self.alive[done] = depth
            if depth >= self.max_depth:
                self.cut = True
                return True
        self.result.nodes += 1
        child_pred = child_data.pred if child_data is not None else self.events.pred
        cands = self._candidates(child, child_pred, child_data)
        self.stack.append([child, occ, child_data, cands, 0])
        return True

    def step(self) -> int | None:
        """Run to the next newly reached state and return it; ``None`` once ended."""
        if self.outcome is not None:
            return None
        if not self.started:
            self.started = True
            if not self._start():
                return None
        if self.pending is not None:
            pending, self.pending = self.pending, None
            if not self._expand(*pending):
                return None
        ev = self.events
        src, dst, ev_obj, full = ev.src, ev.dst, ev.obj, ev.full
        parents, stack = self.parents, self.stack
        clear, use_blockers = self.paths.clear, self.use_blockers
        at = self.deadline.at
        while stack:
            if time.perf_counter() >= at:
                self._end("timeout")
                return None
            frame = stack[-1]
            state, occ, data, cands, i = frame
            if i >= len(cands):
                stack.pop()
                continue
            frame[4] = i + 1
            e = cands[i]
            child = state | (1 << e)
            if child in parents:
                continue
            a, b = src[e], dst[e]
            occ_wo = occ & ~(1 << a)
            hit = clear(a, b, occ_wo, use_blockers, obj=ev_obj[e])
            if hit is None:
                continue
            parents[child] = (state, Move(ev_obj[e], a, b, hit.walk))
            if child == full:
                self.result.moves = self.result.moves_to(full)
                self._end("solved")
                return None
            self.pending = (child, e, data, occ_wo | (1 << b))
            return child
        if self.cut:
            self._end("depth", f"every state with {self.max_depth} moves done reached")
        else:
            self._end("exhausted", "search space exhausted")
        return None
