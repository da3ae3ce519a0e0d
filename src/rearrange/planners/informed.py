"""The informed non-monotone search (the paper's Algorithm 3) over super nodes.

A *perturbation* ``P(o, b)`` parks disc ``o`` on buffer ``b``.  The arrangement it produces
roots a *super node*: every arrangement reachable from it by monotone moves.  Expanding a
super node calls the local planner EDFS_DP (:class:`~rearrange.planners.edfs_dp.RoutedSearch`)
from its root with one more perturbation; EDFS_DP decides completely whether a plan exists in
which that disc visits that buffer once (at whatever moment suits) and every other disc goes
straight to its goal.  As the paper argues, launching from the root covers every member of the
super node, so only roots are expanded.

Super nodes as pending routes
-----------------------------
A super node is stored as its root arrangement (the start) plus the perturbations made so far,
kept as *pending routes* of the local planner (``{o: (b,)}``) rather than executed at one fixed
moment.  The root arrangement the paper draws (disc ``o`` just parked on ``b``) is then every
arrangement in which ``o`` has reached ``b``, whenever that happens: a search from the pending
routes explores everything a search from any one such perturbation node would, and more (it
also finds plans that must move other discs before ``o`` can be parked).  Each failed call
with ``P(o, b)`` creates the super node with that perturbation added.

Choices (the paper's sections on arrangement, object and buffer selection)
--------------------------------------------------------------------------
* **Which super node.** Fewest perturbations first; among equals, the one whose greedy
  execution (every disc moved towards its next route pose while it can go) brings most discs to
  their goals, "more similar to the goal arrangement".  With ``exhaust_level`` (default) every
  choice of a level is tried before any super node of the next level, so the first plan found
  uses the fewest buffers this search space allows.
* **Which object.** Discs on a dependency cycle (their goals and current poses block each
  other in a ring: one of them must be perturbed) first, then by decreasing inner + outer
  dependency degree (:func:`~rearrange.planners.buffers.rank_objects`).
* **Which buffer.** The paper's ranking (:meth:`~rearrange.planners.buffers.BufferTable.rank`),
  reachable ones only: clean candidate buffers, starts of discs at goal, free goals, judged at
  the root and at its greedy execution (where more starts and goals are free).  A choice's
  rank is the sum of its object's and its buffer's rank, so the best buffers of several
  objects come before the poor buffers of the first one.
* **Fallback.** Every other candidate pose of every disc (occupied now, free later) comes
  after the informed choices of the same level, in a seeded random order: the paper's random
  expansion, which keeps the search exhaustive.  ``infeasible`` is reported only when every
  super node up to ``max_perturbations`` has been expanded with every choice.

On a monotone instance the first call (plain DFS_DP from the start) returns the monotone plan,
so the informed search is as fast as ``dfs_dp`` there.  With ``optimize`` the search goes on
after the first plan while a plan with fewer transfers is possible and time remains, and lists
every improvement in ``stats["improvements"]``; time running out then gives ``timeout`` with the
best plan attached.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.planners.buffers import BufferTable, rank_objects
from rearrange.planners.edfs_dp import RoutedSearch, transfers_and_buffers

if TYPE_CHECKING:
    from rearrange.problem import Problem

Arrangement = tuple[int, ...]
RouteKey = tuple[tuple[int, tuple[int, ...]], ...]  # sorted (object, buffer poses) pairs


def route_dict(key: RouteKey) -> dict[int, tuple[int, ...]]:
    return dict(key)


def add_visit(key: RouteKey, obj: int, pose: int) -> RouteKey:
    """The routes ``key`` with one more buffer visit ``pose`` appended to ``obj``'s route."""
    routes = dict(key)
    routes[obj] = (*routes.get(obj, ()), pose)
    return tuple(sorted(routes.items()))


def greedy_execution(
    search: RoutedSearch, root: Arrangement, routes: dict[int, tuple[int, ...]]
) -> Arrangement:
    """Move discs to their next route pose (buffer, then goal) while any can go.

    A cheap member of the super node: how close it gets to the goal ranks super nodes, and the
    starts and goals it frees are buffer candidates.  Path queries go through the core's caches.
    """
    n = search.n
    pos = list(root)
    todo = [[*routes.get(o, ()), n + o] for o in range(n)]
    for o in range(n):
        while todo[o] and todo[o][0] == pos[o]:
            todo[o].pop(0)
    occ = 0
    for p in pos:
        occ |= 1 << p
    clear = search.core.clear
    progress = True
    while progress:
        progress = False
        for o in range(n):
            if not todo[o]:
                continue
            a, b = pos[o], todo[o][0]
            if (occ >> b) & 1:
                continue
            if clear(a, b, occ & ~(1 << a)) is not None:
                occ = (occ & ~(1 << a)) | (1 << b)
                pos[o] = b
                todo[o].pop(0)
                progress = True
    return tuple(pos)


