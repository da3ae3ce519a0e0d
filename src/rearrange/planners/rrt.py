"""The paper's RRT-style baselines for non-monotone instances.

``rrt_mrs``, ``rrt_fmrs``, ``rrt_dfs_dp``
    Grow a tree over arrangements from the start (:class:`~rearrange.search.tree.TreeGrower`):
    each iteration picks a tree node at random, perturbs a random disc that is not at its
    goal onto a random buffer it can reach (a candidate buffer, or a start or goal nobody
    occupies), and asks the local planner (mRS, fmRS or DFS_DP) for a monotone plan from the
    new arrangement to the goal.  The first plan found is returned: these baselines look for
    feasibility, not quality, which is why they use more buffers than the informed search.
``supernode_rrt``
    The same growth over *super nodes* (:func:`~rearrange.search.supernodes.grow_super_nodes`):
    pick a super node at random, add a random perturbation (random disc, random candidate
    pose) and call EDFS_DP from its root; a failure adds the new super node.

None of them is exhaustive: they stop with ``timeout`` when no plan is found in time.  All
randomness comes from the planner's seeded generator.

References
----------
S. M. LaValle, "Rapidly-exploring random trees: A new tool for path planning", TR 98-11,
Iowa State University, 1998.
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021 (the
baselines RRT(mRS), RRT(fmRS), RRT(DFS_DP) and super-node RRT).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rearrange.planners.base import Capabilities, Planner, PlannerResult, Status, register
from rearrange.search.routed import RoutedSearch
from rearrange.search.supernodes import grow_super_nodes
from rearrange.search.tree import LOCAL_PLANNERS, grow_tree

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.problem import Move, Problem

_RRT_CAPS = Capabilities(
    monotone_only=False,
    complete=False,
    optimal=False,
    mixed_radii=True,
    notes="random tree over arrangements; never proves infeasibility (times out instead)",
)


def _result(moves: list[Move] | None, stats: dict[str, Any]) -> PlannerResult:
    if moves is None:
        return PlannerResult(Status.TIMEOUT, stats=stats, message="time limit reached")
    return PlannerResult(Status.SOLVED, moves=moves, stats=stats)


class _RrtBase(Planner):
    local_name: str = "dfs_dp"

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        search = RoutedSearch(problem, problem.graph(deadline))
        local = LOCAL_PLANNERS[self.local_name](search)
        moves, stats = grow_tree(search, local, deadline, rng)
        return _result(moves, search.stats() | stats)


@register
class RrtDfsDp(_RrtBase):
    """RRT-like search over arrangements with DFS_DP as the local planner."""

    name = "rrt_dfs_dp"
    summary = "RRT-like growth over arrangements, DFS_DP local planner (paper's baseline)"
    capabilities = _RRT_CAPS
    local_name = "dfs_dp"


@register
class RrtMrs(_RrtBase):
    """RRT-like search over arrangements with mRS as the local planner."""

    name = "rrt_mrs"
    summary = "RRT-like growth over arrangements, mRS local planner (paper's baseline)"
    capabilities = _RRT_CAPS
    local_name = "mrs"


@register
class RrtFmrs(_RrtBase):
    """RRT-like search over arrangements with fmRS as the local planner."""

    name = "rrt_fmrs"
    summary = "RRT-like growth over arrangements, fmRS local planner (paper's baseline)"
    capabilities = _RRT_CAPS
    local_name = "fmrs"


@register
class SuperNodeRrt(Planner):
    """Random super node, random perturbation, EDFS_DP from its root (paper's baseline)."""

    name = "supernode_rrt"
    summary = "random super node + random perturbation, EDFS_DP local planner (paper's baseline)"
    capabilities = _RRT_CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        search = RoutedSearch(problem, problem.graph(deadline))
        moves, stats = grow_super_nodes(search, deadline, rng)
        return _result(moves, search.stats() | stats)
