"""The DFS_DP search core: depth-first search over arrangements with memoised states.

This is the engine of the paper's ``DFS_DP`` (section "High Performance Monotone Solver") in
a form general enough for the non-monotone planners: it starts from *any* feasible arrangement
and lets some discs follow a *route* (a sequence of poses visited in order, e.g.
``start -> buffer -> goal``) while every other disc moves once, straight to its goal.

API
---
``MonotoneSearch(graph, goals, *, pruning=True, bidirectional=None)``
    ``graph`` is a :class:`~rearrange.geometry.region_graph.RegionGraph` (only ``n_poses``,
    ``labels``, ``pose_face`` and ``query`` are used) or, for discs of different sizes, a
    :class:`~rearrange.radius_graphs.RadiusGraphs` (each query asked in the moving disc's
    graph, overlaps judged per pair of discs); ``goals[o]`` is object ``o``'s goal pose.
    The object keeps caches keyed by ``(src pose, dst pose)`` that stay valid for every later
    search on the same graph, so create it once and call :meth:`MonotoneSearch.search` many
    times (the informed search does).
``search(current=None, routes=None, *, deadline=None, max_nodes=None, pruning=None,
bidirectional=None)``
    ``current[o]``: the pose object ``o`` holds now (default: the starts ``0..n-1``);
    ``routes[o]``: poses ``o`` must visit, in order, after ``current[o]`` and before its goal
    (``{o: (b,)}`` sends ``o`` to buffer ``b`` first).  Returns a :class:`SearchResult`:
    ``status`` is ``"solved"`` (``moves`` bring every object to its goal), ``"exhausted"``
    (no such plan exists over the region graph: a proof, ``reason`` says which rule found it),
    ``"timeout"`` (``deadline`` passed) or ``"budget"`` (``max_nodes`` expansions done).
    ``nodes`` counts expanded states (both directions; ``max_nodes`` bounds their sum);
    ``reached()`` yields every accessible arrangement the search reached, each with the moves
    that reach it from ``current`` (partial solutions for the informed search); ``stats``
    holds query and cache counters (with rule 7 also ``suffix_depth``, ``suffix_layer``,
    ``suffix_nodes``, ``suffix_pruned`` and the same four ``prefix_*`` counters).

``pruning=False`` is the paper's plain algorithm: objects tried in index order, the path
dictionary only.  With pruning the reached set omits arrangements that violate a forced
precedence (they cannot lead to the goal) and dead states are not expanded; ask for
``pruning=False`` to enumerate every accessible arrangement.

Parts
-----
:mod:`.events`
    Events (one per move of a disc along its route), the state encoding, static precedences
    and the overlap masks of the poses.
:mod:`.caches`
    The path dictionary and blocking sets in front of the region graph's queries.
:mod:`.propagator`
    Rules 1-3: forced precedences, pairwise path tests to a fixed point, dead states.
:mod:`.ordering`
    Rule 4: the order in which a state's moves are tried.
:mod:`.directed`
    One directed search (the DFS with memoised states), stepped one reached state at a time.
:mod:`.layers`
    Rule 7: the sets of discs that can make the last (first) moves of a plan.
:mod:`.driver`
    :class:`MonotoneSearch`: rules 5 and 6 (the plain dive, both directions, meeting in the
    middle) and the layers, over the shared caches.
:mod:`.result`
    :class:`SearchResult`.

Every rule keeps the search complete over the region graph.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP).

Examples
--------
>>> from rearrange.search.dfs_dp import MonotoneSearch            # doctest: +SKIP
>>> search = MonotoneSearch(problem.graph(), goals=range(n, 2 * n))  # doctest: +SKIP
>>> res = search.search()  # plain monotone problem           # doctest: +SKIP
>>> res = search.search(arr, routes={3: (2 * n,)})  # disc 3 via buffer 2n  # doctest: +SKIP
"""

from rearrange.search.dfs_dp.driver import MonotoneSearch
from rearrange.search.dfs_dp.layers import SuffixLayers
from rearrange.search.dfs_dp.result import SearchResult

__all__ = ["MonotoneSearch", "SearchResult", "SuffixLayers"]
