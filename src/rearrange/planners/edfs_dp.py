"""``edfs_dp``: DFS_DP with discs routed through buffers (the paper's non-monotone local planner).

A thin planner around :func:`~rearrange.search.routed.fewest_routed`: it tries 0 buffers
(plain DFS_DP), then every single perturbation ``(o, b)`` (objects by dependency degree,
buffers by the paper's ranking, then every other candidate pose) and, with
``max_routed = k``, up to ``k`` perturbed discs: the first plan found uses the fewest
buffered discs among those choices.

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021 (EDFS_DP).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.deadline import DeadlineExceeded
from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.options import option, options
from rearrange.search.routed import RoutedSearch, fewest_routed

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem


@options
class EdfsOptions:
    max_routed: int = option(1, "most discs routed through one buffer each", ge=0, le=8)
    pruning: bool = option(True, "apply DFS_DP's pruning rules (false: the plain algorithm)")


@register
class EdfsDp(Planner):
    """DFS_DP with up to ``max_routed`` discs routed through one buffer each (EDFS_DP)."""

    name = "edfs_dp"
    summary = "DFS_DP extended with routed discs: fewest buffered discs (up to max_routed)"
    capabilities = Capabilities(
        monotone_only=False,
        complete=False,
        optimal=True,
        mixed_radii=True,
        notes="optimal over plans with at most max_routed discs buffered once each at the "
        "candidate poses; infeasible means none exists there",
    )
    Options = EdfsOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        opts: EdfsOptions = self.options
        search = RoutedSearch(problem, problem.graph(deadline), pruning=opts.pruning)
        try:
            out = fewest_routed(search, opts.max_routed, deadline)
        except DeadlineExceeded:
            return PlannerResult(Status.TIMEOUT, stats=search.stats())
        stats = search.stats() | {"choices_tried": out.tried}
        if out.moves is None:
            return PlannerResult(
                Status.INFEASIBLE,
                stats=stats,
                message=f"no plan with at most {opts.max_routed} buffered discs",
            )
        stats["routed"] = {str(o): list(r) for o, r in (out.routes or {}).items()}
        return PlannerResult(Status.SOLVED, moves=list(out.moves), stats=stats)
