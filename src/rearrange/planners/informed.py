"""The informed non-monotone search (the paper's Algorithm 3) over super nodes.

The search grows a tree of arrangements rooted at the start.  A *perturbation* ``P(o, b)``
parks disc ``o`` on buffer ``b``; the arrangement it produces roots a *super node*, the
arrangements reachable from it by monotone moves.  Expanding a super node means calling the
local planner EDFS_DP (:class:`~rearrange.planners.edfs_dp.RoutedSearch`) from its root with
one more perturbation: it finds, completely, any plan from the root in which that disc visits
that buffer once and every other disc goes straight to its goal.  As the paper argues,
launching from the root covers every member of the super node.

Choices, following the paper's sections on arrangement, object and buffer selection:

* **Which super node.** Fewest perturbations first, then most discs at their goals (counted
  after greedily moving every disc that can go straight to its goal: how close the super
  node comes to the goal).  Per super node the perturbations it can make *now* (``tier 0``)
  come before the ones that need other discs to move first (``tier 1``); with
  ``exhaust_level`` (the default) every choice of a level is tried before the next level, so
  the first plan found uses the fewest buffers the search space allows.
* **Which object.** Decreasing inner + outer dependency degree
  (:func:`~rearrange.planners.buffers.rank_objects`).
* **Which buffer.** The paper's ranking (:meth:`~rearrange.planners.buffers.BufferTable.rank`):
  clean reachable candidate buffers, starts of discs at goal, free goals; tier 1 holds the
  other candidate poses (occupied now, reachable later).
* **Fallback.** When every queued choice has been tried, a random arrangement reachable from a
  random tree node joins the tree (the paper's ``RandomNode``), keeping the search going; the
  search reports ``infeasible`` only when that finds nothing new either.

On a monotone instance the first call (plain DFS_DP from the start) returns the monotone plan,
so the informed search is as fast as ``dfs_dp`` there.  With ``optimize`` it keeps searching
for plans with fewer perturbations after the first one, until the space is exhausted or time
runs out, and lists each improvement in ``stats["improvements"]``.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.planners.buffers import rank_objects
from rearrange.planners.edfs_dp import RoutedSearch, transfers_and_buffers

if TYPE_CHECKING:
    from rearrange.problem import Problem

Arrangement = tuple[int, ...]
_SCAN = 2000  # reached states scanned for later perturbation points per failed search


@dataclass
class TreeNode:
    """An arrangement in the search tree: how it was reached and its super node."""

    positions: Arrangement
    parent: Arrangement | None
    moves: tuple[Move, ...]  # from the parent to here
    depth: int  # transfers from the start
    perturbations: int  # perturbations on the way from the start
    root: Arrangement  # the root of its super node


class SearchTree:
    """Arrangements reached so far, each with a parent pointer (a tree rooted at the start)."""

    def __init__(self, start: Arrangement) -> None:
        self.start = start
        self.nodes: dict[Arrangement, TreeNode] = {start: TreeNode(start, None, (), 0, 0, start)}
        self.order: list[Arrangement] = [start]  # insertion order, for seeded random picks

    def __contains__(self, key: Arrangement) -> bool:
        return key in self.nodes

    def __len__(self) -> int:
        return len(self.nodes)

    def add(
        self, parent: Arrangement, moves: list[Move], perturbation: bool, root: Arrangement | None
    ) -> Arrangement | None:
        """Add the arrangement ``moves`` lead to from ``parent``; ``None`` if already known.

        With ``perturbation`` it counts one more perturbation and roots a new super node;
        otherwise it joins ``root``'s super node (the parent's when ``root`` is ``None``).
        """
        base = self.nodes[parent]
        pos = list(parent)
        for m in moves:
            pos[m.obj] = m.dst
        key = tuple(pos)
        if key in self.nodes:
            return None
        node = TreeNode(
            key,
            parent,
            tuple(moves),
            base.depth + len(moves),
            base.perturbations + (1 if perturbation else 0),
            key if perturbation else (root or base.root),
        )
        self.nodes[key] = node
        self.order.append(key)
        return key

    def moves_to(self, key: Arrangement) -> list[Move]:
        """The moves from the start to ``key``."""
        chunks = []
        node = self.nodes[key]
        while node.parent is not None:
            chunks.append(node.moves)
            node = self.nodes[node.parent]
        return [m for chunk in reversed(chunks) for m in chunk]


def greedy_advance(search: RoutedSearch, positions: Arrangement) -> list[Move]:
    """Move discs straight to their goals while any can go; the moves made (maybe none).

    A cheap member of the super node with many discs at goal: used to rank super nodes and to
    find buffers that free up once those discs have moved.
    """
    n = search.n
    pos = list(positions)
    occ = 0
    for p in pos:
        occ |= 1 << p
    moves: list[Move] = []
    progress = True
    while progress:
        progress = False
        for o in range(n):
            a, b = pos[o], n + o
            if a == b:
                continue
            hit = search.core.clear(a, b, occ & ~(1 << a))
            if hit is not None:
                moves.append(Move(o, a, b, hit[1]))
                occ = (occ & ~(1 << a)) | (1 << b)
                pos[o] = b
                progress = True
    return moves


def at_goal(positions: Arrangement, n: int) -> int:
    """Number of discs at their goals."""
    return sum(1 for i, p in enumerate(positions) if p == n + i)


@dataclass(order=True)
class _Task:
    key: tuple[int, ...]
    node: Arrangement = field(compare=False)
    choices: list[tuple[int, int]] = field(compare=False)
    via: tuple[Move, ...] = field(compare=False, default=())


@dataclass
class InformedOptions:
    optimize: bool = False
    exhaust_level: bool = True
    roots_per_search: int = 3
    pruning: bool = True


class SuperNodeSearch:
    """The engine behind ``informed`` (and, with random choices, ``supernode_rrt``).

    Parameters
    ----------
    search
        The EDFS_DP local planner (one per problem; its caches are shared).
    rng
        Seeded generator for the random fallback.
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
        self.tree = SearchTree(tuple(range(self.n)))
        self.heap: list[_Task] = []
        self.seq = itertools.count()
        self.best: list[Move] | None = None
        self.best_perturbations = 1 << 30
        self.improvements: list[dict[str, Any]] = []
        self.expanded = 0
        self.fallbacks = 0
        self.expanded_nodes: set[Arrangement] = set()

    # ------------------------------------------------------------------ queueing
    def queue(self, key: Arrangement) -> None:
        """Queue the perturbations of the super node rooted at ``key`` (two tiers)."""
        node = self.tree.nodes[key]
        self.expanded_nodes.add(key)
        ahead = greedy_advance(self.search, key)
        member = list(key)
        for m in ahead:
            member[m.obj] = m.dst
        goals = at_goal(tuple(member), self.n)
        now: list[tuple[int, int]] = []
        later_reachable: list[tuple[int, int]] = []
        rest: list[tuple[int, int]] = []
        seen: set[tuple[int, int]] = set()
        for o in rank_objects(self.table, key):
            for b in self.table.rank(key, o, reachable_only=True):
                now.append((o, b))
                seen.add((o, b))
        if ahead:
            for o in rank_objects(self.table, tuple(member)):
                if member[o] != key[o]:
                    continue  # it reached its goal in the member
                for b in self.table.rank(tuple(member), o, reachable_only=True):
                    if (o, b) not in seen:
                        later_reachable.append((o, b))
                        seen.add((o, b))
        for o in rank_objects(self.table, key):
            for b in self.table.rank(key, o, reachable_only=False):
                if (o, b) not in seen:
                    rest.append((o, b))
                    seen.add((o, b))
        p = node.perturbations
        tier1 = p if self.opts.exhaust_level else p + 1
        seq = next(self.seq)
        heapq.heappush(self.heap, _Task((p, 0, -goals, seq), key, now + later_reachable, ahead))
        if rest:
            heapq.heappush(self.heap, _Task((tier1, 1, -goals, seq), key, rest, ahead))

    # ------------------------------------------------------------------ expansion
    def record(self, node: TreeNode, moves: list[Move], elapsed: float) -> None:
        """Keep a solution if it is better than the best so far."""
        full = self.tree.moves_to(node.positions) + list(moves)
        perturbations = transfers_and_buffers(full, self.n)[1]
        if self.best is None or len(full) < len(self.best):
            self.best = full
            self.best_perturbations = perturbations
            transfers, buffers = transfers_and_buffers(full, self.n)
            self.improvements.append(
                {"seconds": round(elapsed, 6), "transfers": transfers, "buffers_used": buffers}
            )

    def add_perturbation_nodes(self, node: TreeNode, o: int, b: int, res: Any, via) -> None:
        """Roots of new super nodes from a failed EDFS_DP call with ``P(o, b)``."""
        key = node.positions
        added = 0
        occ = self.table.occupied(key, o)
        hit = self.search.core.clear(key[o], b, occ) if self.table.is_free(b, occ) else None
        if hit is not None:
            child = self.tree.add(key, [Move(o, key[o], b, hit[1])], True, None)
            if child is not None:
                self.queue(child)
                added += 1
        elif via:
            # b frees up once the greedy member is reached: perturb there
            member = list(key)
            for m in via:
                member[m.obj] = m.dst
            occ = self.table.occupied(member, o)
            if member[o] == key[o] and self.table.is_free(b, occ):
                hit = self.search.core.clear(member[o], b, occ)
                if hit is not None:
                    mkey = self.tree.add(key, list(via), False, None) or tuple(member)
                    if mkey in self.tree:
                        child = self.tree.add(mkey, [Move(o, member[o], b, hit[1])], True, None)
                        if child is not None:
                            self.queue(child)
                            added += 1
        if added >= self.opts.roots_per_search or len(res) <= 1:
            return
        # arrangements the search reached with o on b: later perturbation points
        found = []
        for state in res.states()[:_SCAN]:
            arr = res.arrangement(state)
            if arr[o] == b:
                found.append((at_goal(arr, self.n), state))
        found.sort(key=lambda t: -t[0])
        for _, state in found[: self.opts.roots_per_search - added]:
            moves = res.moves_to(state)
            child = self.tree.add(key, moves, True, None)
            if child is not None:
                self.queue(child)

    def fallback(self, deadline: Deadline) -> bool:
        """Add a random arrangement reachable from a random tree node; ``False`` if none."""
        order = self.tree.order
        for _ in range(8):
            deadline.check()
            key = order[int(self.rng.integers(len(order)))]
            res = self.search.core.search(
                key, None, deadline=deadline, max_nodes=256, pruning=False
            )
            if res.status == "timeout":
                raise DeadlineExceeded
            states = [s for s in res.states() if res.arrangement(s) not in self.tree]
            if not states:
                continue
            state = states[int(self.rng.integers(len(states)))]
            child = self.tree.add(key, res.moves_to(state), False, None)
            if child is not None:
                self.fallbacks += 1
                self.queue(child)
                return True
        # no luck at random: try every unexpanded-looking node in order (exhaustive)
        for key in order:
            deadline.check()
            res = self.search.core.search(key, None, deadline=deadline, pruning=False)
            if res.status == "timeout":
                raise DeadlineExceeded
            for s in res.states():
                arr = res.arrangement(s)
                if arr not in self.tree:
                    child = self.tree.add(key, res.moves_to(s), False, None)
                    if child is not None:
                        self.fallbacks += 1
                        self.queue(child)
                        return True
        return False

    def run(self, deadline: Deadline) -> bool:
        """Search until solved (or, with ``optimize``, until no improvement is possible).

        Returns ``True`` when the search space was exhausted.  Raises ``DeadlineExceeded``.
        """
        start = self.tree.start
        res = self.search.run(start, None, deadline)
        if res.solved:
            self.record(self.tree.nodes[start], list(res.moves or []), deadline.elapsed())
            return True
        self.queue(start)
        while True:
            while self.heap:
                task = heapq.heappop(self.heap)
                node = self.tree.nodes[task.node]
                if node.perturbations + 1 >= self.best_perturbations:
                    continue  # cannot beat the best plan
                self.expanded += 1
                for o, b in task.choices:
                    deadline.check()
                    res = self.search.run(node.positions, {o: (b,)}, deadline)
                    if res.solved:
                        self.record(node, list(res.moves or []), deadline.elapsed())
                        if not self.opts.optimize:
                            return False
                        break  # other choices here give the same count
                    self.add_perturbation_nodes(node, o, b, res, task.via)
            if self.best is not None or not self.fallback(deadline):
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
        notes="fewest perturbations first over its candidate buffers; optimize=true keeps "
        "improving until time runs out",
    )
    Options = InformedOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        opts: InformedOptions = self.options
        try:
            search = RoutedSearch(problem, problem.graph(deadline), pruning=opts.pruning)
        except DeadlineExceeded:
            return PlannerResult(Status.TIMEOUT)
        engine = SuperNodeSearch(search, rng, opts)
        timed_out = False
        try:
            exhausted = engine.run(deadline)
        except DeadlineExceeded:
            timed_out, exhausted = True, False
        stats = search.stats() | {
            "tree_nodes": len(engine.tree),
            "expansions": engine.expanded,
            "fallbacks": engine.fallbacks,
            "improvements": engine.improvements,
        }
        if engine.best is None:
            if timed_out:
                return PlannerResult(Status.TIMEOUT, stats=stats)
            return PlannerResult(Status.INFEASIBLE, stats=stats, message="search space exhausted")
        stats["exhausted"] = exhausted
        status = Status.TIMEOUT if timed_out else Status.SOLVED
        return PlannerResult(status, moves=engine.best, stats=stats)
