"""Parking spots chosen lazily in the free faces of the current arrangement's region graph.

A spot is a well-cleared point (:func:`~rearrange.search.parking.deep_point`) of a face that
no disc covers now (or only one, the disc about to leave), at least ``r`` from the other
spots.  :class:`SpotMaker` proposes candidates for the graph of the next turn (found in the
previous turn's graph, whose circles hold every current centre, so one build per turn
suffices) and scores a spot for a disc that must leave: unfinished goals its disc would
cover, and the walks still needed that pass near it (both would cost transfers later).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely

from rearrange.search.parking import deep_point

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph

__all__ = ["SpotMaker"]


class SpotMaker:
    """Spot candidates and their scores for one attempt."""

    def __init__(self, free_space: shapely.Polygon, r: float, max_spots: int) -> None:
        self.space = free_space
        self.r = r
        self.max_spots = max_spots

    def clear(self, p: tuple[float, float], centres: np.ndarray) -> bool:
        """Clear of every disc, or inside one disc's circle but not on top of it."""
        d = np.hypot(centres[:, 0] - p[0], centres[:, 1] - p[1])
        near = d < 2 * self.r * (1 + 1e-3)
        return near.sum() == 0 or (near.sum() == 1 and d[near][0] >= 0.1 * self.r)

    def candidates(
        self,
        graph: RegionGraph,
        occupied: int,
        centres: np.ndarray,
        unfinished_goals: int,
        kept: list[tuple[float, float]],
        deadline: Deadline,
    ) -> list[tuple[float, float]]:
        """``kept`` (still clear) plus deep points of the faces of ``graph`` at most one disc
        covers (``occupied``: the poses of ``graph`` where discs stand), fewest unfinished
        goals (``unfinished_goals``, a pose mask of ``graph``) covered first."""
        chosen = [p for p in kept if self.clear(p, centres)]
        cands = sorted(
            ((label & unfinished_goals).bit_count(), label.bit_count(), f)
            for f, label in enumerate(graph.labels)
            if (label & occupied).bit_count() <= 1
        )
        r = self.r
        for _, _, f in cands:
            if len(chosen) >= self.max_spots:
                break
            deadline.check()
            poly = graph.face_polygon(f)
            if poly.is_empty or poly.area <= 0:
                continue
            p = deep_point(poly, r)
            if p is None or not self.space.contains(shapely.Point(p)):
                continue
            if any(math.hypot(p[0] - x, p[1] - y) < r for x, y in chosen):
                continue
            if self.clear(p, centres):
                chosen.append(p)
        return chosen

    def score(
        self,
        p: np.ndarray,
        goals_left: np.ndarray,
        walk_lines: shapely.Geometry | None,
        here: np.ndarray,
    ) -> float:
        """Lower is better: goals covered (2 each), walks near it (1), a little distance."""
        r = self.r
        cost = 0.0
        if len(goals_left):
            d = np.hypot(goals_left[:, 0] - p[0], goals_left[:, 1] - p[1])
            cost += 2.0 * float((d < 2 * r).sum())
        if walk_lines is not None and not walk_lines.is_empty:
            near = walk_lines.distance(shapely.Point(p))
            cost += max(0.0, 1.0 - near / (2 * r))
        cost += 0.02 * float(np.hypot(*(p - here))) / r
        return cost
