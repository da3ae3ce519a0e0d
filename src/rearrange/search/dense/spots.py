"""Parking spots chosen lazily in the free faces of the current arrangement's region graph.

A spot is a well-cleared point (:func:`~rearrange.search.parking.deep_point`) of a face that
no disc covers now (or only one, the disc about to leave), at least ``r`` from the other
spots.  :class:`SpotMaker` proposes candidates for the graph of the next turn (found in the
previous turn's graph, whose circles hold every current centre, so one build per turn
suffices) and scores a spot for a disc that must leave: unfinished goals its disc would
cover, and the walks still needed that pass near it (both would cost transfers later).

Discs of different sizes (``radii`` given): the graph is a
:class:`~rearrange.radius_graphs.RadiusGraphs`; candidates come first from the graph of the
largest radius (up to half of them: such a spot holds any disc), then of the smallest, each
kept clear for its radius (``r + r_j`` from disc ``j``), as in
:mod:`~rearrange.search.clearing_radii`.  A spot counts with the largest radius in the graph
of a turn; whether the disc that parks there fits is decided by its own graph's query.

On a full shelf most faces lie next to a spot already chosen: a face whose bounding box (from
its vertices and arcs, no polygon) lies within ``r`` of a chosen spot is skipped before its
deep point is made, since that point would be refused for the spacing anyway.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import shapely

from rearrange.search.parking import deep_point

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph
    from rearrange.geometry.region_graph.records import Subdivision
    from rearrange.radius_graphs import RadiusGraphs

__all__ = ["SpotMaker"]


def _ranked_faces(
    graph: RegionGraph, occupied: int, unfinished_goals: int
) -> list[tuple[int, int, int]]:
    """``(goals covered, circles covering, face)`` of the faces at most one disc covers
    (``occupied``: the poses where discs stand), fewest unfinished goals covered first."""
    return sorted(
        ((label & unfinished_goals).bit_count(), label.bit_count(), f)
        for f, label in enumerate(graph.labels)
        if (label & occupied).bit_count() <= 1
    )


class SpotMaker:
    """Spot candidates and their scores for one attempt."""

    def __init__(
        self,
        free_space: shapely.Polygon,
        r: float,
        max_spots: int,
        radii: np.ndarray | None = None,
        space_for: Callable[[float], shapely.Polygon] | None = None,
        deep_points: dict[frozenset | tuple, tuple[float, float] | None] | None = None,
    ) -> None:
        self.space = free_space
        self.r = r
        self.max_spots = max_spots
        #: discs of different sizes: each disc's radius, and where a centre of radius r may be
        self.radii = None if radii is None else np.asarray(radii, dtype=float)
        self._space_for = space_for
        self._spaces: dict[float, shapely.Polygon] = {r: free_space}
        #: a face's shape -> its deep point inside the free space (or None); the faces far
        #: from the discs that moved are the same from one turn's graph to the next, and
        #: from one attempt to the next (``deep_points``: a dictionary shared by attempts
        #: in one free space with one radius)
        self._deep: dict[frozenset | tuple, tuple[float, float] | None] = (
            {} if deep_points is None else deep_points
        )

    def clear(self, p: tuple[float, float], centres: np.ndarray, r: float | None = None) -> bool:
        """Clear of every disc, or inside one disc's circle but not on top of it (for a disc
        of radius ``r``, default :attr:`r`; discs of different sizes: ``r + r_j`` from ``j``)."""
        r = self.r if r is None else r
        d = np.hypot(centres[:, 0] - p[0], centres[:, 1] - p[1])
        if self.radii is not None:
            near = d < (r + self.radii) * (1 + 1e-3)
        else:
            near = d < 2 * self.r * (1 + 1e-3)
        return near.sum() == 0 or (near.sum() == 1 and d[near][0] >= 0.1 * r)

    def _all_clear(self, pts: list[tuple[float, float]], centres: np.ndarray) -> np.ndarray:
        """:meth:`clear` (discs of one size) of every point of ``pts`` at once."""
        if not pts:
            return np.zeros(0, dtype=bool)
        xy = np.asarray(pts, dtype=float).reshape(-1, 2)
        d = np.hypot(centres[:, 0:1] - xy[None, :, 0], centres[:, 1:2] - xy[None, :, 1])
        near = d < 2 * self.r * (1 + 1e-3)
        count = near.sum(axis=0)
        nearest = np.where(near, d, np.inf).min(axis=0, initial=np.inf)
        return (count == 0) | ((count == 1) & (nearest >= 0.1 * self.r))

    def space_for(self, r: float) -> shapely.Polygon:
        """Where the centre of a disc of radius ``r`` may be (cached)."""
        if r not in self._spaces:
            assert self._space_for is not None
            self._spaces[r] = self._space_for(r)
        return self._spaces[r]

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
        if self.radii is not None:
            return self._sized_candidates(
                graph, occupied, centres, unfinished_goals, kept, deadline
            )
        chosen = [p for p, ok in zip(kept, self._all_clear(kept, centres), strict=True) if ok]
        if len(chosen) >= self.max_spots:
            return chosen  # enough spots: no face need be ranked
        cands = _ranked_faces(graph, occupied, unfinished_goals)
        r = self.r
        xy = np.asarray(chosen, dtype=float).reshape(-1, 2)
        to_frame = _frame_map(graph)
        near = _NearSpots(to_frame, r, xy) if to_frame is not None else None
        boxes = None  # made when first needed
        covered = None  # the faces the spots kept cover (one numpy pass), then new ones
        for _, _, f in cands:
            if len(chosen) >= self.max_spots:
                break
            deadline.check()
            if near is not None and len(near.pts):
                if boxes is None:
                    assert graph._sub is not None
                    boxes = _face_boxes(graph._sub)
                if covered is None:
                    covered, since = near.covers_all(boxes), len(near.pts)
                if covered[f] or near.covers(boxes[f], since):
                    continue  # every point of the face is within r of a chosen spot
            p = self._deep_point(graph, f)
            if p is None:
                continue
            # only spots within r on both axes can be within r (hypot >= each side)
            box = (np.abs(xy[:, 0] - p[0]) < r) & (np.abs(xy[:, 1] - p[1]) < r)
            if any(math.hypot(p[0] - x, p[1] - y) < r for x, y in xy[box].tolist()):
                continue
            if self.clear(p, centres):
                chosen.append(p)
                xy = np.vstack([xy, [p]])
                if near is not None:
                    near.add(p)
        return chosen

    def _sized_candidates(
        self,
        graphs: RadiusGraphs,
        occupied: int,
        centres: np.ndarray,
        unfinished_goals: int,
        kept: list[tuple[float, float]],
        deadline: Deadline,
    ) -> list[tuple[float, float]]:
        """:meth:`candidates` for discs of different sizes: up to half of the spots from the
        graph of the largest radius (they hold any disc), the rest from the smallest's."""
        assert self.radii is not None
        small, big = float(self.radii.min()), float(self.radii.max())
        chosen = [p for p in kept if self.clear(p, centres, small)]
        for r, limit in ((big, self.max_spots // 2), (small, self.max_spots)):
            graph = graphs.problem.graph_for_radius(r, deadline)
            cands = _ranked_faces(graph, occupied, unfinished_goals)
            for _, _, f in cands:
                if len(chosen) >= limit:
                    break
                deadline.check()
                p = self._deep_point(graph, f, r)
                if p is None:
                    continue
                if any(math.hypot(p[0] - x, p[1] - y) < r for x, y in chosen):
                    continue
                if self.clear(p, centres, r):
                    chosen.append(p)
        return chosen

    def _deep_point(
        self, graph: RegionGraph, f: int, r: float | None = None
    ) -> tuple[float, float] | None:
        """Face ``f``'s deep point in the free space, remembered by the face's shape (and,
        discs of different sizes, the radius ``r`` of the graph)."""
        key: frozenset | tuple | None = face_key(graph, f)
        if key is not None and r is not None:
            key = (r, key)
        if key is not None and key in self._deep:
            return self._deep[key]
        poly = graph.face_polygon(f)
        p = None
        r_face = self.r if r is None else r
        space = self.space if r is None else self.space_for(r)
        if not poly.is_empty and poly.area > 0:
            p = deep_point(poly, r_face)
            if p is not None and not space.contains(shapely.Point(p)):
                p = None
        if key is not None:
            self._deep[key] = p
        return p

    def scores(
        self,
        pts: np.ndarray,
        goals_left: np.ndarray,
        walk_lines: shapely.Geometry | None,
        here: np.ndarray,
        reach: np.ndarray | float | None = None,
        r: float | None = None,
    ) -> list[float]:
        """Lower is better, per point of ``pts`` (``(K, 2)``), in one pass: goals covered (2
        each), walks near it (1), a little distance.

        Discs of different sizes: ``r`` is the parked disc's radius and ``reach[k]`` the
        distance within which it covers goal ``k`` (``r + r_k``); defaults ``r``, ``2r``."""
        r = self.r if r is None else r
        reach = 2 * r if reach is None else reach
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        cost = [0.0] * len(pts)
        if len(goals_left):
            d = np.hypot(goals_left[None, :, 0] - pts[:, 0:1], goals_left[None, :, 1] - pts[:, 1:2])
            covered = (d < reach).sum(axis=1).tolist()
            cost = [c + 2.0 * float(k) for c, k in zip(cost, covered, strict=True)]
        if walk_lines is not None and not walk_lines.is_empty:
            near = shapely.distance(walk_lines, shapely.points(pts)).tolist()
            cost = [c + max(0.0, 1.0 - x / (2 * r)) for c, x in zip(cost, near, strict=True)]
        far = np.hypot(pts[:, 0] - here[0], pts[:, 1] - here[1]).tolist()
        return [c + 0.02 * x / r for c, x in zip(cost, far, strict=True)]


def face_key(graph: RegionGraph, f: int) -> frozenset | None:
    """The shape of face ``f`` as a set of its boundary pieces (rounded): the vertex of each
    straight piece, the circle and angles of each arc.  Equal keys, equal faces (in the
    graphs of one free space); ``None`` without a subdivision."""
    sub = graph._sub
    if sub is None:
        return None
    items: list[tuple] = [(sub.origin, sub.scale)]
    for first in sub.face_cycles[f]:
        he = first
        while True:
            e = he >> 1
            c = int(sub.e_circle[e])
            if c < 0:
                u = sub.e_u[e] if he % 2 == 0 else sub.e_v[e]
                items.append((round(float(sub.vx[u]), 6), round(float(sub.vy[u]), 6)))
            else:
                cx, cy = sub.centers[c]
                items.append(
                    (
                        round(float(cx), 6),
                        round(float(cy), 6),
                        round(float(sub.e_t0[e]), 6),
                        round(float(sub.e_t1[e]), 6),
                        he % 2,
                    )
                )
            he = int(sub.he_next[he])
            if he == first:
                break
    return frozenset(items)


def _frame_map(graph: RegionGraph) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``(origin, rotation, scale)`` taking points into the subdivision's frame, or ``None``
    without a subdivision (the inverse of the map :func:`face_polygon`'s points get)."""
    sub = graph._sub
    if sub is None:
        return None
    ca, sa = math.cos(sub.rotation), math.sin(sub.rotation)
    back = np.array([[ca, -sa], [sa, ca]])  # the shapes' rotation back; its inverse is .T
    return np.asarray(sub.origin, dtype=float), back.T, float(sub.scale)


def _face_boxes(sub: Subdivision) -> np.ndarray:
    """``(F, 4)`` boxes ``x0, y0, x1, y1`` holding each face in the subdivision's frame: the
    origins of its straight half-edges, each arc's ends and the axis extremes it passes (so
    every drawn point of the face lies in its box); one pass over the half-edges."""
    n_faces = len(sub.face_cycles)
    boxes = np.empty((n_faces, 4))
    boxes[:, :2], boxes[:, 2:] = np.inf, -np.inf
    he = np.arange(len(sub.he_face))
    face = np.asarray(sub.he_face)
    keep = (face >= 0) & (face < n_faces)
    he, face = he[keep], face[keep]
    e = he >> 1
    circle = np.asarray(sub.e_circle)[e]
    line = circle < 0
    u = np.where(he % 2 == 0, np.asarray(sub.e_u)[e], np.asarray(sub.e_v)[e])
    vx, vy = np.asarray(sub.vx, float), np.asarray(sub.vy, float)
    x0 = np.where(line, vx[u], np.inf)
    y0 = np.where(line, vy[u], np.inf)
    x1 = np.where(line, vx[u], -np.inf)
    y1 = np.where(line, vy[u], -np.inf)
    arc = ~line
    if arc.any():
        c = circle[arc]
        cx, cy = np.asarray(sub.centers, float)[c].T
        rc = np.asarray(sub.radii, float)[c]
        t0, t1 = np.asarray(sub.e_t0, float)[e[arc]], np.asarray(sub.e_t1, float)[e[arc]]
        xs = [cx + rc * np.cos(t0), cx + rc * np.cos(t1)]
        ys = [cy + rc * np.sin(t0), cy + rc * np.sin(t1)]
        for k, (dx, dy) in enumerate(((1, 0), (0, 1), (-1, 0), (0, -1))):
            a = k * math.pi / 2
            passes = a + 2 * math.pi * np.ceil((t0 - a) / (2 * math.pi)) <= t1
            xs.append(np.where(passes, cx + dx * rc, np.nan))
            ys.append(np.where(passes, cy + dy * rc, np.nan))
        x0[arc], x1[arc] = np.nanmin(xs, axis=0), np.nanmax(xs, axis=0)
        y0[arc], y1[arc] = np.nanmin(ys, axis=0), np.nanmax(ys, axis=0)
    np.minimum.at(boxes[:, 0], face, x0)
    np.minimum.at(boxes[:, 1], face, y0)
    np.maximum.at(boxes[:, 2], face, x1)
    np.maximum.at(boxes[:, 3], face, y1)
    return boxes


class _NearSpots:
    """The chosen spots in the subdivision's frame: is a face box within ``r`` of one?"""

    def __init__(self, frame: tuple[np.ndarray, np.ndarray, float], r: float, xy: np.ndarray):
        self.origin, self.rotate, scale = frame
        self.scale = scale
        # a margin far above rounding: a box only counts as covered when clearly inside
        self.limit = (r / scale) * (1 - 1e-6)
        self.pts = self._into(xy)

    def _into(self, xy: np.ndarray) -> np.ndarray:
        local = (np.asarray(xy, dtype=float).reshape(-1, 2) - self.origin) / self.scale
        return local @ self.rotate

    def add(self, p: tuple[float, float]) -> None:
        self.pts = np.vstack([self.pts, self._into(np.asarray([p]))])

    def covers(self, box: np.ndarray, since: int = 0) -> bool:
        """Some spot (from number ``since`` on) has every point of ``box`` (slightly
        padded) closer than ``r``."""
        pts = self.pts[since:]
        if not len(pts):
            return False
        x0, y0, x1, y1 = box
        pad = 1e-6 * self.limit
        dx = np.maximum(np.abs(pts[:, 0] - (x0 - pad)), np.abs(pts[:, 0] - (x1 + pad)))
        dy = np.maximum(np.abs(pts[:, 1] - (y0 - pad)), np.abs(pts[:, 1] - (y1 + pad)))
        return bool((dx * dx + dy * dy < self.limit * self.limit).any())

    def covers_all(self, boxes: np.ndarray) -> np.ndarray:
        """:meth:`covers` of every box of ``boxes`` (``(F, 4)``) at once (the same sums)."""
        if not len(self.pts) or not len(boxes):
            return np.zeros(len(boxes), dtype=bool)
        pad = 1e-6 * self.limit
        px, py = self.pts[None, :, 0], self.pts[None, :, 1]
        x0, y0 = boxes[:, 0:1] - pad, boxes[:, 1:2] - pad
        x1, y1 = boxes[:, 2:3] + pad, boxes[:, 3:4] + pad
        dx = np.maximum(np.abs(px - x0), np.abs(px - x1))
        dy = np.maximum(np.abs(py - y0), np.abs(py - y1))
        return (dx * dx + dy * dy < self.limit * self.limit).any(axis=1)
