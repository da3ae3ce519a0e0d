"""Path and blocking caches: graph queries that DFS_DP answers without the region graph.

* Path dictionary (the paper's ``D_pi``): per ``(a, b)`` the last few successful walks with their
  ``touched`` masks; a walk is reused while ``touched & occupied == 0`` (nothing now stands on it).
* Blocking sets (pruning only): per ``(a, b)`` a few ``blockers`` masks of failed queries.
  More discs never open a path, so a failure with ``occupied ⊇ blockers`` is a failure again:
  ``blockers & occupied == blockers`` answers the query without searching the graph.
* Pairwise walks: the pairwise path tests of rule 2 keep their own small walk lists per
  ``(a, b, p)``, so they do not push the search's walks out of the path dictionary.

Discs of different sizes (a :class:`~rearrange.radius_graphs.RadiusGraphs`): the answer
depends on the moving disc's radius, so every query names the disc (``obj``) and the keys add
its radius class; a uniform graph ignores ``obj`` and keeps its keys.

Every entry stays valid for every later search on the same graph (walks and obstacles are
those of the region graph), so one :class:`PathCache` serves all the searches of a
:class:`~rearrange.search.dfs_dp.MonotoneSearch`; a cache never changes an answer, only which
of several valid walks a move takes.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (the path dictionary ``D_pi``).
"""

from __future__ import annotations

import time
from typing import NamedTuple

from rearrange.search.dfs_dp.events import PoseGraph

__all__ = ["MAX_CACHED", "PathCache", "Walk"]

MAX_CACHED = 4  # walks / blocking sets kept per (src, dst), by default


class Walk(NamedTuple):
    """A walk found for a disc (a tuple: callers may still read ``hit[0]``, ``hit[1]``)."""

    touched: int  #: mask of the poses whose discs the walk passes
    walk: tuple[int, ...] | None  #: the walk as the graph gives it (``None``: none given)


class PathCache:
    """The region graph's queries behind the path dictionary and the blocking sets.

    ``max_cached`` walks / blocking sets are kept per pose pair, ``max_pair_cached`` walks per
    pairwise test; ``queries``, ``path_hits``, ``block_hits`` and ``query_seconds`` count the
    graph queries, the answers from walks and from blocking sets, and the time in the graph.
    """

    def __init__(self, graph: PoseGraph) -> None:
        self.graph = graph
        self.n_poses = int(graph.n_poses)
        self.max_cached = MAX_CACHED
        self.max_pair_cached = 1
        self.walks: dict[int, list[Walk]] = {}  # key a * n_poses + b
        self.blockers: dict[int, list[int]] = {}  # key a * n_poses + b
        self.pair_walks: dict[int, list[Walk]] = {}  # key (a * n_poses + b) * n_poses + p
        #: per disc, its radius class (``None``: one radius, ``obj`` is not needed)
        self.disc_class: tuple[int, ...] | None = getattr(graph, "disc_class", None)
        self.queries = 0
        self.path_hits = 0
        self.block_hits = 0
        self.query_seconds = 0.0

    def _graph_query(
        self, a: int, b: int, occupied: int, obj: int
    ) -> tuple[bool, tuple[int, ...] | None, int, int]:
        if self.disc_class is None:
            q = self.graph.query(a, b, occupied)
        else:
            q = self.graph.query(a, b, occupied, obj)  # type: ignore[call-arg]
        return bool(q.ok), q.walk, int(q.touched), int(q.blockers)

    def _key(self, a: int, b: int, obj: int) -> int:
        """The cache key of the pose pair ``(a, b)`` for disc ``obj``'s size."""
        n_poses = self.n_poses
        if self.disc_class is None:
            return a * n_poses + b
        if obj < 0:
            raise ValueError("discs of different sizes: a query must name the moving disc")
        return (self.disc_class[obj] * n_poses + a) * n_poses + b

    def clear(
        self,
        a: int,
        b: int,
        occupied: int,
        use_blockers: bool = True,
        remember: bool = True,
        obj: int = -1,
    ) -> Walk | None:
        """``(touched, walk)`` of a walk for disc ``obj`` from ``a`` to ``b`` avoiding
        ``occupied``.

        ``None`` when the region graph has none.  ``occupied`` must not contain ``a``.
        Answers from the path dictionary and (``use_blockers``) the blocking-set cache when
        they decide the query; otherwise asks the graph and caches its answer (a walk only
        when ``remember``).  ``obj`` is needed only when the discs differ in size.
        """
        key = a * self.n_poses + b if self.disc_class is None else self._key(a, b, obj)
        oks = self.walks.get(key)
        if oks is not None:
            for hit in oks:
                if not hit.touched & occupied:
                    self.path_hits += 1
                    return hit
        if use_blockers:
            fails = self.blockers.get(key)
            if fails is not None:
                for blockers in fails:
                    if blockers & occupied == blockers:
                        self.block_hits += 1
                        return None
        t0 = time.perf_counter()
        ok, walk, touched, blockers = self._graph_query(a, b, occupied, obj)
        self.query_seconds += time.perf_counter() - t0
        self.queries += 1
        if ok:
            hit = Walk(touched, None if walk is None else tuple(walk))
            if not remember:
                return hit
            if oks is None:
                self.walks[key] = [hit]
            else:
                oks.insert(0, hit)
                del oks[self.max_cached :]
            return hit
        if use_blockers:
            fails = self.blockers.setdefault(key, [])
            fails.insert(0, blockers & occupied)
            del fails[self.max_cached :]
        return None

    def clear_pair(self, a: int, b: int, occupied: int, p: int, obj: int = -1) -> Walk | None:
        """:meth:`clear` for a pairwise test (pose ``p`` added): its own small walk cache."""
        key = self._key(a, b, obj) * self.n_poses + p
        hits = self.pair_walks.get(key)
        if hits is not None:
            for hit in hits:
                if not hit.touched & occupied:
                    self.path_hits += 1
                    return hit
        hit = self.clear(a, b, occupied, remember=False, obj=obj)
        if hit is not None:
            if hits is None:
                self.pair_walks[key] = [hit]
            else:
                hits.insert(0, hit)
                del hits[self.max_pair_cached :]
        return hit
