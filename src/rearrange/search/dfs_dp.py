"""The DFS_DP search core: depth-first search over arrangements with memoised states.

This is the engine of the paper's ``DFS_DP`` (section "High Performance Monotone Solver") in
a form general enough for the non-monotone planners: it starts from *any* feasible arrangement
and lets some discs follow a *route* (a sequence of poses visited in order, e.g.
``start -> buffer -> goal``) while every other disc moves once, straight to its goal.

API
---
``MonotoneSearch(graph, goals, *, pruning=True, bidirectional=None)``
    ``graph`` is a :class:`~rearrange.geometry.region_graph.RegionGraph` (only ``n_poses``,
    ``labels``, ``pose_face`` and ``query`` are used); ``goals[o]`` is object ``o``'s goal pose.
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
    ``reached()`` yields every accessible arrangement the
    search reached, each with the moves that reach it from ``current`` (partial solutions for
    the informed search); ``stats`` holds query and cache counters (with rule 7 also
    ``suffix_depth``, ``suffix_layer``, ``suffix_nodes``, ``suffix_pruned`` and the same four
    ``prefix_*`` counters).

States and moves
----------------
Each object ``o`` has the route ``R_o = (current[o], *routes[o], goals[o])`` (repeated poses
collapsed) and so ``K_o = len(R_o) - 1`` *events* (moves).  Object ``o``'s last event has id
``o``; intermediate events get ids ``n, n + 1, ...``.  A state is the bit mask of events done
(for the plain monotone problem: the set of objects at their goals, as in the paper).  The
occupied mask (bit ``p`` set when pose ``p`` holds a disc) is kept incrementally along the DFS.
Event ``e`` of object ``o`` from pose ``a`` to pose ``b`` is possible in a state when ``o``'s
earlier events are done and ``graph.query(a, b, occupied & ~bit(a))`` succeeds.  A state that
was reached once is never expanded again: what can follow an arrangement does not depend on
how it was reached (the paper's dynamic-programming argument), so DFS_DP is complete.

Caches (valid across searches; they never change an answer)
-----------------------------------------------------------
* Path dictionary (the paper's ``D_pi``): per ``(a, b)`` the last few successful walks with their
  ``touched`` masks; a walk is reused while ``touched & occupied == 0`` (nothing now stands on it).
* Blocking sets (``pruning`` only): per ``(a, b)`` a few ``blockers`` masks of failed queries.
  More discs never open a path, so a failure with ``occupied ⊇ blockers`` is a failure again:
  ``blockers & occupied == blockers`` answers the query without searching the graph.

Pruning rules (``pruning=True``), each keeping the search complete over the region graph
----------------------------------------------------------------------------------------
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
   the events whose walks the new poses fall on (:class:`_Propagator`).  Everything derived
   in a state holds in all its descendants, so the propagation is incremental and sound.
   3b. The very last move of a plan brings some disc to its final pose with every other disc
   on its own: the discs whose last move fails that way can never be last, and a state in
   which every disc left is such a disc is dead.
4. *Move order.*  Events whose goal pose lies on few other discs' walks (and whose source lies
   on many) are tried first: at the root by the walks of rule 2, in every later state by the
   walks its propagation last used, and (``search.waiting_first``, the dfs_dp planner) less
   the number of other discs' events the precedences force after the event (a move others
   wait for goes first: in n = 100, D = 0.2, seed 9 the
   backward search otherwise spent most of its time moving free discs around a waiting chain
   of four discs until they were boxed in).  Order changes only which plan is found first, never
   whether one is found.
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
   finished do the rules above start, from scratch (``search.dive = False`` skips it).
7. *Suffix layers* (no routes, both directions, no ``max_nodes``).  Read backwards, the last
   ``k`` moves of any plan are ``k`` moves of the reversed problem from the goals (walks are
   undirected, each move sees the same occupied poses), so the set ``S`` of discs making them
   is a state at depth ``k`` of the backward search, and so is every shorter suffix on the way;
   none of these states is discarded by a sound rule, as each lies on a (reversed) plan.  A
   backward DFS_DP limited to depth ``k`` (states with ``k`` moves done are recorded, not
   expanded) therefore reaches, once it finishes, every such ``S`` among the states it did not
   prove dead: the *layer* of depth ``k``.  A forward state whose undone discs ``U`` were reached
   by legal moves lies on a plan only if its last ``min(k, |U|)`` moves are made by discs of
   ``U``: if ``|U| >= k``, some set of the layer must lie inside ``U``; if ``|U| < k``, ``U`` itself
   must be an alive backward state of depth ``|U|``.  Forward states failing this are dead and
   are not expanded.  The bounded searches (``k = 2, 4, ...``, each one started afresh when the
   previous one finishes, until a layer holds more than ``max_layer`` sets) are stepped along
   the forward search after its first ``n`` expansions (half as many expansions as it
   once their layers have pruned states, an eighth before); a deeper
   layer only prunes more, and a state pruned before is dead anyway, so skipping it later
   loses nothing.  A bounded search that cut no state off is the whole backward search and
   decides the problem as in rule 5.
   It targets instances whose forward space is huge while only a few sets of discs can end
   a plan: in the benchmark's n = 50, D = 0.2, seed 18 (not monotone) the forward search
   reached more than 250 000 states in 300 s, yet only four discs can make the very last
   move and 239 sets of six the last six; with that layer the forward search dies within a
   few hundred expansions.  The same rule with the
   directions swapped (*prefix layers*: the sets that can make the first ``k`` moves, from
   bounded forward searches) prunes the backward search of rule 5 once it runs
   (``search.suffix_layers = False`` turns both off).
Routes are handled by the same interval reasoning, so all rules stay valid with routed discs.
``pruning=False`` is the paper's plain algorithm: objects tried in index order, the path
dictionary only.  Note that with pruning the reached set omits arrangements that violate a
forced precedence (they cannot lead to the goal) and dead states are not expanded; ask for
``pruning=False`` to enumerate every accessible arrangement.

Examples
--------
>>> from rearrange.search.dfs_dp import MonotoneSearch            # doctest: +SKIP
>>> search = MonotoneSearch(problem.graph(), goals=range(n, 2 * n))  # doctest: +SKIP
>>> res = search.search()  # plain monotone problem           # doctest: +SKIP
>>> res = search.search(arr, routes={3: (2 * n,)})  # disc 3 via buffer 2n  # doctest: +SKIP
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from rearrange.bits import bits
from rearrange.deadline import Deadline
from rearrange.problem import Move

__all__ = ["MonotoneSearch", "SearchResult"]

_MAX_CACHED = 4  # walks / blocking sets kept per (src, dst), by default
_MAX_ROOTS = 8  # root analyses kept per MonotoneSearch


class _Graph(Protocol):  # the part of RegionGraph the search uses
    n_poses: int
    labels: Sequence[int]
    pose_face: Sequence[int]

    def query(self, src_pose: int, dst_pose: int, occupied: int) -> Any: ...


class _Infeasible(Exception):
    """Raised inside the root analysis when a rule proves that no plan exists."""


@dataclass
class SearchResult:
    """The outcome of :meth:`MonotoneSearch.search`.

    ``status``: ``"solved"``, ``"exhausted"`` (proof that no plan exists over the region graph),
    ``"timeout"`` or ``"budget"``.  ``moves``: the plan when solved.  ``nodes``: states expanded.
    """

    status: str
    moves: list[Move] | None
    nodes: int
    reason: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    current: tuple[int, ...] = ()
    _routes: tuple[tuple[int, ...], ...] = ()
    _event_obj: tuple[int, ...] = ()
    _event_rank: tuple[int, ...] = ()
    _parents: dict[int, tuple[int, Move] | None] = field(default_factory=dict, repr=False)
    _root: int = 0

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def exhausted(self) -> bool:
        return self.status == "exhausted"

    def __len__(self) -> int:  # number of reached arrangements
        return len(self._parents)

    def arrangement(self, state: int) -> tuple[int, ...]:
        """The pose of every object in the encoded ``state``."""
        phase = [0] * len(self._routes)
        for e in bits(state & ~self._root):
            phase[self._event_obj[e]] = max(phase[self._event_obj[e]], self._event_rank[e])
        return tuple(route[k] for route, k in zip(self._routes, phase, strict=True))

    def moves_to(self, state: int) -> list[Move]:
        """The moves from the root arrangement to the reached ``state``."""
        out: list[Move] = []
        link = self._parents[state]
        while link is not None:
            state, move = link
            out.append(move)
            link = self._parents[state]
        out.reverse()
        return out

    def states(self) -> list[int]:
        """Encoded states reached, in the order the search reached them."""
        return list(self._parents)

    def reached(self) -> Iterator[tuple[tuple[int, ...], list[Move]]]:
        """Every accessible arrangement reached, with the moves reaching it from the root."""
        for state in self._parents:
            yield self.arrangement(state), self.moves_to(state)


class MonotoneSearch:
    """DFS_DP over arrangements with routed discs; see the module docstring for the rules.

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
        graph: _Graph,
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
        #: walks / blocking sets kept per pose pair (the dfs_dp planner keeps 16: fewer graph
        #: queries on big instances; the many small routed searches prefer short lists)
        self.max_cached = _MAX_CACHED
        #: rule 4 also puts first the moves that many other discs' events must wait for (the
        #: dfs_dp planner turns it on; the routed searches keep the walk counts alone)
        self.waiting_first = False
        #: walks kept per pairwise test (pose pair plus the tested pose)
        self.max_pair_cached = 1
        #: with pruning, first try a plain dive of ``n`` expansions (rule 6)
        self.dive = True
        #: with pruning, both directions and no routes: enumerate the last moves (rule 7)
        self.suffix_layers = True
        #: rule 7 stops deepening once a layer holds more sets than this
        self.max_layer = 4000
        #: rule 7's bounded searches spend at most 1 / layer_slowdown of the expansions of the
        #: search they filter while their layers have pruned nothing, 4 / layer_slowdown after
        self.layer_slowdown = 8
        n_poses = int(graph.n_poses)
        self._np = n_poses
        cover = []
        touch = getattr(graph, "touch", None) or [0] * n_poses
        for p in range(n_poses):
            f = int(graph.pose_face[p])
            # discs that merely touch (centres 2r apart) may stand side by side: not covering
            cover.append(int(graph.labels[f]) & ~int(touch[p]) if f >= 0 else 1 << p)
        # cover[p]: poses whose disc covers p's centre; overlap[p]: symmetric part
        self._overlap = [
            sum(1 << q for q in bits(cover[p]) if (cover[q] >> p) & 1) | (1 << p)
            for p in range(n_poses)
        ]
        self._ok: dict[int, list[tuple[int, tuple[int, ...] | None]]] = {}
        self._fail: dict[int, list[int]] = {}
        self._ok_pair: dict[int, list[tuple[int, tuple[int, ...] | None]]] = {}
        self._roots: dict[tuple[tuple[int, ...], ...], tuple[Any, ...]] = {}
        self.queries = 0
        self.path_hits = 0
        self.block_hits = 0
        self.query_seconds = 0.0
        self._query = self._graph_query

    def _graph_query(
        self, a: int, b: int, occupied: int
    ) -> tuple[bool, tuple[int, ...] | None, int, int]:
        q = self.graph.query(a, b, occupied)
        return bool(q.ok), q.walk, int(q.touched), int(q.blockers)

    # ------------------------------------------------------------------ queries + caches
    def clear(
        self, a: int, b: int, occupied: int, use_blockers: bool = True, remember: bool = True
    ) -> tuple[int, tuple[int, ...] | None] | None:
        """``(touched, walk)`` of a walk for a disc from ``a`` to ``b`` avoiding ``occupied``.

        ``None`` when the region graph has none.  ``occupied`` must not contain ``a``.
        Answers from the path dictionary and (``use_blockers``) the blocking-set cache when
        they decide the query; otherwise asks the graph and caches its answer.
        """
        key = a * self._np + b
        oks = self._ok.get(key)
        if oks is not None:
            for hit in oks:
                if not hit[0] & occupied:
                    self.path_hits += 1
                    return hit
        if use_blockers:
            fails = self._fail.get(key)
            if fails is not None:
                for blockers in fails:
                    if blockers & occupied == blockers:
                        self.block_hits += 1
                        return None
        t0 = time.perf_counter()
        ok, walk, touched, blockers = self._query(a, b, occupied)
        self.query_seconds += time.perf_counter() - t0
        self.queries += 1
        if ok:
            hit = (touched, None if walk is None else tuple(walk))
            if not remember:
                return hit
            if oks is None:
                self._ok[key] = [hit]
            else:
                oks.insert(0, hit)
                del oks[self.max_cached :]
            return hit
        if use_blockers:
            fails = self._fail.setdefault(key, [])
            fails.insert(0, blockers & occupied)
            del fails[self.max_cached :]
        return None

    def clear_pair(
        self, a: int, b: int, occupied: int, p: int
    ) -> tuple[int, tuple[int, ...] | None] | None:
        """:meth:`clear` for a pairwise test (pose ``p`` added): its own small walk cache."""
        key = (a * self._np + b) * self._np + p
        hits = self._ok_pair.get(key)
        if hits is not None:
            for hit in hits:
                if not hit[0] & occupied:
                    self.path_hits += 1
                    return hit
        hit = self.clear(a, b, occupied, remember=False)
        if hit is not None:
            if hits is None:
                self._ok_pair[key] = [hit]
            else:
                hits.insert(0, hit)
                del hits[self.max_pair_cached :]
        return hit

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

        See the module docstring for the parameters and the result.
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
            # a cheap plain dive first: most easy instances fall to it without any analysis
            dive_budget = n if budget < 0 else min(n, budget)
            dive = self._directed(cur, self.goals, routes, deadline, False, blockers=True)
            try:
                d_res, _ = next(dive)
                while d_res.nodes < dive_budget:
                    next(dive)
            except StopIteration as stop:  # solved, exhausted (plain DFS is complete) or timeout
                stop.value.stats["dive"] = True
                return stop.value
            else:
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
            suffix = _SuffixLayers(self, cur, self.goals, deadline, movers, "suffix")
            prefix = _SuffixLayers(self, self.goals, cur, deadline, movers, "prefix")
        fwd = self._directed(
            cur, self.goals, routes, deadline, prune, dead=None if suffix is None else suffix.dead
        )
        try:
            res, fin = next(fwd)
        except StopIteration as stop:
            return stop.value
        bwd = None
        b_res: SearchResult | None = None
        infos = [x for x in (suffix, prefix) if x is not None]

        def out(r: SearchResult) -> SearchResult:
            for x in infos:
                stats = x.stats()
                r.stats.update(stats)
                r.nodes += stats[f"{x.name}_nodes"] - x.decided_nodes  # not counted twice
            return r

        while True:
            try:
                state = next(fwd)
            except StopIteration as stop:
                return out(stop.value)
            if (
                b_res is not None
                and meet
                and state is not None
                and state ^ movers in b_res._parents
            ):
                return out(self._meet(res, fin, b_res, state, state ^ movers))
            total = spent + res.nodes + (b_res.nodes if b_res is not None else 0)
            if 0 <= budget <= total:
                return out(fin("budget", nodes=total))
            warmup = n if self.backward_after is None else self.backward_after
            if suffix is not None and res.nodes >= warmup and suffix.due(res.nodes):
                decided = suffix.step()
                if decided is not None:
                    done = self._from_backward(res, fin, decided)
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
                bwd = self._directed(
                    self.goals,
                    cur,
                    back_routes,
                    deadline,
                    prune,
                    dead=None if prefix is None else prefix.dead,
                )
                try:
                    b_res, _ = next(bwd)
                except StopIteration as stop:
                    b_res = stop.value
                    bwd = None
                    done = self._from_backward(res, fin, b_res)
                    if done is not None:
                        return out(done)
                    bidir = False
            if bwd is not None:
                try:
                    state = next(bwd)
                except StopIteration as stop:
                    bwd = None
                    done = self._from_backward(res, fin, stop.value)
                    if done is not None:
                        return out(done)
                    bidir = False  # backward timed out: the forward search reports it
                else:
                    if meet and state is not None and state ^ movers in res._parents:
                        meet_res = self._meet(res, fin, b_res, state ^ movers, state)  # type: ignore[arg-type]
                        return out(meet_res)

    @staticmethod
    def _meet(
        res: SearchResult, fin: Any, back: SearchResult, f_state: int, b_state: int
    ) -> SearchResult:
        """A plan through an arrangement both searches reached."""
        tail = [
            Move(m.obj, m.dst, m.src, None if m.walk is None else tuple(reversed(m.walk)))
            for m in reversed(back.moves_to(b_state))
        ]
        res.moves = res.moves_to(f_state) + tail
        return fin("solved", nodes=res.nodes + back.nodes, direction="both")

    def _from_backward(
        self, res: SearchResult, fin: Any, back: SearchResult
    ) -> SearchResult | None:
        """The forward result decided by a finished backward search (``None``: not decided)."""
        nodes = res.nodes + back.nodes
        if back.status == "solved":
            res.moves = [
                Move(m.obj, m.dst, m.src, None if m.walk is None else tuple(reversed(m.walk)))
                for m in reversed(back.moves or [])
            ]
            return fin("solved", nodes=nodes, direction="backward")
        if back.status == "exhausted":
            reason = f"backward search from the goals: {back.reason}"
            return fin("exhausted", reason, nodes=nodes, direction="backward")
        return None

    def _directed(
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
    ) -> Iterator[Any]:
        """The DFS from ``cur`` to ``targets`` as a generator: first yields ``(result, finish)``,
        then ``None`` after every expansion; returns the final :class:`SearchResult`.

        ``max_depth``: states with that many events done are not expanded (a search that left
        one unexpanded ends with status ``"depth"``, not ``"exhausted"``).  ``alive`` collects
        every reached state not proved dead, mapped to its number of events done.  ``dead``:
        a sound test, applied to every reached state before it is expanded (rule 7).
        """
        n = self.n

        # ---- events: object o's last event is id o, its earlier ones get ids n, n+1, ...
        route_of: list[tuple[int, ...]] = []
        event_ids: list[list[int]] = []  # event_ids[o][k-1] = id of o's k-th event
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
            event_ids.append(ids)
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
        full = (1 << n_events) - 1
        pred = [0] * n_events
        for o in range(n):
            ids = event_ids[o]
            for k in range(1, len(ids)):
                pred[ids[k]] |= pred[ids[k - 1]] | (1 << ids[k - 1])

        result = SearchResult(
            status="exhausted",
            moves=None,
            nodes=0,
            current=cur,
            _routes=tuple(route_of),
            _event_obj=tuple(ev_obj),
            _event_rank=tuple(ev_rank),
            _root=root,
        )
        q0, h0, b0, t0 = self.queries, self.path_hits, self.block_hits, time.perf_counter()
        parents: dict[int, tuple[int, Move] | None] = {root: None}
        result._parents = parents

        def finish(
            status: str, reason: str = "", nodes: int | None = None, direction: str = "forward"
        ) -> SearchResult:
            result.status = status
            result.reason = reason
            if nodes is not None:
                result.nodes = nodes
            result.stats = {
                "queries": self.queries - q0,
                "path_cache_hits": self.path_hits - h0,
                "blocker_cache_hits": self.block_hits - b0,
                "reached": len(parents),
                "events": n_events - root.bit_count(),
                "seconds": time.perf_counter() - t0,
                "direction": direction,
            }
            return result

        occ0 = 0
        for p in cur:
            occ0 |= 1 << p
        if root == full:
            result.moves = []
            return finish("solved")
        yield result, finish

        # ---- root: precedences (rule 1), then the fixed point of rule 2 (pruning only)
        order = [e for e in range(n_events) if not (root >> e) & 1]
        prop: _Propagator | None = None
        node_data: tuple[list[int], list[int], list[int], list[int]] | None = None
        if prune:
            prop = _Propagator(self, route_of, event_ids, src, dst, pred, deadline)
            # the root analysis depends on the routes alone: the searches of rule 7 and the
            # backward search of rule 5 share it (a few entries kept, oldest dropped first)
            key = tuple(route_of)
            cached = self._roots.get(key)
            if cached is None:
                try:
                    node_data = prop.root(root)
                except _Dead as err:
                    cached = (str(err), None, 0, [], [])
                except _Timeout:
                    return finish("timeout")
                else:
                    order = prop.move_order(order, node_data)
                    cached = ("", node_data, prop.last_ok, list(prop.root_touched), order)
                self._roots[key] = cached
                while len(self._roots) > _MAX_ROOTS:
                    del self._roots[next(iter(self._roots))]
            reason, node_data, prop.last_ok, touched, order = cached
            if node_data is None:
                return finish("exhausted", reason)
            prop.root_touched = list(touched)
            order = list(order)

        # ---- the DFS
        dynamic_order = prune
        waiting_first = self.waiting_first
        use_blockers = prune if blockers is None else blockers
        clear = self.clear
        at = deadline.at
        static_pred = pred

        # stack frames: [state, occupied, node data (pruning), candidates, index]
        rank = {e: i for i, e in enumerate(order)}
        own = [0] * n_events  # events of the same object as e
        for o in range(n):
            m = 0
            for x in event_ids[o]:
                m |= 1 << x
            for x in event_ids[o]:
                own[x] = m

        def candidates(state: int, pr: list[int], data: Any = None) -> list[int]:
            cands = [e for e in order if not (state >> e) & 1 and not pr[e] & ~state]
            if data is None or len(cands) <= 1 or not dynamic_order:
                return cands
            # rule 4 along the search: fewest remaining walks through the destination, most
            # through the source, most other discs' events waiting for this one
            tm = data[3]
            undone = full & ~state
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

            key = {}
            for e in cands:
                b, a = dst[e], src[e]
                score = through(b) - through(a)
                for f in bits(own[e] & undone):  # a disc's own walks do not count
                    t = tm[f]
                    score -= ((t >> b) & 1) - ((t >> a) & 1)
                if waiting_first:
                    score -= (data[1][e] & ~own[e]).bit_count()
                key[e] = (score, rank[e])
            cands.sort(key=key.__getitem__)
            return cands

        root_pred = node_data[0] if node_data is not None else static_pred
        stack: list[list[Any]] = [
            [root, occ0, node_data, candidates(root, root_pred, node_data), 0]
        ]
        nodes = 1
        result.nodes = 1
        cut = False
        if alive is not None:
            alive[0] = 0
        while stack:
            if time.perf_counter() >= at:
                result.nodes = nodes
                return finish("timeout")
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
            hit = clear(a, b, occ_wo, use_blockers)
            if hit is None:
                continue
            parents[child] = (state, Move(ev_obj[e], a, b, hit[1]))
            if child == full:
                result.moves = result.moves_to(full)
                result.nodes = nodes
                return finish("solved")
            yield child
            if dead is not None and dead(child):
                continue
            child_data = None
            if prop is not None:
                try:
                    child_data = prop.advance(child, e, data)  # type: ignore[arg-type]
                except _Dead:
                    continue
                except _Timeout:
                    result.nodes = nodes
                    return finish("timeout")
            if max_depth is not None:
                depth = (child & ~root).bit_count()
                if alive is not None:
                    alive[child & ~root] = depth
                if depth >= max_depth:
                    cut = True
                    continue
            nodes += 1
            result.nodes = nodes
            child_pred = child_data[0] if child_data is not None else static_pred
            cands = candidates(child, child_pred, child_data)
            stack.append([child, occ_wo | (1 << b), child_data, cands, 0])
        result.nodes = nodes
        if cut:
            return finish("depth", f"every state with {max_depth} moves done reached")
        return finish("exhausted", "search space exhausted")


