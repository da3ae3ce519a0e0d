"""The arrangement tree: RRT-like growth over concrete arrangements with a monotone local planner.

Each iteration picks a tree node (uniformly, or with probability ``greedy`` one with the most
discs at goal), perturbs a disc that is not at its goal onto a buffer it can reach, and asks
the local planner (DFS_DP, mRS or fmRS from any arrangement) for a monotone plan from the new
arrangement to the goal.  The new arrangement, and up to :data:`REACHED_KEPT` arrangements
the local planner reached on the way, join the tree.  :class:`TreeGrower` runs one iteration
per :meth:`~TreeGrower.step`, so the informed search interleaves it with its own queue.

References
----------
S. M. LaValle, "Rapidly-exploring random trees: A new tool for path planning", TR 98-11,
Iowa State University, 1998.
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021 (the
RRT(mRS), RRT(fmRS) and RRT(DFS_DP) baselines).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.problem import Move
from rearrange.radius_graphs import reachable_poses
from rearrange.search.fmrs import fmrs_moves
from rearrange.search.mrs import backtrack_orders
from rearrange.search.routed import Arrangement, RoutedSearch

#: A local planner: ``(arrangement, deadline) -> (moves to the goal | None, reached)`` where
#: ``reached`` lists arrangements it reached from ``arrangement``, each with the moves there.
LocalPlanner = Callable[
    [Arrangement, Deadline], tuple[list[Move] | None, list[tuple[Arrangement, list[Move]]]]
]

REACHED_KEPT = 16  # arrangements of a failed local search added to the tree


class ArrangementTree:
    """Arrangements reached so far, each with its parent and the moves from it."""

    def __init__(self, start: Arrangement) -> None:
        self.parent: dict[Arrangement, tuple[Arrangement, tuple[Move, ...]] | None] = {start: None}
        self.order: list[Arrangement] = [start]

    def __len__(self) -> int:
        return len(self.order)

    def add(self, parent: Arrangement, moves: list[Move]) -> Arrangement | None:
        """Add where ``moves`` lead from ``parent``; ``None`` when it was already known."""
        pos = list(parent)
        for m in moves:
            pos[m.obj] = m.dst
        key = tuple(pos)
        if key in self.parent:
            return None
        self.parent[key] = (parent, tuple(moves))
        self.order.append(key)
        return key

    def moves_to(self, key: Arrangement) -> list[Move]:
        chunks = []
        link = self.parent[key]
        while link is not None:
            key, moves = link
            chunks.append(moves)
            link = self.parent[key]
        return [m for chunk in reversed(chunks) for m in chunk]


def dfs_dp_local(search: RoutedSearch) -> LocalPlanner:
    """DFS_DP (the monotone core) as a local planner."""

    def local(arr: Arrangement, deadline: Deadline):
        res = search.run(arr, None, deadline)
        if res.solved:
            return list(res.moves or []), []
        reached = []
        for state in res.states()[1 : REACHED_KEPT + 1]:
            reached.append((res.arrangement(state), res.moves_to(state)))
        return None, reached

    return local


def mrs_local(search: RoutedSearch) -> LocalPlanner:
    """mRS (:func:`rearrange.search.mrs.backtrack_orders`) from any arrangement, sharing the
    core's path dictionary."""
    goals = [search.n + i for i in range(search.n)]
    clear = search.core.clear

    def local(arr: Arrangement, deadline: Deadline):
        moves, reached = backtrack_orders(clear, arr, goals, deadline, keep_reached=REACHED_KEPT)
        search.searches += 1
        return (moves, []) if moves is not None else (None, reached)

    return local


def fmrs_local(search: RoutedSearch) -> LocalPlanner:
    """fmRS (:func:`rearrange.search.fmrs.fmrs_moves`) from any arrangement."""

    def local(arr: Arrangement, deadline: Deadline):
        search.searches += 1
        return fmrs_moves(search.graph, arr, deadline)[0], []

    return local


