"""A planning problem: an instance, its indexed poses, and (built on demand) its region graph.

Pose indices are shared by every planner: object ``i`` starts at pose ``i`` and ends at pose
``n + i``; poses ``2n ..`` are candidate buffers (the instance's own, then any sampled ones).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from rearrange.deadline import Deadline
from rearrange.instance import Instance, MixedRadiiError

if TYPE_CHECKING:
    from rearrange.geometry.region_graph import RegionGraph


@dataclass(frozen=True)
class Move:
    """One transfer: object ``obj`` slides from pose index ``src`` to pose index ``dst``.

    Pose indices are those of :class:`~rearrange.problem.Problem`: starts ``0..n-1``, goals
    ``n..2n-1``, then buffers.  ``walk`` optionally carries the region-graph faces the planner
    found for the move (a hint for the path finder; the path finder does not rely on it).
    """

    obj: int
    src: int
    dst: int
    walk: tuple[int, ...] | None = None


class Problem:
    """An instance plus its pose table and region graph (built lazily, under a deadline).

    ``extra_buffers`` are candidate buffer centres added to the instance's own ``buffers``
    (for example sampled by :func:`rearrange.generation.sample_buffers`).
    """

    def __init__(self, instance: Instance, extra_buffers: np.ndarray | None = None) -> None:
        self.instance = instance
        self.n = instance.n
        extra = np.empty((0, 2)) if extra_buffers is None else np.asarray(extra_buffers, float)
        self.poses = np.vstack([instance.poses(), extra.reshape(-1, 2)])
        self._graph: RegionGraph | None = None

    # ------------------------------------------------------------------ pose indexing
    def start_pose(self, obj: int) -> int:
        return obj

    def goal_pose(self, obj: int) -> int:
        return self.n + obj

    @property
    def n_poses(self) -> int:
        return len(self.poses)

    @property
    def buffer_poses(self) -> range:
        """Indices of the candidate buffer poses."""
        return range(2 * self.n, self.n_poses)

    @cached_property
    def start_mask(self) -> int:
        """Bit mask of all start poses."""
        return (1 << self.n) - 1

    @cached_property
    def goal_mask(self) -> int:
        """Bit mask of all goal poses."""
        return ((1 << self.n) - 1) << self.n

    # ------------------------------------------------------------------ region graph
    def graph(self, deadline: Deadline | None = None) -> RegionGraph:
        """The region graph over every pose, built once (polling ``deadline`` while building)."""
        if self._graph is None:
            from rearrange.geometry.region_graph import RegionGraph

            if self.instance.radius is None:
                raise MixedRadiiError(
                    "region graphs of discs of different sizes are not built yet: "
                    "give every disc one radius"
                )

            self._graph = RegionGraph.build(
                self.instance.free_space, self.poses, self.instance.radius, deadline=deadline
            )
        return self._graph

    # ------------------------------------------------------------------ pose helpers
    def static_objects(self) -> set[int]:
        """Discs whose start and goal centres coincide: they need no move."""
        n = self.n
        same = (self.poses[:n] == self.poses[n : 2 * n]).all(axis=1)
        return {int(i) for i in same.nonzero()[0]}

    def initial_arrangement(self) -> list[int]:
        """The start poses, except that a disc whose goal is its start already stands on it."""
        static = self.static_objects()
        return [self.goal_pose(i) if i in static else self.start_pose(i) for i in range(self.n)]
