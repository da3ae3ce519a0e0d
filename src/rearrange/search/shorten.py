"""Shorter plans: merge a disc's consecutive visits when the plan stays feasible.

Greedy planners that park discs (``clearing``) leave detours: a disc parked on spot ``a`` and
later moved on to ``b`` could often have gone to ``b`` at once.  :func:`shorten_moves` tries,
for each move of a disc, to send it straight to where that disc's *next* move takes it
(deleting the next move; a disc that would come back where it was loses both moves), and
keeps the change when every move of the plan still succeeds on the region graph with the
discs where the changed plan puts them.  Each accepted change removes at least one transfer;
it is repeated until no change is accepted or the deadline passes.  The region graph
decides each move exactly as for any planner (with discs of different sizes, the graph of the
moving disc's radius), so the result is a plan of the same kind and the pipeline realizes and
checks it as usual.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import TYPE_CHECKING

from rearrange.deadline import DeadlineExceeded
from rearrange.problem import Move
from rearrange.radius_graphs import query

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.radius_graphs import RadiusGraphs

__all__ = ["replay_ok", "shorten_moves"]


def _occupied(at: Sequence[int], obj: int) -> int:
    mask = 0
    for j, pose in enumerate(at):
        if j != obj:
            mask |= 1 << pose
    return mask


def replay_ok(
    graph: RegionGraph | RadiusGraphs, at: list[int], moves: Sequence[Move], deadline: Deadline
) -> bool:
    """Whether ``moves`` all succeed from the arrangement ``at`` (changed in place)."""
    for k, m in enumerate(moves):
        if not k % 64:
            deadline.check()
        if at[m.obj] != m.src or not query(graph, m.src, m.dst, _occupied(at, m.obj), m.obj).ok:
            return False
        at[m.obj] = m.dst
    return True


def shorten_moves(
    graph: RegionGraph | RadiusGraphs,
    start: Sequence[int],
    moves: Sequence[Move],
    deadline: Deadline,
) -> list[Move]:
    """``moves`` with detours merged (see the module docstring); never longer, still valid.

    Stops early, with what it has, when ``deadline`` passes.

    ``start[o]`` is the pose disc ``o`` stands on before the first move.  The walks the moves
    carried are dropped (the path finder searches afresh).
    """
    plan = [Move(m.obj, m.src, m.dst) for m in moves]
    # every change made before the deadline was checked: the plan is valid as it stands
    with contextlib.suppress(DeadlineExceeded):
        _shorten(graph, start, plan, deadline)
    return plan


def _shorten(
    graph: RegionGraph | RadiusGraphs, start: Sequence[int], plan: list[Move], deadline: Deadline
):
    # in a plan that replays, the moves after a merge see the arrangement they saw before:
    # only the merged window needs replaying (the same answers as replaying the rest too)
    window_only = replay_ok(graph, list(start), plan, deadline)
    improved = True
    while improved:
        improved = False
        at = list(start)
        k = 0
        while k < len(plan):
            deadline.check()
            m = plan[k]
            nxt = next((i for i in range(k + 1, len(plan)) if plan[i].obj == m.obj), None)
            if nxt is not None:
                merged = Move(m.obj, m.src, plan[nxt].dst)
                middle = plan[k + 1 : nxt]
                head = [] if merged.src == merged.dst else [merged]
                candidate = head + middle + plan[nxt + 1 :]
                replayed = head + middle if window_only else candidate
                if replay_ok(graph, list(at), replayed, deadline):
                    plan[k:] = candidate
                    improved = True
                    continue  # try the same place again: the disc may skip further
            at[m.obj] = m.dst
            k += 1
