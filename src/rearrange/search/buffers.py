"""What to perturb: candidate buffers and their ranking, and the ranking of objects.

A *buffer* is any pose a disc may be parked on that is not its own goal: the instance's own
``buffers``, those sampled before the search by :func:`rearrange.generation.sample_buffers`
(both are the problem's poses ``2n ..``), and, during the search, the starts and goals that
no disc occupies.  Which buffer to try first matters a lot for the informed search; the paper
(section "Selecting Buffers for Perturbation") ranks them for a disc ``o`` in an arrangement:

1. candidate buffers whose disc overlaps no start and no goal, if ``o`` can reach them now;
2. the starts of discs that are already at their goals (they will never be needed again);
3. goals that no disc occupies.

:meth:`BufferTable.rank` returns exactly that order, followed (for exhaustive searches) by the
other reachable candidate buffers, fewest overlaps first, and, when ``reachable_only`` is
false, every remaining pose the disc could use later in the search (starts still occupied,
buffers it cannot reach yet).  Overlaps come from the region graph itself (the label of the
face holding a pose's centre), so "does not overlap" agrees with what the graph's queries
accept.

:func:`rank_objects` orders the discs not at their goals by the paper's inner plus outer
dependency degree (section "Selecting Objects for Perturbation"): the most constraining and
constrained discs first.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from rearrange.bits import bits
from rearrange.radius_graphs import RadiusGraphs, reachable_poses

if TYPE_CHECKING:
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.problem import Problem

#: Buffers sampled before the search when the caller does not say how many.
DEFAULT_SAMPLED_BUFFERS = 4


def default_buffer_count(n_objects: int) -> int:
    """How many candidate buffers to sample for an instance with ``n_objects`` discs.

    A few buffers that overlap nothing are what the informed search uses first; more poses
    cost graph faces and search branches, so the count grows slowly with ``n``.
    """
    return max(DEFAULT_SAMPLED_BUFFERS, min(12, n_objects // 4))


def overlap_masks(problem: Problem, graph: RegionGraph | None = None) -> list[int]:
    """For each pose ``p``, the mask of the *other* poses whose disc overlaps ``p``'s disc.

    Taken from the region graph when given (``q`` overlaps ``p`` when each centre's face is
    covered by the other's circle: the same inflated circles the queries use, and the same
    rule as :class:`~rearrange.search.dfs_dp.MonotoneSearch`), else from centre distances
    below ``2r``.  Poses at one centre overlap each other.  Discs of different sizes: the
    poses closer than the sum of their obstacle radii
    (:meth:`~rearrange.radius_graphs.RadiusGraphs.pose_overlaps`, a superset of the real
    overlaps; :attr:`BufferTable.exact` is the exact test).
    """
    if isinstance(graph, RadiusGraphs):
        return [m & ~(1 << p) for p, m in enumerate(graph.pose_overlaps())]
    poses = problem.poses
    n_poses = len(poses)
    r = problem.instance.radius
    d = np.linalg.norm(poses[:, None, :] - poses[None, :, :], axis=2)
    geometric = d < 2 * r * (1 + 1.5e-4)
    cover: list[int] = []
    for p in range(n_poses):
        face = int(graph.pose_face[p]) if graph is not None else -1
        if face >= 0:
            # discs that merely touch (centres 2r apart) may stand side by side
            mask = int(graph.labels[face]) & ~int(graph.touch[p])  # type: ignore[union-attr]
        else:
            mask = 0
            for q in np.flatnonzero(geometric[p]):
                mask |= 1 << int(q)
        cover.append(mask | (1 << p))
    out = []
    for p in range(n_poses):
        sym = 0
        for q in bits(cover[p] & ~(1 << p)):
            if (cover[q] >> p) & 1:
                sym |= 1 << q
        out.append(sym)
    return out


class BufferTable:
    """Buffer candidates of one problem and their ranking for a disc in an arrangement.

    Parameters
    ----------
    problem
        The problem; its poses ``2n ..`` are the candidate buffers.
    graph
        Its region graph (used for overlaps and for reachability).

    Arrangements are sequences ``positions`` with ``positions[i]`` the pose index where disc
    ``i`` stands.
    """

    def __init__(self, problem: Problem, graph: RegionGraph | RadiusGraphs) -> None:
        self.problem = problem
        self.graph = graph
        self.n = problem.n
        self.overlap = overlap_masks(problem, graph)
        #: discs of different sizes: ``exact(i, p, j, q)``, whether disc ``i`` on ``p`` and
        #: disc ``j`` on ``q`` overlap (``overlap`` is then a superset); ``None``: exact masks
        self.exact = graph.discs_overlap if isinstance(graph, RadiusGraphs) else None
        sg = problem.start_mask | problem.goal_mask
        cands = list(problem.buffer_poses)
        self.clean_buffers: tuple[int, ...] = tuple(b for b in cands if not self.overlap[b] & sg)
        dirty = [b for b in cands if self.overlap[b] & sg]
        dirty.sort(key=lambda b: (self.overlap[b].bit_count(), b))
        self.dirty_buffers: tuple[int, ...] = tuple(dirty)
        # poses at the same centre as pose p (moving between them would be an empty move)
        tol = problem.instance.tolerance
        d = np.linalg.norm(problem.poses[:, None, :] - problem.poses[None, :, :], axis=2)
        self.same_place = [
            sum(1 << int(q) for q in np.flatnonzero(d[p] <= tol)) for p in range(len(d))
        ]

    def occupied(self, positions: Sequence[int], skip: int = -1) -> int:
        """Mask of the poses held by the discs other than ``skip``."""
        mask = 0
        for j, p in enumerate(positions):
            if j != skip:
                mask |= 1 << p
        return mask

    def is_free(self, pose: int, occupied: int) -> bool:
        """True when nobody stands on ``pose`` and its disc overlaps no occupied pose."""
        return not (occupied >> pose) & 1 and not self.overlap[pose] & occupied

    def rank(self, positions: Sequence[int], obj: int, reachable_only: bool = True) -> list[int]:
        """Buffer poses for disc ``obj`` in the arrangement ``positions``, best first.

        The paper's three tiers (clean reachable buffers, starts of discs at goal, free goals),
        then the other reachable candidate buffers.  With ``reachable_only=False`` every other
        pose the disc might use later follows (a routed disc visits its buffer only when the
        search gets there, so a pose occupied now can be free by then).  The disc's own goal
        and the poses at its current centre are never returned.
        """
        n = self.n
        here = positions[obj]
        own_goal = n + obj
        occ = self.occupied(positions, obj)
        reach = reachable_poses(self.graph, here, occ, obj)

        same = self.same_place[here]

        def ok(p: int) -> bool:
            return (
                not (same >> p) & 1
                and p != own_goal
                and bool((reach >> p) & 1)
                and self.is_free(p, occ)
            )

        ranked: list[int] = []
        seen: set[int] = set()

        def add(p: int) -> None:
            if p not in seen:
                seen.add(p)
                ranked.append(p)

        for b in self.clean_buffers:
            if ok(b):
                add(b)
        for j in range(n):
            if j != obj and positions[j] == n + j and ok(j):
                add(j)
        if positions[obj] != obj and ok(obj):
            add(obj)  # its own start, free again once it has left it
        for j in range(n):
            if j != obj and ok(n + j):
                add(n + j)
        for j in range(n):  # starts of discs parked elsewhere (not yet at their goals)
            if j != obj and ok(j):
                add(j)
        for b in self.dirty_buffers:
            if ok(b):
                add(b)
        if not reachable_only:
            for p in (*self.clean_buffers, *self.dirty_buffers, *range(n), *range(n, 2 * n)):
                if not (same >> p) & 1 and p != own_goal:
                    add(p)
        return ranked


def rank_objects(table: BufferTable, positions: Sequence[int]) -> list[int]:
    """Discs not at their goals, by decreasing inner + outer dependency degree.

    Disc ``j`` depends on disc ``i`` (edge ``e(j, i)``) when ``i``'s current pose overlaps
    ``j``'s goal, both not at goal.  The inner degree of ``i`` counts the discs depending on it
    (how constraining it is), the outer degree the discs it depends on (how constrained).
    Ties keep the lower index first, so the order is deterministic.
    """
    n = table.n
    todo = [i for i in range(n) if positions[i] != n + i]
    goal_mask = 0
    pos_mask = 0
    for i in todo:
        goal_mask |= 1 << (n + i)
        pos_mask |= 1 << positions[i]
    score = {}
    for i in todo:
        inner = (table.overlap[positions[i]] & goal_mask & ~(1 << (n + i))).bit_count()
        outer = (table.overlap[n + i] & pos_mask & ~(1 << positions[i])).bit_count()
        score[i] = inner + outer
    return sorted(todo, key=lambda i: (-score[i], i))
