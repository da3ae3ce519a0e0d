"""The routed search: DFS_DP with discs routed through buffers (EDFS_DP, the paper's local planner).

A *perturbation* ``P(o, b)`` sends disc ``o`` to buffer ``b`` before its goal.  Given the
choice, the monotone core :class:`~rearrange.search.dfs_dp.MonotoneSearch` with the route
``{o: (b,)}`` decides, completely over the region graph, whether a plan exists in which every
other disc moves once and ``o`` moves twice (``current -> b -> goal``, at whatever moment
suits): it is optimal for that choice.  The same call takes any number of routed discs, so
this module also enumerates the choices of ``k`` routed discs, level by level
(:func:`fewest_routed`: the engine of ``edfs_dp`` and ``brute_force``).

It also holds the route vocabulary every search over super nodes shares: an
:data:`Arrangement` (disc ``i``'s pose index, tuple), :data:`Routes` (each routed disc's buffer
poses, in order) and their hashable form :data:`RouteKey`.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021 (EDFS_DP).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.problem import Move
from rearrange.search.buffers import BufferTable, rank_objects
from rearrange.search.dfs_dp import MonotoneSearch, SearchResult

if TYPE_CHECKING:
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.problem import Problem
    from rearrange.radius_graphs import RadiusGraphs

#: Disc ``i``'s pose index at ``arrangement[i]``.
Arrangement = tuple[int, ...]
#: Each routed disc's buffer poses, visited in order before its goal.
Routes = dict[int, tuple[int, ...]]
#: :data:`Routes` as a hashable key: sorted ``(object, buffer poses)`` pairs.
RouteKey = tuple[tuple[int, tuple[int, ...]], ...]


def route_dict(key: RouteKey) -> Routes:
    """The :data:`Routes` a :data:`RouteKey` stands for."""
    return dict(key)


def add_visit(key: RouteKey, obj: int, pose: int) -> RouteKey:
    """The routes ``key`` with one more buffer visit ``pose`` appended to ``obj``'s route."""
    routes = dict(key)
    routes[obj] = (*routes.get(obj, ()), pose)
    return tuple(sorted(routes.items()))


class RoutedSearch:
    """One :class:`MonotoneSearch` per problem (its caches are shared by every call) + tallies.

    ``run(current, routes, deadline)`` is the EDFS_DP local planner: it returns the core's
    :class:`~rearrange.search.dfs_dp.SearchResult` and counts searches and expanded states.

    Searches with routes run with the core's backward search from the start
    (``backward_after = routed_backward_after``, default 0) and without its plain dive
    (``dive = routed_dive``, default off); plain searches keep the core's defaults.  Why: a
    routed search in the informed search or the brute force almost always *fails*, and its
    proof is what costs.  The plain dive (rule 6 of :mod:`rearrange.search.dfs_dp`) pays only
    when a plan is found in the first descent, and the backward search (rule 5) often
    exhausts a much smaller space than the forward one (the goal side is the crowded one:
    every disc that needs a buffer is blocked at its goal); the measurement is in
    ``benchmarks/results/notes.md``.  Both settings change only how the core spends its
    time, never an answer: the core is complete either way.
    """

    def __init__(
        self,
        problem: Problem,
        graph: RegionGraph | RadiusGraphs,
        pruning: bool = True,
        routed_backward_after: int | None = 0,
        routed_dive: bool = False,
    ) -> None:
        self.problem = problem
        self.graph = graph
        self.n = problem.n
        self.core = MonotoneSearch(graph, goals=range(problem.n, 2 * problem.n), pruning=pruning)
        self.table = BufferTable(problem, graph)
        #: where the search starts: the starts, except discs whose start is their goal
        self.start: tuple[int, ...] = tuple(problem.initial_arrangement())
        self.searches = 0
        self.max_searches: int | None = None
        self.nodes = 0
        self.routed_backward_after = routed_backward_after
        self.routed_dive = routed_dive

    def run(
        self,
        current: Sequence[int] | None,
        routes: Mapping[int, Sequence[int]] | None,
        deadline: Deadline,
        max_nodes: int | None = None,
    ) -> SearchResult:
        """EDFS_DP from ``current`` with ``routes``; raises ``DeadlineExceeded`` on timeout,
        or once :attr:`max_searches` searches are done (a work budget, the same on any machine)."""
        if self.max_searches is not None and self.searches >= self.max_searches:
            raise DeadlineExceeded
        core = self.core
        if routes and any(routes.values()):
            saved = core.backward_after, core.dive
            core.backward_after, core.dive = self.routed_backward_after, self.routed_dive
            try:
                res = core.search(current, routes, deadline=deadline, max_nodes=max_nodes)
            finally:
                core.backward_after, core.dive = saved
        else:
            res = core.search(current, routes, deadline=deadline, max_nodes=max_nodes)
        self.searches += 1
        self.nodes += res.nodes
        if res.status == "timeout":
            raise DeadlineExceeded
        return res

    def stats(self) -> dict[str, Any]:
        return {
            "searches": self.searches,
            "nodes": self.nodes,
            "queries": self.core.queries,
            "path_cache_hits": self.core.path_hits,
            "blocker_cache_hits": self.core.block_hits,
        }


