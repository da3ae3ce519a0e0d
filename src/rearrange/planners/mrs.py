"""``mrs``: the monotone rearrangement solver of Stilman et al., backtracking over orders.

Depth-first over *sequences* of moves: at each step try every disc not yet at its goal whose
walk to the goal is clear, recurse, and undo on failure.  Unlike DFS_DP it never merges two
orders that reach the same set of discs at goal, so it may visit a subset once per order
(``O(n!)``), which is the point of the comparison in the paper.  It shares the path
dictionary (a cached walk is reused while still clear) and is complete over the region
graph: ``infeasible`` proves that no monotone plan exists.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.planners.dfs_dp import initial_arrangement
from rearrange.planners.dp import MonotoneSearch

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem


@register
class Mrs(Planner):
    """Backtracking over the order of the moves, without merging equal subsets."""

    name = "mrs"
    summary = "mRS: backtracking over move orders, no subset merging (complete, exponential)"
    capabilities = Capabilities(
        monotone_only=True,
        complete=True,
        optimal=True,
        notes="complete over the region graph but O(n!) in the worst case",
    )

    @dataclass
    class Options:
        pass

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        n = problem.n
        goals = [problem.goal_pose(i) for i in range(n)]
        cache = MonotoneSearch(graph, goals, pruning=False)  # its path dictionary only
        pos = initial_arrangement(problem)
        occ = 0
        for p in pos:
            occ |= 1 << p
        todo = [i for i in range(n) if pos[i] != goals[i]]
        at = deadline.at
        nodes = 1
        # frames: (remaining objects, occupied, index of the next candidate)
        path: list[Move] = []
        stack: list[list] = [[todo, occ, 0]]
        while stack:
            if time.perf_counter() >= at:
                return PlannerResult(Status.TIMEOUT, stats={"nodes": nodes, **_counts(cache)})
            frame = stack[-1]
            remaining, occ, i = frame
            if not remaining:
                return PlannerResult(
                    Status.SOLVED, moves=list(path), stats={"nodes": nodes, **_counts(cache)}
                )
            if i >= len(remaining):
                stack.pop()
                if path:
                    path.pop()
                continue
            frame[2] = i + 1
            o = remaining[i]
            a, b = pos[o], goals[o]
            occ_wo = occ & ~(1 << a)
            hit = cache.clear(a, b, occ_wo, use_blockers=False)
            if hit is None:
                continue
            nodes += 1
            path.append(Move(o, a, b, hit[1]))
            stack.append([[x for x in remaining if x != o], occ_wo | (1 << b), 0])
        return PlannerResult(
            Status.INFEASIBLE,
            stats={"nodes": nodes, **_counts(cache)},
            message="every order of moves was tried",
        )


def _counts(cache: MonotoneSearch) -> dict[str, int]:
    return {"queries": cache.queries, "path_cache_hits": cache.path_hits}