def at_goal(positions: Arrangement, n: int) -> int:
    """Number of discs at their goals."""
    return sum(1 for i, p in enumerate(positions) if p == n + i)


def cycle_objects(table: BufferTable, positions: Arrangement) -> int:
    """Mask of the discs on a dependency cycle among the discs not at goal.

    Disc ``j`` depends on ``i`` when ``i``'s current pose overlaps ``j``'s goal (``i`` must
    leave first).  A disc on a cycle of these dependencies cannot go straight to its goal in
    any plan without some disc of the cycle being parked elsewhere first.
    """
    n = table.n
    todo = [i for i in range(n) if positions[i] != n + i]
    where = {positions[i]: i for i in todo}
    succ: dict[int, list[int]] = {}
    for j in todo:
        succ[j] = [where[p] for p in _bits(table.overlap[n + j]) if p in where and where[p] != j]
    # Tarjan's strongly connected components (iterative)
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    stack: list[int] = []
    on: set[int] = set()
    out = 0
    counter = 0
    for v0 in todo:
        if v0 in index:
            continue
        work = [(v0, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on.add(v)
            if i < len(succ[v]):
                work.append((v, i + 1))
                w = succ[v][i]
                if w not in index:
                    work.append((w, 0))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    for w in comp:
                        out |= 1 << w
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return out


def _bits(mask: int) -> list[int]:
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def ranked_objects(table: BufferTable, positions: Arrangement) -> list[int]:
    """Discs not at goal: those on dependency cycles first, then by dependency degree."""
    ring = cycle_objects(table, positions)
    objs = rank_objects(table, positions)
    return [o for o in objs if (ring >> o) & 1] + [o for o in objs if not (ring >> o) & 1]


@dataclass
class SuperNode:
    """A super node: its root arrangement and the perturbations made on the way there."""

    root: Arrangement
    routes: RouteKey
    level: int  # perturbations (buffer visits) so far
    member: Arrangement  # its greedy execution


@dataclass(order=True)
class _Task:
    key: tuple[int, ...]
    node: SuperNode = field(compare=False)
    tier: int = field(compare=False)


@dataclass
class InformedOptions:
    optimize: bool = False
    exhaust_level: bool = True
    max_perturbations: int = 4
    pruning: bool = True


class SuperNodeSearch:
    """The engine of ``informed``: super nodes in a priority queue, EDFS_DP to expand them.

    Parameters
    ----------
    search
        The EDFS_DP local planner (one per problem; its caches are shared by all calls).
    rng
        Seeded generator for the random part of the choices.
    options
        :class:`InformedOptions`.
    """

    def __init__(
        self, search: RoutedSearch, rng: np.random.Generator, options: InformedOptions
    ) -> None:
        self.search = search
        self.rng = rng
        self.opts = options
        self.n = search.n
        self.table = search.table
        self.start: Arrangement = tuple(range(self.n))
        self.heap: list[_Task] = []
        self.seq = itertools.count()
        self.seen: set[RouteKey] = set()
        self.best: list[Move] | None = None
        self.improvements: list[dict[str, Any]] = []
        self.super_nodes = 0
        self.expansions = 0

    # ------------------------------------------------------------------ queueing
    def queue(self, root: Arrangement, routes: RouteKey, level: int) -> None:
        """Create the super node ``(root, routes)`` and queue its two tiers of choices."""
        member = greedy_execution(self.search, root, route_dict(routes))
        node = SuperNode(root, routes, level, member)
        self.super_nodes += 1
        goals = at_goal(member, self.n)
        seq = next(self.seq)
        later = level if self.opts.exhaust_level else level + 1
        heapq.heappush(self.heap, _Task((level, 0, -goals, seq), node, 0))
        heapq.heappush(self.heap, _Task((later, 1, -goals, seq), node, 1))

    def choices(self, task: _Task) -> list[tuple[int, int]]:
        """The perturbations ``(o, b)`` of ``task``'s tier, best first.

        Tier 0: the buffers each disc reaches at the root, by the paper's ranking, then those
        it reaches in the greedy execution; ordered by object rank + buffer rank.  Tier 1:
        every other candidate pose of every disc, in a seeded random order.
        """
        node = task.node
        table = self.table
        root, member = node.root, node.member
        routes = route_dict(node.routes)
        objs = ranked_objects(table, root)
        informed: list[tuple[int, int, int, int]] = []
        seen: set[tuple[int, int]] = set()
        for i, o in enumerate(objs):
            j = 0
            for arr in (root, member) if member != root else (root,):
                if arr[o] != root[o] or (o in routes and arr is root):
                    continue  # o moved on in the member / its own route decides where it is
                for b in table.rank(arr, o, reachable_only=True):
                    if (o, b) not in seen:
                        seen.add((o, b))
                        informed.append((i + j, i, o, b))
                        j += 1
        informed.sort()
        if task.tier == 0:
            return [(o, b) for _, _, o, b in informed]
        rest = [
            (o, b)
            for o in range(self.n)
            for b in table.rank(root, o, reachable_only=False)
            if (o, b) not in seen and b != root[o]
        ]
        order = self.rng.permutation(len(rest))
        return [rest[k] for k in order]

    # ------------------------------------------------------------------ expansion
    def record(self, moves: list[Move], elapsed: float) -> None:
        """Keep a plan if it has fewer transfers than the best so far."""
        if self.best is None or len(moves) < len(self.best):
            self.best = list(moves)
            transfers, buffers = transfers_and_buffers(moves, self.n)
            self.improvements.append(
                {"seconds": round(elapsed, 6), "transfers": transfers, "buffers_used": buffers}
            )

    def bound(self) -> int:
        """Perturbation levels still worth expanding (fewer than the best plan's)."""
        cap = int(self.opts.max_perturbations)
        if self.best is not None:
            cap = min(cap, transfers_and_buffers(self.best, self.n)[1] - 1)
        return cap

    def run(self, deadline: Deadline) -> bool:
        """Search until solved (with ``optimize``: until nothing better is possible).

        Returns ``True`` when the search space was exhausted; raises ``DeadlineExceeded``.
        """
        res = self.search.run(self.start, None, deadline)
        if res.solved:
            self.record(list(res.moves or []), deadline.elapsed())
            return True
        self.seen.add(())
        self.queue(self.start, (), 0)
        while self.heap:
            task = heapq.heappop(self.heap)
            node = task.node
            if node.level >= self.bound():
                continue
            self.expansions += 1
            for o, b in self.choices(task):
                deadline.check()
                routes = add_visit(node.routes, o, b)
                if routes in self.seen:
                    continue
                self.seen.add(routes)
                res = self.search.run(node.root, route_dict(routes), deadline)
                if res.solved:
                    self.record(list(res.moves or []), deadline.elapsed())
                    if not self.opts.optimize:
                        return False
                    break  # every other choice here needs as many transfers
                if node.level + 1 < self.bound():
                    self.queue(node.root, routes, node.level + 1)
        return True


@register
class Informed(Planner):
    """The paper's informed search over super nodes with EDFS_DP as the local planner."""

    name = "informed"
    summary = "informed search over super nodes (paper's Algorithm 3), EDFS_DP local planner"
    capabilities = Capabilities(
        monotone_only=False,
        complete=False,
        optimal=False,
        notes="fewest perturbations first over the candidate buffers (up to "
        "max_perturbations); optimize=true keeps improving while time remains",
    )
    Options = InformedOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        opts: InformedOptions = self.options
        search = RoutedSearch(problem, problem.graph(deadline), pruning=opts.pruning)
        engine = SuperNodeSearch(search, rng, opts)
        timed_out = False
        try:
            exhausted = engine.run(deadline)
        except DeadlineExceeded:
            timed_out, exhausted = True, False
        stats = search.stats() | {
            "super_nodes": engine.super_nodes,
            "expansions": engine.expansions,
            "improvements": engine.improvements,
            "exhausted": exhausted,
        }
        if engine.best is None:
            if timed_out:
                return PlannerResult(Status.TIMEOUT, stats=stats, message="time limit reached")
            return PlannerResult(
                Status.INFEASIBLE,
                stats=stats,
                message=f"no plan with at most {opts.max_perturbations} perturbations",
            )
        status = Status.TIMEOUT if timed_out else Status.SOLVED
        return PlannerResult(status, moves=engine.best, stats=stats)
