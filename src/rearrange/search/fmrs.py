"""fmRS, fast monotone rearrangement: one minimum-constraint walk per disc, then a topological sort.

Each disc gets one minimum-constraint walk (:func:`~rearrange.search.walks.min_constraint_walk`:
fewest other starts and goals entered).  Its walk entering disc ``j``'s start forces ``j`` to
move first; entering ``j``'s goal forces ``j`` to move later.  A topological order of this
dependency graph is a valid monotone plan (each walk is clear when its disc moves).  A cycle
ends the search: other walks might break it, so fmRS is incomplete.

References
----------
A. Krontiris, K. E. Bekris, "Dealing with Difficult Instances of Object Rearrangement",
RSS 2015.
A. Krontiris, K. E. Bekris, "Efficiently Solving General Rearrangement Tasks: A Fast Extension
Primitive for an Incremental Sampling-Based Planner", ICRA 2016.
K. Hauser, "The Minimum Constraint Removal Problem with Three Robotics Applications", IJRR 2014.
"""

from __future__ import annotations

from collections.abc import Sequence
from graphlib import CycleError, TopologicalSorter
from typing import TYPE_CHECKING

from rearrange.bits import bits
from rearrange.problem import Move
from rearrange.radius_graphs import mover_graph
from rearrange.search.walks import min_constraint_walk

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph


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
            mover_graph(graph, i), arr[i], n + i, counted & ~own, forbidden=fixed, deadline=deadline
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
