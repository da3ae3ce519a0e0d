"""An integer program over candidate walks: one walk per disc, an acyclic order (OR-Tools CP-SAT).

Candidate walks come from :func:`~rearrange.search.walks.candidate_walks`: per disc up to
``candidates`` walks with different interference sets (the minimum-constraint walk, then
walks forbidding one more of the poses earlier walks touched).  The model has one Boolean
per (disc, walk) with exactly one chosen per disc, and an integer position per disc with all
positions different; choosing a walk that enters disc ``j``'s start forces ``j`` earlier,
one that enters ``j``'s goal forces ``j`` later.  A solution's positions give the order.

Only the enumerated walks are considered, so a monotone plan that needs an interference set
outside them is not found: ``infeasible`` is then no proof.

References
----------
S. D. Han, N. M. Stiffler, A. Krontiris, K. E. Bekris, J. Yu, "Complexity Results and Fast
Methods for Optimal Tabletop Rearrangement with Overhand Grasps", IJRR 2018.
L. Perron, F. Didier, "CP-SAT", OR-Tools, Google.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from rearrange.problem import Move
from rearrange.radius_graphs import mover_graph
from rearrange.search.walks import candidate_walks, dependencies

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.problem import Problem


@dataclass
class OrderOutcome:
    """How the model ended: ``solved`` (with the moves), ``infeasible`` or ``timeout``."""

    status: Literal["solved", "infeasible", "timeout"]
    moves: list[Move] | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    message: str = ""


def acyclic_walk_order(
    problem: Problem,
    graph: RegionGraph,
    deadline: Deadline,
    *,
    candidates: int,
    workers: int,
    seed: int,
) -> OrderOutcome:
    """Choose one of up to ``candidates`` walks per disc and an order that respects them all.

    CP-SAT runs with ``workers`` threads and ``seed`` within the deadline's remaining time.
    """
    from ortools.sat.python import cp_model

    n = problem.n
    counted = problem.start_mask | problem.goal_mask
    static = problem.static_objects()
    fixed = 0
    for i in static:
        fixed |= (1 << problem.start_pose(i)) | (1 << problem.goal_pose(i))
    movers = [i for i in range(n) if i not in static]
    cands: dict[int, list[tuple[tuple[int, ...], int]]] = {}
    for i in movers:
        s, g = problem.start_pose(i), problem.goal_pose(i)
        own = (1 << s) | (1 << g)
        cands[i] = candidate_walks(
            mover_graph(graph, i),
            s,
            g,
            counted & ~own & ~fixed,
            max(1, candidates),
            deadline,
            forbidden=fixed,
        )
        if not cands[i]:
            return OrderOutcome(
                "infeasible",
                stats={"nodes": 0},
                message=f"object {i} has no walk to its goal in the region graph",
            )
    deadline.check()
    model = cp_model.CpModel()
    pos = {i: model.NewIntVar(0, max(0, len(movers) - 1), f"t{i}") for i in movers}
    if len(movers) > 1:
        model.AddAllDifferent(list(pos.values()))
    choice: dict[tuple[int, int], object] = {}
    for i in movers:
        xs = []
        for c, (_, touched) in enumerate(cands[i]):
            x = model.NewBoolVar(f"x{i}_{c}")
            xs.append(x)
            choice[i, c] = x
            before, after = dependencies(n, i, touched)
            for j in before:
                if j in pos:
                    model.Add(pos[j] < pos[i]).OnlyEnforceIf(x)
            for j in after:
                if j in pos:
                    model.Add(pos[i] < pos[j]).OnlyEnforceIf(x)
        model.AddExactlyOne(xs)
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = max(0.01, min(deadline.remaining(), 1e6))
    solver.parameters.num_workers = max(1, workers)
    solver.parameters.random_seed = seed
    status = solver.Solve(model)
    stats = {
        "nodes": int(solver.NumBranches()),
        "candidates": sum(len(v) for v in cands.values()),
        "cp_status": solver.StatusName(status),
    }
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        order = sorted(movers, key=lambda i: solver.Value(pos[i]))
        moves = []
        for i in order:
            c = next(c for c in range(len(cands[i])) if solver.Value(choice[i, c]))
            moves.append(Move(i, problem.start_pose(i), problem.goal_pose(i), cands[i][c][0]))
        return OrderOutcome("solved", moves=moves, stats=stats)
    if status == cp_model.INFEASIBLE:
        return OrderOutcome(
            "infeasible",
            stats=stats,
            message="no acyclic choice among the candidate walks (ip is incomplete)",
        )
    return OrderOutcome("timeout", stats=stats, message="CP-SAT reached the time limit")
