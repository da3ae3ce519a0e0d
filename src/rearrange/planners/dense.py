"""``dense``: plans for dense instances (density 0.3-0.4) moving each disc about once or twice.

The engine is :mod:`rearrange.search.dense`: an arrival order from the walk dependencies
chosen with CP-SAT (fewest discs parked), executed with parking spots chosen lazily in the
free faces of the current arrangement (more of them on full shelves), forward and backward;
an attempt that gets stuck is finished by a bidirectional tree over arrangements; every plan
is then shortened and polished (:mod:`rearrange.search.dense.polish`).  Options are
:class:`~rearrange.search.dense.driver.DenseOptions` (validated when the planner is made).
The search is incomplete: it never reports ``infeasible``, only ``timeout`` without a plan.
Discs of different sizes: every move is decided in the region graph of the moving disc's
radius (see :mod:`rearrange.search.dense.driver`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.planners.base import (
    Capabilities,
    Planner,
    PlannerResult,
    Status,
    register,
)
from rearrange.search.dense import DenseOptions, dense_plan

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem

__all__ = ["DensePlanner"]


@register
class DensePlanner(Planner):
    """Order from the dependency structure, buffers allocated lazily, both directions."""

    name = "dense"
    summary = "dense instances: CP-SAT arrival order, lazy parking spots, forward + backward"
    capabilities = Capabilities(
        monotone_only=False,
        complete=False,
        optimal=False,
        notes="buffers chosen during the search, not sampled; never reports infeasible",
        candidate_buffers=False,
        reports_infeasible=False,
        mixed_radii=True,
    )
    Options = DenseOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        found = dense_plan(problem.instance, deadline, rng, self.options)
        if found.moves is None:
            return PlannerResult(Status.TIMEOUT, stats=found.stats, message=found.message)
        return PlannerResult(Status.SOLVED, found.moves, stats=found.stats, problem=found.problem)
