"""Rule 7 of DFS_DP: suffix and prefix layers, the sets of discs that can end (begin) a plan.

Read backwards, the last ``k`` moves of any plan are ``k`` moves of the reversed problem from
the goals (walks are undirected, each move sees the same occupied poses), so the set ``S`` of
discs making them is a state at depth ``k`` of the backward search, and so is every shorter
suffix on the way; none of these states is discarded by a sound rule, as each lies on a
(reversed) plan.  A backward DFS_DP limited to depth ``k`` (states with ``k`` moves done are
recorded, not expanded) therefore reaches, once it finishes, every such ``S`` among the states
it did not prove dead: the *layer* of depth ``k``.  A forward state whose undone discs ``U``
were reached by legal moves lies on a plan only if its last ``min(k, |U|)`` moves are made by
discs of ``U``: if ``|U| >= k``, some set of the layer must lie inside ``U``; if ``|U| < k``,
``U`` itself must be an alive backward state of depth ``|U|``.  Forward states failing this
are dead and are not expanded.

The bounded searches (``k = 2, 4, ...``, each one started afresh when the previous one
finishes, until a layer holds more than ``max_layer`` sets) are stepped along the search
they filter (see :meth:`SuffixLayers.due`); a deeper layer only prunes more, and a state
pruned before is dead anyway, so skipping it later loses nothing.  A bounded search that cut
no state off is the whole search the other way and decides the problem.  The rule pays on
instances whose forward space is huge while only a few sets of discs can end a plan (see
``benchmarks/results/dfs_dp_notes.md``).  With the directions swapped (*prefix layers*: the
sets that can make the first ``k`` moves, from bounded forward searches) it prunes the
backward search.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (DFS_DP; this rule is ours and keeps it complete).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from rearrange.bits import bits
from rearrange.search.dfs_dp.directed import DirectedSearch
from rearrange.search.dfs_dp.result import SearchResult

__all__ = ["BoundedSearch", "SuffixLayers"]

#: opens the search from ``start`` to ``end`` limited to ``max_depth`` moves, recording its
#: alive states in ``alive``: ``(start, end, max_depth, alive) -> DirectedSearch``
BoundedSearch = Callable[[tuple[int, ...], tuple[int, ...], int, dict[int, int]], DirectedSearch]


class SuffixLayers:
    """Rule 7: every set of discs that can make the last ``k`` moves, ``k = 2, 4, ...``.

    For the search from ``start`` to ``end``: a search from ``end`` back towards ``start``
    limited to ``k`` moves (opened by ``bounded``) is stepped alongside (see :meth:`due`).
    When it finishes, its alive states of depth ``k`` become the layer used by :meth:`dead`,
    and the next one (``k + 2``) starts; a layer larger than ``max_layer`` stops the
    deepening.  A bounded search that cut no state off decides the problem itself (:meth:`step`
    returns it).  ``movers``: the mask of discs not at their targets.  ``slowdown``: the
    bounded searches spend at most ``1 / slowdown`` of the expansions of the search they
    filter while their layers have pruned nothing, ``4 / slowdown`` after.  ``name`` prefixes
    the statistics: ``"suffix"`` filters the forward search (last moves), ``"prefix"`` the
    backward one (the first moves of a plan are its last backward).
    """

    def __init__(
        self,
        bounded: BoundedSearch,
        start: Sequence[int],
        end: Sequence[int],
        movers: int,
        *,
        name: str = "suffix",
        max_layer: int = 4000,
        slowdown: int = 8,
    ) -> None:
        self.bounded = bounded
        self.start = tuple(start)
        self.end = tuple(end)
        self.name = name
        self.movers = movers
        self.max_layer = max_layer
        self.slowdown = slowdown
        self.k = 0  # depth of the installed layer (0: none yet)
        self.layer: list[int] = []
        self._holds: list[int] = []
        self._all = 0
        self.alive: dict[int, int] = {0: 0}
        self.nodes = 0  # bounded expansions spent (finished searches)
        self.pruned = 0  # states of the filtered search found dead
        self.decided_nodes = 0  # expansions of the bounded search that decided the problem
        self._next_k = 0  # depth of the bounded search to step (0: deepening ended)
        self._next_alive: dict[int, int] = {}
        self._search: DirectedSearch | None = None  # opened at its first step
        self._begin(2)

    @property
    def running(self) -> bool:
        """Whether a bounded search is still to be stepped."""
        return self._next_k > 0

    def _begin(self, k: int) -> None:
        self._search = None
        if k > self.movers.bit_count():
            self._next_k = 0
            return
        self._next_k = k
        self._next_alive = {}

    def spent(self) -> int:
        """Expansions of the bounded searches so far (the running one included)."""
        running = self._search.result.nodes if self._search is not None else 0
        return self.nodes + running

    def due(self, main_nodes: int) -> bool:
        """Whether to step now: at ``4 / slowdown`` of the pace of the search it filters
        once its layers have pruned states there, ``1 / slowdown`` before."""
        if not self._next_k:
            return False
        return self.spent() * self.slowdown // (4 if self.pruned else 1) <= main_nodes

    def step(self) -> SearchResult | None:
        """One bounded expansion; the bounded search's result when it decides the problem."""
        if not self._next_k:
            return None
        search = self._search
        if search is None:
            search = self._search = self.bounded(
                self.end, self.start, self._next_k, self._next_alive
            )
            if search.outcome is None:
                return None
        elif search.step() is not None:
            return None
        res = search.outcome
        assert res is not None
        k = self._next_k
        self._search = None
        self._next_k = 0
        self.nodes += res.nodes
        if res.status != "depth":  # solved, exhausted with nothing cut off, or timeout
            self.decided_nodes = res.nodes  # already in the result's own count
            return res
        self.k, self.alive = k, self._next_alive
        self.layer = [u for u, d in self.alive.items() if d == k]
        # holds[o]: bit i set when layer set i contains disc o (a set survives a state
        # when none of its discs is done there)
        holds = [0] * len(self.start)
        for i, u in enumerate(self.layer):
            for o in bits(u):
                holds[o] |= 1 << i
        self._holds = holds
        self._all = (1 << len(self.layer)) - 1
        if len(self.layer) <= self.max_layer:
            self._begin(k + 2)
        return None

    def dead(self, state: int) -> bool:
        """No set of discs that can make the last moves is still to move in ``state``."""
        if not self.k:
            return False
        undone = self.movers & ~state
        if undone.bit_count() <= self.k:
            if undone in self.alive:
                return False
        else:
            left = self._all
            holds = self._holds
            done = state & self.movers
            while done and left:
                low = done & -done
                done ^= low
                left &= ~holds[low.bit_length() - 1]
            if left:
                return False
        self.pruned += 1
        return True

    def stats(self) -> dict[str, int]:
        """Depth and size of the installed layer, expansions spent, states pruned."""
        return {
            f"{self.name}_depth": self.k,
            f"{self.name}_layer": len(self.layer),
            f"{self.name}_nodes": self.spent(),
            f"{self.name}_pruned": self.pruned,
        }
