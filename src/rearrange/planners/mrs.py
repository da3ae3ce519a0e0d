"""``mrs``: the monotone rearrangement solver of Stilman et al., backtracking over orders.

A thin planner around :func:`~rearrange.search.mrs.backtrack_orders` from the starts, with
the path dictionary of :class:`~rearrange.search.dfs_dp.MonotoneSearch` as its walk query (a
cached walk is reused while still clear).  It never merges two orders that reach the same
set of discs at goal (``O(n!)``), which is the point of the comparison in the paper; it is
complete over the region graph: ``infeasible`` proves that no monotone plan exists.

References
----------
M. Stilman, J.-U. Schamburek, J. Kuffner, T. Asfour, "Manipulation Planning Among Movable
Obstacles", ICRA 2007.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.deadline import DeadlineExceeded
from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.dfs_dp import MonotoneSearch
from rearrange.search.mrs import backtrack_orders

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
        mixed_radii=True,
        notes="complete over the region graph but O(n!) in the worst case",
    )

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        goals = [problem.goal_pose(i) for i in range(problem.n)]
        cache = MonotoneSearch(graph, goals, pruning=False)  # its path dictionary only
        stats: dict[str, int] = {"nodes": 1}
        try:
            moves, _ = backtrack_orders(
                cache.clear, problem.initial_arrangement(), goals, deadline, stats=stats
            )
        except DeadlineExceeded:
            moves, status = None, Status.TIMEOUT
        else:
            status = Status.SOLVED if moves is not None else Status.INFEASIBLE
        stats |= {"queries": cache.queries, "path_cache_hits": cache.path_hits}
        message = "every order of moves was tried" if status == Status.INFEASIBLE else ""
        return PlannerResult(status, moves=moves, stats=stats, message=message)
