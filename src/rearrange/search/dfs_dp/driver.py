"""The DFS_DP driver: the plain dive, both directions, meeting in the middle, the layers.

:class:`MonotoneSearch` owns what every search on one region graph shares (the path and
blocking caches, the overlap masks, the root analyses) and runs the directed searches of
:mod:`~rearrange.search.dfs_dp.directed` side by side:

5. *Both directions.*  Walks on the region graph are undirected, so a plan read backwards is a
   plan of the reversed problem (from the goals to ``current``, routes reversed).  After
   ``n`` forward expansions a backward search starts and the two take turns; whichever
   solves first gives the plan (a backward one is reversed), whichever exhausts its space
   first proves that none exists, and (without routes, where both encode states alike) an
   arrangement reached by both joins their halves into a plan.  Instances whose forward
   space is huge often have a tiny backward one, and vice versa.  ``bidirectional=False``
   keeps the forward search alone; ``reached()`` always lists forward arrangements only.
6. *A plain dive first.*  With pruning, the plain DFS (path dictionary and blocking sets only)
   first runs for ``n`` expansions: most easy instances are solved by its first descent, and
   its answer is exact whenever it finishes (plain DFS_DP is complete).  Only when it has not
   finished do the rules start, from scratch (``search.dive = False`` skips it).
7. *Suffix layers* (no routes, both directions, no ``max_nodes``;
   :mod:`~rearrange.search.dfs_dp.layers`), stepped along the forward search after its first
   ``n`` expansions; the prefix layers along the backward search.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP, searched forward only there).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from rearrange.deadline import Deadline
from rearrange.problem import Move
from rearrange.search.dfs_dp.caches import PathCache, Walk
from rearrange.search.dfs_dp.directed import DirectedSearch
from rearrange.search.dfs_dp.events import PoseGraph, overlap_masks
from rearrange.search.dfs_dp.layers import SuffixLayers
from rearrange.search.dfs_dp.propagator import RootAnalysis
from rearrange.search.dfs_dp.result import SearchResult

__all__ = ["MonotoneSearch"]


def _reversed_moves(moves: Sequence[Move]) -> list[Move]:
    """A backward search's moves as forward ones: reversed order, ends and walks swapped."""
    return [
        Move(m.obj, m.dst, m.src, None if m.walk is None else tuple(reversed(m.walk)))
        for m in reversed(moves)
    ]


