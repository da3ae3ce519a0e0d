"""Corridors: rectangles too narrow for two discs to pass each other, decided exactly in 1-D.

In a rectangle whose height ``h`` is below ``2 (r_i + r_j)`` for every pair of discs, two
discs side by side would need a vertical gap of ``r_i + r_j`` and the corridor offers at most
``h - r_i - r_j < r_i + r_j``: no disc can pass another, so the order of the discs along the
corridor never changes.  (Likewise along the height when the width is that narrow.)  Hence

* if the goals' order along the corridor differs from the starts', **no plan exists** (a
  proof, not a search result);
* otherwise a plan moving every displaced disc once, straight to its goal, exists: the
  leftmost disc that must move left can always go (every disc to its left stands at its goal,
  or at a start left of a goal that lies left of its own goal), likewise the rightmost that
  must move right, so a greedy pass never gets stuck.  It moves each displaced disc once,
  the fewest transfers any plan can have.

A single disc in a rectangle less than ``4r`` deep is a corridor too (the order rule holds
trivially; a rectangle is convex).  A corridor exactly ``2r`` deep leaves a free space of
zero area, where the region graph has no faces and the planners see no room at all: this is
the case that needs it most.  The greedy pass tests each straight move with a sufficient
1-D condition (every standing disc at least ``r_i + r_j`` away along the corridor, less half
the checker's pair tolerance); if it ever finds no movable disc (discs staggered across a
wider corridor can be closer than that along it), :func:`corridor_plan` returns ``None``
and the planners run as usual.

References
----------
The order argument is the classical one for discs on a line (no disc passes another); see
e.g. G. Wilfong, "Motion planning in the presence of movable obstacles", Annals of
Mathematics and Artificial Intelligence 3 (1991), for rearrangement under such constraints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rearrange.deadline import Deadline
from rearrange.instance import Instance
from rearrange.instance.model import RectangleWorkspace
from rearrange.instance.radii import pair_tolerances
from rearrange.plan import PlanMove

#: Relative margin below ``2 (r_i + r_j)`` for a rectangle side to count as a corridor.
MARGIN = 1e-6


@dataclass(frozen=True)
class CorridorAnswer:
    """The exact answer for a corridor: ``solved`` with its moves, or ``infeasible``."""

    status: str
    moves: list[PlanMove]
    message: str
    axis: str


def corridor_axis(instance: Instance) -> int | None:
    """0 (along x) or 1 (along y) if no disc can pass another in ``instance``, else None."""
    if not isinstance(instance.workspace, RectangleWorkspace):
        return None
    radii = np.sort(np.asarray(instance.radii, dtype=float))
    second = radii[1] if len(radii) > 1 else radii[0]  # one disc: as if it had a twin
    # below this no two discs pass, with a margin far above the checker's tolerance
    narrowest_pair = 2.0 * (radii[0] + second) * (1.0 - MARGIN)
    w, h = instance.workspace.width, instance.workspace.height
    if h < narrowest_pair and h <= w:
        return 0
    if w < narrowest_pair:
        return 1
    return None


def corridor_plan(instance: Instance, deadline: Deadline | None = None) -> CorridorAnswer | None:
    """The exact answer when ``instance`` is a corridor (see the module docstring), else None.

    ``None`` also when the greedy pass finds no movable disc (then the planners decide) or
    ``deadline`` expires during it (then the caller's search reports the timeout).
    """
    axis = corridor_axis(instance)
    if axis is None:
        return None
    name = "xy"[axis]
    starts = np.asarray(instance.starts, dtype=float)
    goals = np.asarray(instance.goals, dtype=float)
    radii = np.asarray(instance.radii, dtype=float)
    along_s, along_g = starts[:, axis], goals[:, axis]
    by_start, by_goal = np.argsort(along_s, kind="stable"), np.argsort(along_g, kind="stable")
    if not np.array_equal(by_start, by_goal):
        k = int(np.flatnonzero(by_start != by_goal)[0])
        i, j = int(by_start[k]), int(by_goal[k])
        return CorridorAnswer(
            "infeasible",
            [],
            f"the corridor is too narrow for two discs to pass each other, and the goals "
            f"order the discs differently along {name} than the starts (position {k + 1}: "
            f"disc {i} by start, disc {j} by goal): no plan exists",
            name,
        )
    at = along_s.copy()
    cur = starts.copy()
    todo = [i for i in range(instance.n) if not np.array_equal(starts[i], goals[i])]
    moves: list[PlanMove] = []
    while todo:
        if deadline is not None and deadline.expired():
            return None  # the caller's own search then reports the timeout
        mover = next((i for i in todo if _can_move(instance, i, at, along_g[i], radii)), None)
        if mover is None:
            return None
        moves.append(PlanMove(object=mover, path=[tuple(cur[mover]), tuple(goals[mover])]))
        at[mover], cur[mover] = along_g[mover], goals[mover]
        todo.remove(mover)
    return CorridorAnswer(
        "solved",
        moves,
        f"the corridor is too narrow for two discs to pass each other: each displaced disc "
        f"moves once along {name}, in order (exact, the fewest transfers)",
        name,
    )


def _can_move(instance: Instance, i: int, at: np.ndarray, goal: float, radii: np.ndarray) -> bool:
    """Whether disc ``i`` slides from ``at[i]`` to ``goal`` with every other disc far enough."""
    lo, hi = min(at[i], goal), max(at[i], goal)
    others = np.arange(len(at)) != i
    pos = at[others]
    gap = np.maximum(lo - pos, pos - hi)  # distance along the corridor to the swept interval
    need = radii[i] + radii[others] - 0.5 * pair_tolerances(instance, radii[i], radii[others])
    return bool(np.all(gap >= need))
