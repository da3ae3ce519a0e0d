"""``clearing``: greedy clearing for dense instances, parking discs anywhere in free space.

The engine is :mod:`rearrange.search.clearing` (what it does and why is told there); this
module is the plugin: its options, its capabilities, and the result in the planner interface.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search import clearing as engine
from rearrange.search.clearing import ClearingOptions, ClearingSearch

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.instance import Instance
    from rearrange.problem import Problem

__all__ = ["ClearingOptions", "ClearingPlanner", "ClearingSearch", "clearing_plan"]


def clearing_plan(
    instance: Instance,
    deadline: Deadline,
    rng: np.random.Generator,
    options: ClearingOptions | None = None,
) -> PlannerResult:
    """Run the clearing search; the result carries the problem with its parking spots."""
    found = engine.clearing_plan(instance, deadline, rng, options)
    if found.moves is None:
        return PlannerResult(Status.INFEASIBLE, stats=found.stats, message=found.message)
    return PlannerResult(Status.SOLVED, found.moves, stats=found.stats, problem=found.problem)


@register
class ClearingPlanner(Planner):
    """Greedy clearing with parking spots chosen in the free faces of each arrangement."""

    name = "clearing"
    summary = "dense instances: greedy clearing, buffers placed anywhere free (incomplete)"
    capabilities = Capabilities(
        monotone_only=False,
        complete=False,
        optimal=False,
        notes="buffers chosen during the search, not sampled; its infeasible is no proof",
        mixed_radii=True,
        candidate_buffers=False,
    )

    Options = ClearingOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        return clearing_plan(problem.instance, deadline, rng, self.options)
