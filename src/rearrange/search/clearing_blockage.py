"""The potential of the ``clearing`` search: what each unfinished disc's walk home passes.

:class:`Blockage` holds, per unfinished disc, the poses its minimum-constraint walk home
touches (:func:`~rearrange.search.walks.min_constraint_walk`), and scores moves by how they
change the other discs' walks (see :mod:`rearrange.search.clearing`, step 3-4).  With discs
of different sizes each walk is one of its own disc's region graph; the pose indices are
shared, so the sets combine as before.
"""

from __future__ import annotations

__all__ = ["Blockage"]


class Blockage:
    """The potential of an arrangement: per unfinished disc, what its walk home passes.

    A walk's cost is ``block_weight`` per disc standing on it plus ``goal_weight`` per other
    unfinished goal on it (a place that will be taken).  The potential is the sum over the
    unfinished discs of ``1 + cost``.
    """

    def __init__(self, occupied: int, goals: int, block_weight: float, goal_weight: float):
        self.occupied = occupied  # poses 0..n-1: every disc's current place
        self.goals = goals  # goal poses of the unfinished discs
        self.n = occupied.bit_length()
        self.w = block_weight
        self.w_goal = goal_weight
        self.touched: dict[int, int] = {}  # unfinished disc -> poses its walk passes

    def counted(self, j: int) -> int:
        """The poses a walk of disc ``j`` counts: the other discs and other unfinished goals."""
        return (self.occupied | self.goals) & ~(1 << j) & ~(1 << (self.n + j))

    def blocked(self, j: int) -> int:
        return self.touched[j] & self.occupied & ~(1 << j)

    def walk_cost(self, touched: int, j: int) -> float:
        n = self.n
        discs = (touched & self.occupied & ~(1 << j)).bit_count()
        goals = (touched & self.goals & ~(1 << (n + j))).bit_count()
        return self.w * discs + self.w_goal * goals

    def cost(self, j: int) -> float:
        return self.walk_cost(self.touched[j], j)

    def total(self) -> float:
        return sum(1 + self.cost(j) for j in self.touched)

    def others_change(self, k: int, new_pose: int) -> float:
        """Change of the other discs' walk costs when disc ``k`` moves to ``new_pose``."""
        n = self.n
        home = new_pose == n + k
        leaves_goal = k not in self.touched  # it stands on its goal now
        change = 0.0
        for j, t in self.touched.items():
            if j == k:
                continue
            change += self.w * (((t >> new_pose) & 1) - ((t >> k) & 1))
            if home:  # its goal was counted as a place to be taken; now a disc stands there
                change -= self.w_goal * ((t >> (n + k)) & 1)
            if leaves_goal:
                change += self.w_goal * ((t >> (n + k)) & 1)
        return change
