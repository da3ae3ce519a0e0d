"""``fmrs``: fast monotone rearrangement (Krontiris and Bekris): one path per disc, then sort.

Each disc gets one minimum-constraint walk (:func:`~rearrange.search.walks.min_constraint_walk`:
fewest other starts and goals entered).  Its walk entering disc ``j``'s start forces ``j`` to
move first; entering ``j``'s goal forces ``j`` to move later.  A topological order of this
dependency graph is a valid monotone plan (each walk is clear when its disc moves).  A cycle
ends the run as ``infeasible`` for this planner only: other walks might break the cycle, so
``fmrs`` is incomplete and may miss monotone solutions (the paper's observation).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from graphlib import CycleError, TopologicalSorter
from typing import TYPE_CHECKING

from rearrange.bits import bits
from rearrange.planners.base import Capabilities, Move, Planner, PlannerResult, Status, register
from rearrange.search.walks import min_constraint_walk

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.problem import Problem


def fmrs_moves(
    graph: RegionGraph, arr: Sequence[int], deadline: Deadline | None = None
) -> tuple[list[Move] | None, str]:
    """fmRS from the arrangement ``arr`` (``arr[i]``: disc ``i``'s pose; goals ``n + i``).

    One minimum-constraint walk per disc not at its goal; a walk entering the pose another
    disc stands on makes that disc move first, one entering another disc's goal makes that
    disc move later; discs already at their goals are never crossed.  Returns the moves in a
    topological order, or ``None`` and the reason (no walk, or a dependency cycle).
    """
    n = len(arr)
    todo = [i for i in range(n) if arr[i] != n + i]
    holder = {arr[i]: i for i in todo}
    fixed = 0
    counted = 0
    for i in range(n):
        if arr[i] == n + i:
            fixed |= 1 << arr[i]
        else:
            counted |= (1 << arr[i]) | (1 << (n + i))
    ts: TopologicalSorter[int] = TopologicalSorter()
    walks = {}
    for i in todo:
        here = 1 << arr[i]
        own = here | (1 << (n + i))  # not a cost (every walk ends there); a holder still counts
        found = min_constraint_walk(
            graph, arr[i], n + i, counted & ~own, forbidden=fixed, deadline=deadline
        )
        if found is None:
            return None, f"object {i} has no walk to its goal in the region graph"
        walk, touched = found
        walks[i] = walk
        ts.add(i)
        for p in bits(touched & counted & ~here):
            if p in holder and holder[p] != i:
                ts.add(i, holder[p])  # the disc standing there (even on i's goal) first
            j = p - n
            if 0 <= j < n and j != i and arr[j] != p:
                ts.add(j, i)  # the disc whose goal it crosses moves later
    try:
        order = list(ts.static_order())
    except CycleError:
        return None, "dependency graph of the chosen paths has a cycle (fmrs is incomplete)"
    return [Move(i, arr[i], n + i, walks[i]) for i in order], ""


@register
class Fmrs(Planner):
    """One minimum-constraint walk per disc, then a topological sort of the dependencies."""

    name = "fmrs"
    summary = "fmRS: one minimum-constraint path per disc + topological sort (fast, incomplete)"
    capabilities = Capabilities(
        monotone_only=True,
        complete=False,
        optimal=True,
        notes=(
            "approximate: one greedy minimum-constraint walk per disc; a dependency cycle "
            "gives 'infeasible' for fmrs only (no proof), so it misses monotone solutions"
        ),
    )

    @dataclass
    class Options:
        pass

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        graph = problem.graph(deadline)
        moves, reason = fmrs_moves(graph, problem.initial_arrangement(), deadline)
        stats = {"nodes": problem.n}
        if moves is None:
            return PlannerResult(Status.INFEASIBLE, stats=stats, message=reason)
        return PlannerResult(Status.SOLVED, moves=moves, stats=stats)
