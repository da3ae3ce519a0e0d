"""``informed``: the paper's informed search over super nodes (Algorithm 3), the default planner.

A thin planner around :class:`~rearrange.search.informed.SuperNodeSearch` (the super nodes,
their order, the object and buffer choices and the dive are described there), with EDFS_DP
(:class:`~rearrange.search.routed.RoutedSearch`) as its local planner.  ``infeasible`` is
reported only when every super node up to ``max_perturbations`` has been expanded with every
choice, the dive is off and the hand-over below is off; time running out gives ``timeout``
with the best plan so far attached.

Dense instances
---------------
When the candidate buffers do not suffice (at density 0.3 most discs cannot move at the start
and few sampled buffers are where a disc must make room), the search hands over to
:mod:`~rearrange.planners.clearing`, which chooses parking spots anywhere in free space as it
goes: after ``clearing_after`` local searches without a plan, a work budget that gives the
same answer on any machine; or, when the time limit is short, after ``clearing_share`` of it
but at most ``clearing_cap`` seconds; or when the super nodes are exhausted.  Its plans use
many more buffers, so the informed search keeps the first share (the times this leaves each
kind of instance are in ``benchmarks/results/notes.md``).

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Literal

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.planners.clearing import clearing_plan
from rearrange.search.informed import SuperNodeSearch
from rearrange.search.options import option, options
from rearrange.search.routed import RoutedSearch

if TYPE_CHECKING:
    from rearrange.problem import Problem


@options
class InformedOptions:
    optimize: bool = option(False, "keep improving the plan while time remains")
    exhaust_level: bool = option(False, "try a level's random fallback before the next level")
    dive: Literal["tree", "routes", "off"] = option(
        "tree", "search for many-buffer plans: an arrangement tree, greedy routes, or none"
    )
    dive_after: int = option(1000, "local searches before the dive shares the time", ge=0)
    grace: float = option(
        2.0, "after a dive plan, go on for this many times the searches it took", ge=0, le=1e6
    )
    level_grace: float = option(
        0.25, "after a level-queue plan, go on for this many times the searches", ge=0, le=1e6
    )
    max_perturbations: int = option(
        32, "most perturbations of a plan searched for", ge=0, le=10_000
    )
    max_super_nodes: int = option(100_000, "most super nodes kept", ge=1, le=10_000_000)
    pruning: bool = option(True, "apply DFS_DP's pruning rules in the local searches")
    clearing_after: int = option(
        8000, "local searches without a plan before clearing takes over (0: never)", ge=0
    )
    clearing_share: float = option(
        0.4, "... or this share of the time limit, whichever comes first", ge=0, le=1
    )
    clearing_cap: float = option(10.0, "... but at most this many seconds", ge=0)


@register
class Informed(Planner):
    """The paper's informed search over super nodes with EDFS_DP as the local planner."""

    name = "informed"
    summary = "informed search over super nodes (paper's Algorithm 3), EDFS_DP local planner"
    capabilities = Capabilities(
        monotone_only=False,
        complete=False,
        optimal=False,
        notes="fewest perturbations first over the candidate buffers (up to "
        "max_perturbations); optimize=true keeps improving while time remains",
    )
    Options = InformedOptions

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        opts: InformedOptions = self.options
        # drawn first, so the hand-over's plan does not depend on how far the search got
        clearing_rng = rng.spawn(1)[0]
        search = RoutedSearch(problem, problem.graph(deadline), pruning=opts.pruning)
        engine = SuperNodeSearch(search, rng, opts)
        inner = deadline
        if math.isfinite(deadline.at):
            # keep time for freeing the search's memory and, when optimizing, for turning the
            # best plan into paths and checking it
            reserve = 0.05 + (0.05 + 0.01 * problem.n if opts.optimize else 0.0)
            inner = Deadline(
                deadline.at - min(0.5 * deadline.remaining(), reserve), deadline.started
            )
            if opts.clearing_after > 0:
                wait = min(opts.clearing_share * deadline.remaining(), opts.clearing_cap)
                inner = Deadline(min(inner.at, time.perf_counter() + wait), deadline.started)
        if opts.clearing_after > 0:
            search.max_searches = opts.clearing_after
        timed_out = False
        try:
            exhausted = engine.run(inner)
        except DeadlineExceeded:
            timed_out, exhausted = True, False
        stats = search.stats() | {
            "super_nodes": engine.super_nodes,
            "expansions": engine.expansions,
            "improvements": engine.improvements,
            "dive_tree_nodes": len(engine.grower.tree) if hasattr(engine, "grower") else 0,
            "exhausted": exhausted,
        }
        if engine.best is None and opts.clearing_after > 0 and not deadline.expired():
            del engine, search  # their caches are not needed any more
            t0 = time.perf_counter()
            res = clearing_plan(problem.instance, deadline, clearing_rng)
            res.stats = {
                **stats,
                **res.stats,
                "handed_over": "clearing",
                "clearing_seconds": time.perf_counter() - t0,
            }
            return res
        if engine.best is None:
            if timed_out:
                return PlannerResult(Status.TIMEOUT, stats=stats, message="time limit reached")
            return PlannerResult(
                Status.INFEASIBLE,
                stats=stats,
                message=f"no plan with at most {opts.max_perturbations} perturbations",
            )
        status = Status.TIMEOUT if timed_out else Status.SOLVED
        return PlannerResult(status, moves=engine.best, stats=stats)
