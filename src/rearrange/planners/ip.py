"""``ip``: choose one walk per disc so that the dependency graph is acyclic (OR-Tools CP-SAT).

Candidate walks come from :func:`~rearrange.search.walks.candidate_walks`: per disc up to
``candidates`` walks with different interference sets (the minimum-constraint walk, then
walks forbidding one more of the poses earlier walks touched).  The model has one Boolean
per (disc, walk) with exactly one chosen per disc, and an integer position per disc with all
positions different; choosing a walk that enters disc ``j``'s start forces ``j`` earlier,
one that enters ``j``'s goal forces ``j`` later.  A solution's positions give the order.

What it misses: only the enumerated walks are considered, so a monotone plan that needs an
interference set outside them (more than ``candidates`` classes, or ones the forbid-one-pose
enumeration never reaches) is not found; ``infeasible`` is then no proof (the paper's IP
solver pre-computed every path class instead, which did not scale past 10 discs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.search.walks import candidate_walks, dependencies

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
        notes=(
            "incomplete: only up to `candidates` walks per disc (forbid-one-pose enumeration); "
            "'infeasible' means no order exists over those walks"
        ),
    )

    @dataclass
    class Options:
        candidates: int = 8
        workers: int = 1

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        from ortools.sat.python import cp_model

        graph = problem.graph(deadline)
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
            limit = max(1, int(self.options.candidates))
            cands[i] = candidate_walks(
                graph, s, g, counted & ~own & ~fixed, limit, deadline, forbidden=fixed
            )
            if not cands[i]:
                return PlannerResult(
                    Status.INFEASIBLE,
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
        remaining = deadline.remaining()
        solver.parameters.max_time_in_seconds = max(0.01, min(remaining, 1e6))
        solver.parameters.num_workers = max(1, int(self.options.workers))
        solver.parameters.random_seed = int(rng.integers(0, 2**31 - 1))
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
            return PlannerResult(Status.SOLVED, moves=moves, stats=stats)
        if status == cp_model.INFEASIBLE:
            return PlannerResult(
                Status.INFEASIBLE,
                stats=stats,
                message="no acyclic choice among the candidate walks (ip is incomplete)",
            )
        return PlannerResult(Status.TIMEOUT, stats=stats, message="CP-SAT reached the time limit")
