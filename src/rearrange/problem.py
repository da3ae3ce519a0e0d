"""A planning problem: an instance, its indexed poses, and (built on demand) its region graph.

Pose indices are shared by every planner: object ``i`` starts at pose ``i`` and ends at pose
``n + i``; poses ``2n ..`` are candidate buffers (the instance's own, then any sampled ones).

Discs of different sizes get one region graph per distinct radius, built on demand and cached
(:meth:`Problem.graph_for_radius`, :meth:`Problem.graph_for`); :meth:`Problem.graph` is then a
:class:`~rearrange.radius_graphs.RadiusGraphs` that answers each query in the moving disc's
graph (see that module for the obstacle radius of each pose).  A uniform instance keeps its
one region graph, the very object and answers of before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from rearrange.deadline import Deadline
from rearrange.instance import Instance

if TYPE_CHECKING:
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.radius_graphs import RadiusGraphs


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


def copied_below(radii: Sequence[float]) -> float:
    """Discs up to this radius have their start and goal copied as buffers for bigger discs:
    the median of the distinct radii, if below the largest (else none: ``-inf``).

    A copy counts with the largest radius, so it adds a big circle to every region graph:
    the small half of the sizes gains most from it (a big disc parks where a small one
    stood), the discs near the largest little, and their copies would cost faces.
    """
    distinct = sorted({float(r) for r in radii})
    if len(distinct) < 2:
        return -math.inf
    return distinct[(len(distinct) - 1) // 2]


class Problem:
    """An instance plus its pose table and region graph (built lazily, under a deadline).

    ``extra_buffers`` are candidate buffer centres added to the instance's own ``buffers``
    (for example sampled by :func:`rearrange.generation.sample_buffers`).  With discs of
    different sizes the start and goal of every disc of the small half of the sizes
    (:func:`copied_below`) are buffers a second time, last (:attr:`copy_of`): as a buffer
    such a pose counts with the largest radius, so a bigger disc may park there too.
    """

    def __init__(self, instance: Instance, extra_buffers: np.ndarray | None = None) -> None:
        self.instance = instance
        self.n = instance.n
        extra = np.empty((0, 2)) if extra_buffers is None else np.asarray(extra_buffers, float)
        poses = np.vstack([instance.poses(), extra.reshape(-1, 2)])
        #: discs of different sizes: ``copy_of[q] = p`` for a buffer pose ``q`` at the centre
        #: of start or goal ``p`` of a small disc (see :func:`copied_below`, :attr:`pose_radii`)
        self.copy_of: dict[int, int] = {}
        if instance.radius is not None:
            self.poses = poses
        else:
            r = np.asarray(instance.radii, dtype=float)
            owners = np.concatenate([r, r])
            small = [int(p) for p in np.flatnonzero(owners <= copied_below(r))]
            self.copy_of = {len(poses) + k: p for k, p in enumerate(small)}
            self.poses = np.vstack([poses, poses[small].reshape(-1, 2)])
        self._graph: RegionGraph | None = None
        self._radius_graphs: RadiusGraphs | None = None
        self._by_radius: dict[float, RegionGraph] = {}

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

    # ------------------------------------------------------------------ disc sizes
    @property
    def mixed(self) -> bool:
        """Whether the discs differ in size (one region graph per radius)."""
        return self.instance.radius is None

    @cached_property
    def disc_radii(self) -> np.ndarray:
        """Radius of disc ``i`` at index ``i``."""
        return np.asarray(self.instance.radii, dtype=float)

    @cached_property
    def pose_radii(self) -> np.ndarray:
        """Obstacle radius of each pose: ``r_i`` for disc ``i``'s start and goal, the largest
        radius for a buffer and for the copies of starts and goals (every disc that may stand
        there lies within it)."""
        r = self.disc_radii
        buffers = np.full(self.n_poses - 2 * self.n, float(r.max()))
        return np.concatenate([r, r, buffers])

    @cached_property
    def radius_classes(self) -> tuple[float, ...]:
        """The distinct disc radii, increasing."""
        return tuple(sorted({float(r) for r in self.disc_radii}))

    @cached_property
    def disc_class(self) -> tuple[int, ...]:
        """``disc_class[i]``: the index of disc ``i``'s radius in :attr:`radius_classes`."""
        index = {r: k for k, r in enumerate(self.radius_classes)}
        return tuple(index[float(r)] for r in self.disc_radii)

    # ------------------------------------------------------------------ region graph
    def graph(self, deadline: Deadline | None = None) -> RegionGraph | RadiusGraphs:
        """The region graph over every pose, built once (polling ``deadline`` while building).

        Discs of different sizes: the :class:`~rearrange.radius_graphs.RadiusGraphs` of the
        problem, with the graph of every radius of a disc that must move built now.
        """
        if self.mixed:
            if self._radius_graphs is None:
                from rearrange.radius_graphs import RadiusGraphs

                self._radius_graphs = RadiusGraphs(self)
            static = self.static_objects()
            moving = [i for i in range(self.n) if i not in static]
            self._radius_graphs.build_all(moving, deadline)
            return self._radius_graphs
        if self._graph is None:
            from rearrange.geometry.region_graph import RegionGraph

            self._graph = RegionGraph.build(
                self.instance.free_space, self.poses, self.instance.radius, deadline=deadline
            )
        return self._graph

    def graph_for_radius(self, r: float, deadline: Deadline | None = None) -> RegionGraph:
        """The region graph of a moving disc of radius ``r`` (a radius of the discs).

        Its free space is the workspace eroded by ``r``; pose ``p``'s circle has radius
        ``r + pose_radii[p]``.  Built once per radius.  A uniform problem: :meth:`graph`.
        """
        r = float(r)
        if not self.mixed:
            if r != self.instance.radius:
                raise ValueError(
                    f"no disc has radius {r:g} (every disc has radius {self.instance.radius:g})"
                )
            return self.graph(deadline)  # type: ignore[return-value]
        if r not in self.radius_classes:
            raise ValueError(f"no disc has radius {r:g}")
        graph = self._by_radius.get(r)
        if graph is None:
            from rearrange.geometry.region_graph import RegionGraph

            graph = RegionGraph.build(
                self.instance.free_space_for(r),
                self.poses,
                r,
                deadline=deadline,
                pose_radii=self.pose_radii,
            )
            self._by_radius[r] = graph
        return graph

    def graph_for(self, obj: int, deadline: Deadline | None = None) -> RegionGraph:
        """The region graph of disc ``obj``'s radius (a uniform problem: :meth:`graph`)."""
        if not self.mixed:
            return self.graph(deadline)  # type: ignore[return-value]
        return self.graph_for_radius(float(self.disc_radii[obj]), deadline)

    def built_graphs(self) -> list[RegionGraph]:
        """The region graphs built so far (by increasing radius)."""
        if not self.mixed:
            return [] if self._graph is None else [self._graph]
        return [self._by_radius[r] for r in sorted(self._by_radius)]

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
