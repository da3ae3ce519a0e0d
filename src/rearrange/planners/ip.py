"""``ip``: choose one walk per disc so that the dependency graph is acyclic (OR-Tools CP-SAT).

A thin planner around :func:`~rearrange.search.ip.acyclic_walk_order`: up to ``candidates``
walks per disc, one chosen each, with move positions that respect every dependency the
chosen walks create.  Only the enumerated walks are considered, so ``infeasible`` is no proof
(the paper's IP solver pre-computed every path class instead, which did not scale past 10
discs).

References
----------
S. D. Han, N. M. Stiffler, A. Krontiris, K. E. Bekris, J. Yu, "Complexity Results and Fast
Methods for Optimal Tabletop Rearrangement with Overhand Grasps", IJRR 2018.
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.ip import acyclic_walk_order
from rearrange.search.options import option, options

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Problem


@register
class Ip(Planner):
    """CP-SAT over candidate walks and move positions."""

    name = "ip"
    summary = "IP: CP-SAT picks one candidate walk per disc with an acyclic dependency graph"
    capabilities = Capabilities(
        monotone_only=True,
        complete=False,
        optimal=True,
        mixed_radii=True,
        notes=(
            "incomplete: only up to `candidates` walks per disc (forbid-one-pose enumeration); "
            "'infeasible' means no order exists over those walks"
        ),
    )

    @options
    class Options:
        candidates: int = option(8, "candidate walks per disc", ge=1, le=10_000)
        workers: int = option(1, "CP-SAT worker threads", ge=1, le=256)

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        # OR-Tools takes seconds to load on a cold start: here, not inside plan()'s deadline
        import ortools.sat.python.cp_model  # noqa: F401

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        out = acyclic_walk_order(
            problem,
            problem.graph(deadline),
            deadline,
            candidates=self.options.candidates,
            workers=self.options.workers,
            seed=int(rng.integers(0, 2**31 - 1)),
        )
        return PlannerResult(
            Status(out.status), moves=out.moves, stats=out.stats, message=out.message
        )
