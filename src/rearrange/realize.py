"""From symbolic moves to polylines: replay a plan's moves and find a real path for each.

A planner returns :class:`~rearrange.planners.base.Move` records (object, source pose,
destination pose).  :func:`realize_moves` replays them from the starts and asks
:func:`~rearrange.geometry.paths.find_path` for a polyline in the free space of each move,
with every other disc standing at its current centre.  A move without a path raises
:class:`PathNotFound`, which names the move and the object.  With discs of different sizes
each path keeps ``r_i + r_j`` from every standing disc ``j`` and stays in the workspace eroded
by the moving disc's ``r_i``, guided by the walk in that disc's region graph.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from rearrange.deadline import Deadline
from rearrange.geometry.paths import find_path
from rearrange.plan import PlanMove

if TYPE_CHECKING:
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.problem import Move, Problem


class PathNotFound(RuntimeError):
    """A move of a plan has no collision-free path (or does not start where its disc is)."""

    def __init__(self, move_index: int, obj: int, src: int, dst: int, reason: str) -> None:
        self.move_index = move_index
        self.obj = obj
        self.src = src
        self.dst = dst
        super().__init__(f"move {move_index} (object {obj}, pose {src} -> pose {dst}): {reason}")


def realize_moves(
    problem: Problem,
    moves: Sequence[Move],
    deadline: Deadline | None = None,
    use_graph: bool = True,
) -> list[PlanMove]:
    """Polylines for ``moves``, replayed from the starts (``problem.poses[:n]``).

    Parameters
    ----------
    problem
        The problem whose pose indices the moves use.
    moves
        The planner's moves, in order.
    deadline
        Polled before every move (raises :class:`~rearrange.deadline.DeadlineExceeded`).
    use_graph
        Guide each search by the region graph's face walk (the move's own ``walk`` or a fresh
        query; the graph is built if the problem has none yet).  The guide only picks the
        corridor searched first; a path is found without it too, just slower.

    Returns
    -------
    list of PlanMove
        One per move; each path starts at the disc's current centre and ends exactly on the
        destination pose.

    Raises
    ------
    PathNotFound
        A move names an unknown object or pose, does not start at the pose its disc is on, or
        has no collision-free path.
    """
    deadline = deadline or Deadline.never()
    instance = problem.instance
    n = problem.n
    poses = problem.poses
    at = list(range(n))  # the pose each object stands on
    centres = np.array(poses[:n], dtype=float)
    tol = instance.tolerance
    mixed = instance.radius is None
    radii = np.asarray(instance.radii, dtype=float)
    out: list[PlanMove] = []
    for k, move in enumerate(moves):
        deadline.check()
        obj, src, dst = move.obj, move.src, move.dst
        if not 0 <= obj < n:
            raise PathNotFound(k, obj, src, dst, f"there is no object {obj} (0..{n - 1})")
        for name, pose in (("source", src), ("destination", dst)):
            if not 0 <= pose < len(poses):
                raise PathNotFound(
                    k, obj, src, dst, f"{name} pose {pose} does not exist (0..{len(poses) - 1})"
                )
        if src != at[obj] and float(np.hypot(*(poses[src] - centres[obj]))) > tol:
            raise PathNotFound(
                k, obj, src, dst, f"the object stands on pose {at[obj]}, not on pose {src}"
            )
        others = np.delete(centres, obj, axis=0)
        guide = None
        if use_graph:
            graph = problem.graph_for(obj, deadline)
            occupied = 0
            for j, pose in enumerate(at):
                if j != obj:
                    occupied |= 1 << pose
            walk = move.walk or graph.find_walk(at[obj], dst, occupied)
            if walk:
                guide = walk_guide(graph, walk, poses)
        if mixed:
            path = find_path(
                instance,
                centres[obj],
                poses[dst],
                others,
                guide=guide,
                radius=float(radii[obj]),
                obstacle_radii=np.delete(radii, obj),
            )
        else:
            path = find_path(instance, centres[obj], poses[dst], others, guide=guide)
        if path is None:
            raise PathNotFound(k, obj, src, dst, "no collision-free path")
        out.append(PlanMove(object=obj, path=path))
        at[obj] = dst
        centres[obj] = path[-1]
    return out


def walk_guide(graph: RegionGraph, walk: Sequence[int], poses: np.ndarray) -> np.ndarray | None:
    """A polyline near a face walk: per covered face, the mean centre of its poses.

    Every point of a face lies within ``2r`` of each pose covering it, hence within ``2r``
    of their mean: the walk's covered faces lie within ``2r`` of this polyline (faces no
    pose covers are not pinned down and are skipped).  (Discs of different sizes: within
    the largest circle radius ``r_i + rho_p`` of the covering poses.)
    """
    pts = []
    last = None
    for f in walk:
        label = graph.labels[f]
        if not label or label == last:
            continue
        last = label
        idx = []
        while label:  # the set bits, lowest first
            low = label & -label
            idx.append(low.bit_length() - 1)
            label ^= low
        pts.append(poses[idx].mean(axis=0))
    return np.asarray(pts) if pts else None


__all__ = ["PathNotFound", "realize_moves", "walk_guide"]