def random_perturbation(
    search: RoutedSearch, arr: Arrangement, rng: np.random.Generator
) -> Move | None:
    """A random disc not at goal moved to a random free pose it can reach now, if any."""
    n = search.n
    table = search.table
    todo = [o for o in range(n) if arr[o] != n + o]
    for k in rng.permutation(len(todo)):
        o = todo[int(k)]
        occ = table.occupied(arr, o)
        reach = reachable_poses(search.graph, arr[o], occ, o)
        cands = [
            p
            for p in range(search.problem.n_poses)
            if p != arr[o] and p != n + o and (reach >> p) & 1 and table.is_free(p, occ)
        ]
        if not cands:
            continue
        b = cands[int(rng.integers(len(cands)))]
        hit = search.core.clear(arr[o], b, occ, obj=o)
        if hit is not None:
            return Move(o, arr[o], b, hit[1])
    return None


Perturb = Callable[[RoutedSearch, Arrangement, np.random.Generator], "Move | None"]


class TreeGrower:
    """The RRT-like loop, one iteration per :meth:`step` (so other searches can interleave).

    ``perturb`` picks the perturbation at a node (default: uniformly random); the informed
    search plugs in its ranking.
    """

    def __init__(
        self,
        search: RoutedSearch,
        local: LocalPlanner,
        rng: np.random.Generator,
        perturb: Perturb = random_perturbation,
        greedy: float = 0.0,
        advance: Callable[[Arrangement], list[Move]] | None = None,
        max_nodes: int = 100_000,
    ) -> None:
        self.search = search
        self.local = local
        self.rng = rng
        self.perturb = perturb
        self.greedy = greedy
        self.advance = advance
        self.max_nodes = max_nodes
        self.tree = ArrangementTree(search.start)
        self.iterations = 0
        self.started = False
        # tree nodes by the number of discs at goal (for the greedy choice of a node)
        self.by_goals: dict[int, list[Arrangement]] = {}
        self._index(search.start)

    def _index(self, arr: Arrangement) -> None:
        n = self.search.n
        k = sum(1 for i, p in enumerate(arr) if p == n + i)
        self.by_goals.setdefault(k, []).append(arr)

    def _add(self, parent: Arrangement, moves: list[Move]) -> Arrangement | None:
        if len(self.tree) >= self.max_nodes:
            return None  # a bounded tree: memory, and the time to free it, stay bounded
        key = self.tree.add(parent, moves)
        if key is not None:
            self._index(key)
        return key

    def pick(self) -> Arrangement:
        """A tree node: with probability ``greedy`` one with the most discs at goal."""
        rng = self.rng
        if self.greedy > 0 and rng.random() < self.greedy:
            top = self.by_goals[max(self.by_goals)]
            return top[int(rng.integers(len(top)))]
        order = self.tree.order
        return order[int(rng.integers(len(order)))]

    def stats(self) -> dict[str, Any]:
        return {"tree_nodes": len(self.tree), "iterations": self.iterations}

    def step(self, deadline: Deadline) -> list[Move] | None:
        """One iteration; the plan from the start when the local planner connects."""
        tree = self.tree
        if not self.started:
            self.started = True
            start = self.search.start
            moves, reached = self.local(start, deadline)
            if moves is not None:
                return moves
            for _arr, path in reached:
                self._add(start, path)
            return None
        deadline.check()
        self.iterations += 1
        node = self.pick()
        move = self.perturb(self.search, node, self.rng)
        if move is None:
            return None
        child = self._add(node, [move])
        if child is None:
            return None
        moves, reached = self.local(child, deadline)
        if moves is not None:
            return tree.moves_to(child) + moves
        for _arr, path in reached:
            self._add(child, path)
        if self.advance is not None:  # and the discs that can go straight home now
            more = self.advance(child)
            if more:
                self._add(child, more)
        return None


def grow_tree(
    search: RoutedSearch, local: LocalPlanner, deadline: Deadline, rng: np.random.Generator
) -> tuple[list[Move] | None, dict[str, Any]]:
    """The RRT-like loop; returns the plan (or ``None`` on timeout) and statistics."""
    grower = TreeGrower(search, local, rng)
    try:
        while True:
            moves = grower.step(deadline)
            if moves is not None:
                return moves, grower.stats()
    except DeadlineExceeded:
        return None, grower.stats()


#: The local planners the RRT baselines can use, by name.
LOCAL_PLANNERS: dict[str, Callable[[RoutedSearch], LocalPlanner]] = {
    "dfs_dp": dfs_dp_local,
    "mrs": mrs_local,
    "fmrs": fmrs_local,
}
