"""``dfs_dp``: the paper's DFS_DP monotone solver (complete over the region graph).

A thin planner around :class:`~rearrange.search.dfs_dp.MonotoneSearch` started from the starts:
``solved`` gives one move per disc; ``infeasible`` is a proof that the region graph admits no
monotone plan.  ``pruning = true`` (the default) applies the rules of
:mod:`rearrange.search.dfs_dp` (forced precedences, pairwise path tests, dead states, both
directions, suffix and prefix layers), each of which keeps the search complete;
``pruning = false`` runs the paper's plain algorithm (objects in index order, the path
dictionary only), so the paper's numbers can be reproduced beside ours.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021 (DFS_DP).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.dfs_dp import MonotoneSearch, SearchResult
from rearrange.search.options import option, options

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem

_STATUS = {
    "solved": Status.SOLVED,
    "exhausted": Status.INFEASIBLE,
    "timeout": Status.TIMEOUT,
    "budget": Status.TIMEOUT,
}


def search_result_to_planner_result(res: SearchResult) -> PlannerResult:
    """Map a :class:`SearchResult` to a :class:`PlannerResult` with the search's statistics."""
    stats = {"nodes": res.nodes, **res.stats}
    if res.reason:
        stats["reason"] = res.reason
    return PlannerResult(
        status=_STATUS[res.status],
        moves=list(res.moves) if res.moves is not None else None,
        stats=stats,
        message=res.reason,
    )


@register
class DfsDp(Planner):
    """DFS over the subsets of discs at their goals with a per-pair path dictionary."""

    name = "dfs_dp"
    summary = "DFS_DP: depth-first DP over subsets of discs at goal (monotone, complete)"
    capabilities = Capabilities(
        monotone_only=True,
        complete=True,
        optimal=True,
        mixed_radii=True,
        notes="complete over the region graph: 'infeasible' proves no monotone plan exists",
    )

    @options
    class Options:
        pruning: bool = option(True, "apply the pruning rules (false: the paper's plain DFS_DP)")

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        goals = [problem.goal_pose(i) for i in range(problem.n)]
        search = MonotoneSearch(graph, goals, pruning=self.options.pruning)
        if self.options.pruning:
            # cached walks per pair, walks per pairwise test, moves other discs wait for
            # first (rule 4): the settings that pay on large monotone instances (measured in
            # benchmarks/results/notes.md; the routed searches keep the core's defaults)
            search.max_cached = 16
            search.max_pair_cached = 4
            search.waiting_first = True
        res = search.search(problem.initial_arrangement(), deadline=deadline)
        return search_result_to_planner_result(res)