class _Timeout(Exception):
    pass


class _SuffixLayers:
    """Rule 7: every set of discs that can make the last ``k`` moves, ``k = 2, 4, ...``.

    For the search from ``start`` to ``end``: a search from ``end`` back towards ``start``
    limited to ``k`` moves is stepped alongside (see :meth:`due`).  When it finishes,
    its alive states of depth ``k`` become the layer used by :meth:`dead`, and the next one
    (``k + 2``) starts; a layer larger than ``search.max_layer`` stops the deepening.  A
    bounded search that cut no state off decides the problem itself (:meth:`step` returns
    it).  ``name`` prefixes the statistics: ``"suffix"`` filters the forward search (last
    moves), ``"prefix"`` the backward one (the first moves of a plan are its last backward).
    """

    def __init__(
        self,
        search: MonotoneSearch,
        start: Sequence[int],
        end: Sequence[int],
        deadline: Deadline,
        movers: int,
        name: str = "suffix",
    ) -> None:
        self.s = search
        self.start = tuple(start)
        self.end = tuple(end)
        self.name = name
        self.deadline = deadline
        self.movers = movers
        self.k = 0  # depth of the installed layer (0: none yet)
        self.layer: list[int] = []
        self._holds: list[int] = []
        self._all = 0
        self.alive: dict[int, int] = {0: 0}
        self.nodes = 0  # backward expansions spent
        self.pruned = 0  # forward states found dead
        self.decided_nodes = 0  # expansions of the bounded search that decided the problem
        self._gen: Iterator[Any] | None = None
        self._next_alive: dict[int, int] = {}
        self._start(2)

    def _start(self, k: int) -> None:
        if k > self.movers.bit_count():
            self._gen = None
            return
        self._next_k = k
        self._next_alive = {}
        self._gen = self.s._directed(
            self.end, self.start, {}, self.deadline, True, max_depth=k, alive=self._next_alive
        )
        self._res: SearchResult | None = None

    def spent(self) -> int:
        """Expansions of the bounded searches so far (the running one included)."""
        running = self._res.nodes if self._gen is not None and self._res is not None else 0
        return self.nodes + running

    def due(self, main_nodes: int) -> bool:
        """Whether to step now: at ``4 / layer_slowdown`` of the pace of the search it filters
        once its layers have pruned states there, ``1 / layer_slowdown`` before."""
        if self._gen is None:
            return False
        return self.spent() * self.s.layer_slowdown // (4 if self.pruned else 1) <= main_nodes

    def step(self) -> SearchResult | None:
        """One bounded expansion; the bounded search's result when it decides the problem."""
        if self._gen is None:
            return None
        try:
            out = next(self._gen)
        except StopIteration as stop:
            res: SearchResult = stop.value
            self._gen = None
            self.nodes += res.nodes
            if res.status != "depth":  # solved, exhausted with nothing cut off, or timeout
                self.decided_nodes = res.nodes  # already in the result's own count
                return res
            k = self._next_k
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
            if len(self.layer) <= self.s.max_layer:
                self._start(k + 2)
            return None
        if isinstance(out, tuple):  # the first yield: (result, finish)
            self._res = out[0]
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


