"""``fmrs``: fast monotone rearrangement (Krontiris and Bekris): one path per disc, then sort.

Each disc gets one minimum-constraint walk (:func:`~rearrange.planners.mcr.min_constraint_walk`:
fewest other starts and goals entered).  Its walk entering disc ``j``'s start forces ``j`` to
move first; entering ``j``'s goal forces ``j`` to move later.  A topological order of this
dependency graph is a valid monotone plan (each walk is clear when its disc moves).  A cycle
ends the run as ``infeasible`` for this planner only: other walks might break the cycle, so
``fmrs`` is incomplete and may miss monotone solutions (the paper's observation).
"""

from __future__ import annotations

from dataclasses import dataclass
from graphlib import CycleError, TopologicalSorter
from typing import TYPE_CHECKING

from rearrange.bits import bits
from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.planners.dfs_dp import static_objects
from rearrange.planners.mcr import min_constraint_walk

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem


def dependencies(n: int, obj: int, touched: int) -> tuple[set[int], set[int]]:
    """``(before, after)``: discs that must move before / after ``obj`` for this walk."""
    before = {j for j in bits(touched & ((1 << n) - 1)) if j != obj}
    after = {p - n for p in bits(touched >> n << n) if p < 2 * n and p - n != obj}
    return before, after


def order_moves(
    n: int, walks: dict[int, tuple[tuple[int, ...], int]], problem: Problem
) -> list[Move] | None:
    """Moves in a topological order of the walks' dependency graph, ``None`` on a cycle."""
    ts: TopologicalSorter[int] = TopologicalSorter()
    for i, (_, touched) in walks.items():
        before, after = dependencies(n, i, touched)
        ts.add(i, *before)
        for j in after:
            ts.add(j, i)
    try:
        order = list(ts.static_order())
    except CycleError:
        return None
    return [
        Move(i, problem.start_pose(i), problem.goal_pose(i), walks[i][0])
        for i in order
        if i in walks
    ]


@register
class Fmrs(Planner):
    """One minimum-constraint walk per disc, then a topological sort of the dependencies."""

    name = "fmrs"
    summary = "fmRS: one minimum-constraint path per disc + topological sort (fast, incomplete)"
    capabilities = Capabilities(
        monotone_only=True,
        complete=False,
        optimal=True,
        notes=(
            "approximate: one greedy minimum-constraint walk per disc; a dependency cycle "
            "gives 'infeasible' for fmrs only (no proof), so it misses monotone solutions"
        ),
    )

    @dataclass
    class Options:
        pass

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        n = problem.n
        counted = problem.start_mask | problem.goal_mask
        walks: dict[int, tuple[tuple[int, ...], int]] = {}
        static = static_objects(problem)
        fixed = 0  # discs already on their goals never move: nobody may cross them
        for i in static:
            fixed |= (1 << problem.start_pose(i)) | (1 << problem.goal_pose(i))
        for i in range(n):
            if i in static:
                continue
            s, g = problem.start_pose(i), problem.goal_pose(i)
            own = (1 << s) | (1 << g)
            found = min_constraint_walk(
                graph, s, g, counted & ~own & ~fixed, forbidden=fixed, deadline=deadline
            )
            if found is None:
                return PlannerResult(
                    Status.INFEASIBLE,
                    stats={"nodes": i + 1},
                    message=f"object {i} has no walk to its goal in the region graph",
                )
            walks[i] = found
        moves = order_moves(n, walks, problem)
        stats = {
            "nodes": n,
            "constraints": sum((t & counted).bit_count() for _, t in walks.values()),
        }
        if moves is None:
            return PlannerResult(
                Status.INFEASIBLE,
                stats=stats,
                message="dependency graph of the chosen paths has a cycle (fmrs is incomplete)",
            )
        return PlannerResult(Status.SOLVED, moves=moves, stats=stats)
