"""``fmrs``: fast monotone rearrangement (Krontiris and Bekris): one path per disc, then sort.

A thin planner around :func:`~rearrange.search.fmrs.fmrs_moves` from the starts.  A
dependency cycle among the chosen walks ends the run as ``infeasible`` for this planner only:
other walks might break the cycle, so ``fmrs`` is incomplete and may miss monotone solutions
(the paper's observation).

References
----------
A. Krontiris, K. E. Bekris, "Dealing with Difficult Instances of Object Rearrangement",
RSS 2015.
A. Krontiris, K. E. Bekris, "Efficiently Solving General Rearrangement Tasks: A Fast Extension
Primitive for an Incremental Sampling-Based Planner", ICRA 2016.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.fmrs import fmrs_moves

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem


@register
class Fmrs(Planner):
    """One minimum-constraint walk per disc, then a topological sort of the dependencies."""

    name = "fmrs"
    summary = "fmRS: one minimum-constraint path per disc + topological sort (fast, incomplete)"
    capabilities = Capabilities(
        monotone_only=True,
        complete=False,
        optimal=True,
        mixed_radii=True,
        notes=(
            "approximate: one greedy minimum-constraint walk per disc; a dependency cycle "
            "gives 'infeasible' for fmrs only (no proof), so it misses monotone solutions"
        ),
    )

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        moves, reason = fmrs_moves(graph, problem.initial_arrangement(), deadline)
        stats = {"nodes": problem.n}
        if moves is None:
            return PlannerResult(Status.INFEASIBLE, stats=stats, message=reason)
        return PlannerResult(Status.SOLVED, moves=moves, stats=stats)