class MonotoneSearch:
    """DFS_DP over arrangements with routed discs; see :mod:`rearrange.search.dfs_dp`.

    Parameters
    ----------
    graph
        The region graph over every pose the searches use.
    goals
        ``goals[o]`` is object ``o``'s goal pose.
    pruning
        Default for :meth:`search`: apply the pruning rules and the blocking-set cache
        (``True``) or run the paper's plain algorithm (``False``).
    bidirectional
        Default for :meth:`search`: also search backward from the goals (rule 5).  ``None``
        means: when pruning (the plain algorithm searches forward only).
    """

    def __init__(
        self,
        graph: PoseGraph,
        goals: Sequence[int],
        *,
        pruning: bool = True,
        bidirectional: bool | None = None,
    ) -> None:
        self.graph = graph
        self.goals = tuple(int(g) for g in goals)
        self.n = len(self.goals)
        self.pruning = pruning
        self.bidirectional = pruning if bidirectional is None else bidirectional
        #: forward expansions before the backward search starts (``None``: ``n``)
        self.backward_after: int | None = None
        #: rule 4 also puts first the moves that many other discs' events must wait for (the
        #: dfs_dp planner turns it on; the routed searches keep the walk counts alone)
        self.waiting_first = False
        #: with pruning, first try a plain dive of ``n`` expansions (rule 6)
        self.dive = True
        #: with pruning, both directions and no routes: enumerate the last moves (rule 7)
        self.suffix_layers = True
        #: rule 7 stops deepening once a layer holds more sets than this
        self.max_layer = 4000
        #: rule 7's bounded searches spend at most 1 / layer_slowdown of the expansions of the
        #: search they filter while their layers have pruned nothing, 4 / layer_slowdown after
        self.layer_slowdown = 8
        #: the path dictionary and blocking sets, valid for every search on ``graph``
        self.paths = PathCache(graph)
        #: :meth:`PathCache.clear` and :meth:`PathCache.clear_pair` of :attr:`paths`
        self.clear: Callable[..., Walk | None] = self.paths.clear
        self.clear_pair: Callable[[int, int, int, int], Walk | None] = self.paths.clear_pair
        self.overlap = overlap_masks(graph)
        self.roots: dict[tuple[tuple[int, ...], ...], RootAnalysis] = {}

    # ------------------------------------------------------------------ cache settings
    @property
    def max_cached(self) -> int:
        """Walks / blocking sets kept per pose pair (the dfs_dp planner keeps 16: fewer graph
        queries on big instances; the many small routed searches prefer short lists)."""
        return self.paths.max_cached

    @max_cached.setter
    def max_cached(self, value: int) -> None:
        self.paths.max_cached = value

    @property
    def max_pair_cached(self) -> int:
        """Walks kept per pairwise test (pose pair plus the tested pose)."""
        return self.paths.max_pair_cached

    @max_pair_cached.setter
    def max_pair_cached(self, value: int) -> None:
        self.paths.max_pair_cached = value

    @property
    def queries(self) -> int:
        """Graph queries asked so far, over all searches."""
        return self.paths.queries

    @property
    def path_hits(self) -> int:
        """Queries answered by the path dictionary."""
        return self.paths.path_hits

    @property
    def block_hits(self) -> int:
        """Queries answered by the blocking sets."""
        return self.paths.block_hits

    @property
    def query_seconds(self) -> float:
        """Seconds spent in the graph's queries."""
        return self.paths.query_seconds

    # ------------------------------------------------------------------ the parts
    def directed(
        self,
        cur: tuple[int, ...],
        targets: Sequence[int],
        routes: Mapping[int, Sequence[int]],
        deadline: Deadline,
        prune: bool,
        blockers: bool | None = None,
        max_depth: int | None = None,
        alive: dict[int, int] | None = None,
        dead: Callable[[int], bool] | None = None,
    ) -> DirectedSearch:
        """A :class:`DirectedSearch` from ``cur`` to ``targets`` over this object's caches."""
        return DirectedSearch(
            self.paths,
            self.overlap,
            self.roots,
            cur,
            targets,
            routes,
            deadline,
            prune=prune,
            waiting_first=self.waiting_first,
            blockers=blockers,
            max_depth=max_depth,
            alive=alive,
            dead=dead,
        )

    def layers(
        self,
        start: Sequence[int],
        end: Sequence[int],
        deadline: Deadline,
        movers: int,
        name: str = "suffix",
    ) -> SuffixLayers:
        """Rule 7's layers for the search from ``start`` to ``end`` (``movers``: the discs
        not at their targets), with this object's ``max_layer`` and ``layer_slowdown``."""

        def bounded(
            s: tuple[int, ...], t: tuple[int, ...], depth: int, alive: dict[int, int]
        ) -> DirectedSearch:
            return self.directed(s, t, {}, deadline, True, max_depth=depth, alive=alive)

        return SuffixLayers(
            bounded,
            start,
            end,
            movers,
            name=name,
            max_layer=self.max_layer,
            slowdown=self.layer_slowdown,
        )

    # ------------------------------------------------------------------ the search
    def search(
        self,
        current: Sequence[int] | None = None,
        routes: Mapping[int, Sequence[int]] | None = None,
        *,
        deadline: Deadline | None = None,
        max_nodes: int | None = None,
        pruning: bool | None = None,
        bidirectional: bool | None = None,
    ) -> SearchResult:
        """Search for moves bringing every object from ``current`` along its route to its goal.

        See :mod:`rearrange.search.dfs_dp` for the parameters and the result.
        """
        n = self.n
        prune = self.pruning if pruning is None else pruning
        deadline = deadline or Deadline.never()
        cur = tuple(range(n)) if current is None else tuple(int(p) for p in current)
        if len(cur) != n:
            raise ValueError(f"current arrangement has {len(cur)} poses, expected {n}")
        if len(set(cur)) != n:
            raise ValueError("two objects share a pose in the current arrangement")
        routes = routes or {}
        for o in routes:
            if not 0 <= o < n:
                raise ValueError(f"route given for unknown object {o}")
        bidir = self.bidirectional if bidirectional is None else bidirectional
        budget = max_nodes if max_nodes is not None else -1
        spent = 0
        if prune and self.dive:
            # rule 6, a cheap plain dive first: most easy instances fall to it without any
            # analysis; its answer is exact when it finishes (plain DFS_DP is complete)
            dive_budget = n if budget < 0 else min(n, budget)
            dive = self.directed(cur, self.goals, routes, deadline, False, blockers=True)
            d_res = dive.result
            if dive.outcome is None:
                while d_res.nodes < dive_budget and dive.step() is not None:
                    pass
            if dive.outcome is not None:  # solved, exhausted or timeout
                dive.outcome.stats["dive"] = True
                return dive.outcome
            spent = d_res.nodes
            if 0 <= budget <= spent:
                d_res.status = "budget"
                return d_res
        # meeting in the middle (unrouted problems: both directions encode states alike)
        meet = not any(routes.values())
        movers = 0
        for o in range(n):
            if cur[o] != self.goals[o]:
                movers |= 1 << o
        # rule 7: the sets of discs that can make the last (first) k moves, enumerated alongside
        suffix = prefix = None
        if prune and meet and bidir and budget < 0 and self.suffix_layers:
            suffix = self.layers(cur, self.goals, deadline, movers, "suffix")
            prefix = self.layers(self.goals, cur, deadline, movers, "prefix")
        fwd = self.directed(
            cur, self.goals, routes, deadline, prune, dead=None if suffix is None else suffix.dead
        )
        if fwd.outcome is not None:
            return fwd.outcome
        res = fwd.result
        bwd: DirectedSearch | None = None
        b_res: SearchResult | None = None
        infos = [x for x in (suffix, prefix) if x is not None]

        def out(r: SearchResult) -> SearchResult:
            for x in infos:
                stats = x.stats()
                r.stats.update(stats)
                r.nodes += stats[f"{x.name}_nodes"] - x.decided_nodes  # not counted twice
            return r

        while True:
            state = fwd.step()
            if state is None:
                return out(fwd.outcome)  # type: ignore[arg-type]
            if b_res is not None and meet and state ^ movers in b_res.parents:
                return out(self._meet(fwd, b_res, state, state ^ movers))
            total = spent + res.nodes + (b_res.nodes if b_res is not None else 0)
            if 0 <= budget <= total:
                return out(fwd.finish("budget", nodes=total))
            warmup = n if self.backward_after is None else self.backward_after
            if suffix is not None and res.nodes >= warmup and suffix.due(res.nodes):
                decided = suffix.step()
                if decided is not None:
                    done = self._from_backward(fwd, decided)
                    if done is not None:
                        return out(done)
                    suffix = None  # timed out: the forward search reports it
            if prefix is not None and b_res is not None and prefix.due(b_res.nodes):
                decided = prefix.step()
                if decided is not None:
                    if decided.status in ("solved", "exhausted"):  # a whole forward search
                        decided.stats["direction"] = "forward"
                        return out(decided)
                    prefix = None
            if bidir and bwd is None and res.nodes >= warmup:
                back_routes = {o: tuple(reversed(tuple(v))) for o, v in routes.items()}
                bwd = self.directed(
                    self.goals,
                    cur,
                    back_routes,
                    deadline,
                    prune,
                    dead=None if prefix is None else prefix.dead,
                )
                b_res = bwd.result
                if bwd.outcome is not None:
                    b_res, bwd = bwd.outcome, None
                    done = self._from_backward(fwd, b_res)
                    if done is not None:
                        return out(done)
                    bidir = False
            if bwd is not None:
                state = bwd.step()
                if state is None:
                    b_end = bwd.outcome
                    bwd = None
                    done = self._from_backward(fwd, b_end)  # type: ignore[arg-type]
                    if done is not None:
                        return out(done)
                    bidir = False  # backward timed out: the forward search reports it
                elif meet and state ^ movers in res.parents:
                    return out(self._meet(fwd, b_res, state ^ movers, state))  # type: ignore[arg-type]

    @staticmethod
    def _meet(fwd: DirectedSearch, back: SearchResult, f_state: int, b_state: int) -> SearchResult:
        """A plan through an arrangement both searches reached."""
        res = fwd.result
        res.moves = res.moves_to(f_state) + _reversed_moves(back.moves_to(b_state))
        return fwd.finish("solved", nodes=res.nodes + back.nodes, direction="both")

    @staticmethod
    def _from_backward(fwd: DirectedSearch, back: SearchResult) -> SearchResult | None:
        """The forward result decided by a finished backward search (``None``: not decided)."""
        res = fwd.result
        nodes = res.nodes + back.nodes
        if back.status == "solved":
            res.moves = _reversed_moves(back.moves or [])
            return fwd.finish("solved", nodes=nodes, direction="backward")
        if back.status == "exhausted":
            reason = f"backward search from the goals: {back.reason}"
            return fwd.finish("exhausted", reason, nodes=nodes, direction="backward")
        return None