def single_choices(
    table: BufferTable, positions: Sequence[int], reachable_only: bool
) -> list[tuple[int, int]]:
    """Perturbations ``(o, b)`` in ranked order: objects by dependency degree, then buffers."""
    return [
        (o, b)
        for o in rank_objects(table, positions)
        for b in table.rank(positions, o, reachable_only=reachable_only)
    ]


def route_choices(
    table: BufferTable,
    positions: Sequence[int],
    k: int,
    same_disc: bool = False,
    deadline: Deadline | None = None,
) -> Iterator[Routes]:
    """Every choice of ``k`` buffer visits, best-ranked combinations first.

    ``k`` distinct discs each visiting one buffer, combinations of ranked single choices taken
    in order of their rank sum (so the most promising pairs come first).  With ``same_disc``
    (and ``k = 2``) also one disc visiting two buffers in a row, after the distinct pairs.
    Buffers are all candidate poses (``reachable_only=False``): a pose occupied now may be
    free when the routed disc gets there.  ``deadline`` is polled while combinations that
    route one disc twice are skipped (at large ``k`` most are, for long stretches).
    """
    if k <= 0:
        yield {}
        return
    singles = single_choices(table, positions, reachable_only=False)
    if k == 1:
        for o, b in singles:
            yield {o: (b,)}
        return
    m = len(singles)
    # combinations of k indices into `singles`, by increasing index sum
    skipped = 0
    for total in range(k * (k - 1) // 2, k * m):
        for combo in _combos_with_sum(m, k, total):
            skipped += 1
            if deadline is not None and not skipped % 4096:
                deadline.check()
            objs = [singles[i][0] for i in combo]
            if len(set(objs)) == k:
                yield {singles[i][0]: (singles[i][1],) for i in combo}
    if same_disc and k == 2:
        for o in rank_objects(table, positions):
            cands = table.rank(positions, o, reachable_only=False)
            back = [positions[o]]  # returning to where it stood is a legal second stop
            for b1, b2 in itertools.product(cands, cands + back):
                if b1 != b2:
                    yield {o: (b1, b2)}


def _combos_with_sum(m: int, k: int, total: int, lo: int = 0) -> Iterator[tuple[int, ...]]:
    """Increasing index tuples of length ``k`` in ``[lo, m)`` whose sum is ``total``."""
    if k == 1:
        if lo <= total < m:
            yield (total,)
        return
    # the smallest index i leaves k-1 indices > i summing to total - i
    for i in range(lo, m):
        rest_min = (k - 1) * (i + 1) + (k - 1) * (k - 2) // 2
        if i + rest_min > total:
            break
        for tail in _combos_with_sum(m, k - 1, total - i, i + 1):
            yield (i, *tail)


@dataclass
class LevelSearchOutcome:
    """Result of :func:`fewest_routed`: the plan found (if any) and how many discs it routes."""

    moves: list[Move] | None
    level: int | None
    routes: Routes | None
    exhausted_levels: int  # levels 0 .. exhausted_levels - 1 are proven empty
    tried: int


def fewest_routed(
    search: RoutedSearch,
    max_level: int,
    deadline: Deadline,
    same_disc: bool = False,
) -> LevelSearchOutcome:
    """Try 0, 1, ..., ``max_level`` buffer visits; the first plan found uses the fewest.

    Every choice of a level is searched before the next level starts, so a plan found at
    level ``k`` is optimal (fewest buffer visits) over the candidate poses.  Raises
    ``DeadlineExceeded`` when time runs out (the caller reports ``timeout``).
    """
    tried = 0
    start = search.start
    for level in range(max_level + 1):
        for routes in route_choices(search.table, start, level, same_disc, deadline):
            deadline.check()
            tried += 1
            res = search.run(start, routes, deadline)
            if res.solved:
                return LevelSearchOutcome(res.moves, level, routes, level, tried)
    return LevelSearchOutcome(None, None, None, max_level + 1, tried)


def transfers_and_buffers(moves: Sequence[Move], n: int) -> tuple[int, int]:
    """Number of moves, and of moves not ending on the moving disc's goal."""
    return len(moves), sum(1 for m in moves if m.dst != n + m.obj)