class _Dead(Exception):
    """A rule proved that no plan exists from the current state (the message says which)."""


class _Propagator:
    """Rules 1-3 kept to a fixed point along the DFS, incrementally.

    Per search node it keeps four lists indexed by event: ``pred``/``succ`` (bit masks of the
    events forced before / after, transitively closed), ``cert`` (poses certainly held by
    other discs when the event happens: discs at their final pose, discs whose interval at
    that time the precedences fix) and ``tmask`` (union of the ``touched`` masks of the walks
    that last proved the event's query and its pairwise tests; while no new certain pose
    falls on it, nothing about the event can have changed).  A child copies the lists,
    applies its move and re-runs rule 2 only for the events whose ``cert`` gained a pose on
    their ``tmask``.  Any contradiction (a cycle, a failed query) raises :class:`_Dead`.
    """

    def __init__(
        self,
        search: MonotoneSearch,
        route_of: list[tuple[int, ...]],
        event_ids: list[list[int]],
        src: list[int],
        dst: list[int],
        pred: list[int],
        deadline: Deadline,
    ) -> None:
        self.s = search
        self.route_of = route_of
        self.event_ids = event_ids
        self.src = src
        self.dst = dst
        self.pred0 = pred
        self.n_events = len(src)
        self.at = deadline.at
        self.obj_mask = [sum(1 << e for e in ids) for ids in event_ids]
        self.n_ev = [len(ids) for ids in event_ids]
        self.ev_obj = [0] * self.n_events
        self.ev_rank = [0] * self.n_events
        for o, ids in enumerate(event_ids):
            for k, e in enumerate(ids, start=1):
                self.ev_obj[e] = o
                self.ev_rank[e] = k
        # holders[p]: (object, interval) pairs whose pose is p
        self.holders: dict[int, list[tuple[int, int]]] = {}
        for o, r in enumerate(route_of):
            for k, p in enumerate(r):
                self.holders.setdefault(p, []).append((o, k))
        self.held_mask = 0
        for p in self.holders:
            self.held_mask |= 1 << p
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
            raise _Dead(f"move {x} would have to precede move {y}, which is done")
        if (pred[y] >> x) & 1:
            return
        if x == y or (pred[x] >> y) & 1:
            raise _Dead(f"precedence cycle through moves {x} and {y}")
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
            raise _Dead(f"object {j} has no interval left for move {z}")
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
            raise _Dead(
                f"objects {o} and {j} would have to hold overlapping poses "
                f"{self.route_of[o][k]} and {self.route_of[j][m]} at once"
            )
        self.add(ids_o[k], ids_j[m - 1])

    def _overlaps(self) -> None:
        """Rule 1: forced orders of overlapping intervals."""
        overlap = self.s._overlap
        route_of = self.route_of
        for o, r in enumerate(route_of):
            last_o = len(r) - 1
            for k, p in enumerate(r):
                for q in bits(overlap[p] & self.held_mask):
                    for j, m in self.holders[q]:
                        if j <= o:
                            continue
                        last_j = len(route_of[j]) - 1
                        a_first = k == 0 or m == last_j  # o's interval goes first
                        b_first = m == 0 or k == last_o  # j's interval goes first
                        if a_first and b_first:
                            raise _Dead(
                                f"objects {o} and {j} would have to hold overlapping poses "
                                f"{p} and {q} at once"
                            )
                        if a_first:
                            self._precede_interval(o, k, j, m)
                        elif b_first:
                            self._precede_interval(j, m, o, k)

    def _process(self, e: int) -> None:
        """Rule 3 (the event's query with the certain poses) and rule 2 for event ``e``."""
        s = self.s
        o, a, b = self.ev_obj[e], self.src[e], self.dst[e]
        base = self.cert[e]
        if (base >> a) & 1:
            raise _Dead(f"pose {a} is certainly taken by another disc when object {o} leaves it")
        hit = s.clear(a, b, base)
        if hit is None:
            raise _Dead(
                f"object {o} cannot move from pose {a} to pose {b} even with only the discs "
                "certain at that time in place"
            )
        touched = hit[0]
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
                    test = s.clear_pair(a, b, base | (1 << p), p)
                    failed = test is None
                    if not failed:
                        tmask |= test[0]  # type: ignore[index]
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
                raise _Timeout
            e = queue.pop()
            self.inq &= ~(1 << e)
            if not (self.state >> e) & 1:
                self._process(e)

    # ------------------------------------------------------------------ entry points
    def root(self, state: int) -> tuple[list[int], list[int], list[int], list[int]]:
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
                    raise _Dead(f"object {j} has no interval left for move {e}")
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
            if self.s.clear(a, b, finals & ~(1 << b) & ~(1 << a)) is not None:
                self.last_ok |= 1 << e
        if not self.last_ok & ~state:
            raise _Dead("no disc can make the last move with all the others in place")
        return self.pred, self.succ, self.cert, self.tmask

    def advance(
        self, child: int, e: int, data: tuple[list[int], list[int], list[int], list[int]]
    ) -> tuple[list[int], list[int], list[int], list[int]]:
        """The node data of ``child`` = parent + event ``e``; raises :class:`_Dead`."""
        self.state = child
        self.pred = list(data[0])
        self.succ = list(data[1])
        self.cert = cert = list(data[2])
        self.tmask = tmask = list(data[3])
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
            raise _Dead("no disc left that can make the last move")
        return self.pred, self.succ, cert, tmask

    def move_order(
        self, events: list[int], data: tuple[list[int], list[int], list[int], list[int]]
    ) -> list[int]:
        """Rule 4: fewest other paths blocked by the destination, most freed by the source."""
        touched = self.root_touched
        # count[p]: walks through pose p, per object (a disc's own walks do not count)
        count: dict[int, int] = {}
        own: list[dict[int, int]] = [{} for _ in self.route_of]
        for f in events:
            mine = own[self.ev_obj[f]]
            for p in bits(touched[f]):
                count[p] = count.get(p, 0) + 1
                mine[p] = mine.get(p, 0) + 1
        score = {}
        for e in events:
            a, b = self.src[e], self.dst[e]
            mine = own[self.ev_obj[e]]
            blocks = count.get(b, 0) - mine.get(b, 0)
            frees = count.get(a, 0) - mine.get(a, 0)
            score[e] = (blocks - frees, data[0][e].bit_count(), e)
        return sorted(events, key=score.__getitem__)
