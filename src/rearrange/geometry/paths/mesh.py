"""A triangulated piece of free space and shortest routes through it.

GEOS's constrained Delaunay triangulation of the piece, Dijkstra (scipy) on the graph of
triangles sharing an edge, and the funnel algorithm that pulls the string tight through the
triangle channel.

References
----------
* D. Lee and F. Preparata, "Euclidean shortest paths in the presence of rectilinear
  barriers", Networks 14 (1984) (the funnel algorithm); M. Mononen, "Simple stupid funnel
  algorithm" (2010), the variant used here.
* E. W. Dijkstra, "A note on two problems in connexion with graphs", Numer. Math. 1 (1959).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

Point = tuple[float, float]


class Mesh:
    """A triangulated free space: vertices, triangles, adjacency, and routing in it."""

    def __init__(self, verts: np.ndarray, tris: np.ndarray) -> None:
        self.verts = verts
        self.tris = tris
        a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
        self.centroids = (a + b + c) / 3.0
        # edges of every triangle; an edge shared by two triangles joins them
        e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
        e.sort(axis=1)
        owner = np.tile(np.arange(len(tris)), 3)
        key = e[:, 0] * len(verts) + e[:, 1]
        order = np.argsort(key, kind="stable")
        ks = key[order]
        same = np.flatnonzero(ks[1:] == ks[:-1])
        t1, t2 = owner[order[same]], owner[order[same + 1]]
        ea = e[order[same]]
        mid = (verts[ea[:, 0]] + verts[ea[:, 1]]) / 2.0
        w = np.hypot(*(self.centroids[t1] - mid).T) + np.hypot(*(self.centroids[t2] - mid).T)
        w += 1e-12 + 1e-9 * float(np.abs(verts).max(initial=1.0))  # no zero weights in csgraph
        n = len(tris)
        self.graph = csr_matrix((np.r_[w, w], (np.r_[t1, t2], np.r_[t2, t1])), shape=(n, n))
        # edge-line data for point location: inward unit normals and offsets
        pts = np.stack([a, b, c], axis=1)  # (T, 3, 2)
        nxt = np.roll(pts, -1, axis=1)
        ed = nxt - pts
        length = np.hypot(ed[..., 0], ed[..., 1])
        length[length == 0] = 1.0
        area2 = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
            c[:, 0] - a[:, 0]
        )
        sign = np.where(area2 >= 0, 1.0, -1.0)[:, None]
        self.normals = (
            sign[..., None] * np.stack([-ed[..., 1], ed[..., 0]], axis=2) / length[..., None]
        )
        self.offsets = np.einsum("tkj,tkj->tk", self.normals, pts)
        # a zero-area triangle holds no point: never locate one in it
        scale = float(np.abs(verts).max(initial=1.0))
        self.offsets[np.abs(area2) <= 1e-14 * scale * scale] = np.inf

    @classmethod
    def build(cls, space: shapely.Geometry) -> Mesh | None:
        tri = shapely.constrained_delaunay_triangles(space)
        parts = shapely.get_parts(tri)
        if len(parts) == 0:
            return None
        coords = shapely.get_coordinates(parts)
        if len(coords) != 4 * len(parts):
            parts = parts[shapely.get_num_coordinates(parts) == 4]
            coords = shapely.get_coordinates(parts)
        corners = coords.reshape(-1, 4, 2)[:, :3, :].reshape(-1, 2)
        order = np.lexsort((corners[:, 1], corners[:, 0]))
        ordered = corners[order]
        fresh = np.r_[True, np.any(ordered[1:] != ordered[:-1], axis=1)]
        inverse = np.empty(len(corners), dtype=np.int64)
        inverse[order] = np.cumsum(fresh) - 1
        verts = ordered[fresh]
        tris = inverse.reshape(-1, 3)
        return cls(verts, tris)

    def locate(self, p: Point) -> tuple[int, float]:
        """The triangle holding ``p`` most deeply and that depth (negative: outside by)."""
        depth = (np.einsum("tkj,j->tk", self.normals, np.asarray(p)) - self.offsets).min(axis=1)
        t = int(np.argmax(depth))
        return t, float(depth[t])

    def route(self, s: Point, g: Point, tol: float, space: shapely.Geometry) -> list[Point] | None:
        """Shortest-channel route from ``s`` to ``g``, string-pulled; ``None`` if apart."""
        head: list[Point] = []
        tail: list[Point] = []
        ts, ds = self.locate(s)
        if ds < -tol:  # outside the triangulated space: step onto it first
            s2 = nearest_on(space, s)
            head = [s]
            s = s2
            ts, ds = self.locate(s)
            if ds < -tol:
                return None
        tg, dg = self.locate(g)
        if dg < -tol:
            g2 = nearest_on(space, g)
            tail = [g]
            g = g2
            tg, dg = self.locate(g)
            if dg < -tol:
                return None
        if ts == tg:
            chain = [ts]
        else:
            dist, pred = dijkstra(self.graph, directed=False, indices=ts, return_predecessors=True)
            if not math.isfinite(dist[tg]):
                return None
            chain = [tg]
            while chain[-1] != ts:
                chain.append(int(pred[chain[-1]]))
            chain.reverse()
        portals = self._portals(chain, s, g)
        core = funnel(portals)
        return head + core + tail

    def _portals(self, chain: list[int], s: Point, g: Point) -> list[tuple[Point, Point]]:
        """(left, right) portal endpoints along the channel, bracketed by the endpoints."""
        out: list[tuple[Point, Point]] = [(s, s)]
        if len(chain) > 1:
            V = self.verts
            ch = np.asarray(chain)
            A, B = self.tris[ch[:-1]], self.tris[ch[1:]]
            rows = np.arange(len(A))
            ia = np.argmin((A[:, :, None] == B[:, None, :]).any(axis=2), axis=1)
            ib = np.argmin((B[:, :, None] == A[:, None, :]).any(axis=2), axis=1)
            wa, wb = A[rows, ia], B[rows, ib]
            u, v = A[rows, (ia + 1) % 3], A[rows, (ia + 2) % 3]
            pu, pv = V[u], V[v]
            e = pv - pu
            da, db = V[wa] - pu, V[wb] - pu
            side = e[:, 0] * da[:, 1] - e[:, 1] * da[:, 0]
            side_b = e[:, 0] * db[:, 1] - e[:, 1] * db[:, 0]
            side = np.where(side == 0.0, -side_b, side)
            left = np.where(side > 0, v, u)
            right = np.where(side > 0, u, v)
            lp = [tuple(p) for p in V[left].tolist()]
            rp = [tuple(p) for p in V[right].tolist()]
            out.extend(zip(lp, rp, strict=True))
        out.append((g, g))
        return out


def funnel(portals: list[tuple[Point, Point]]) -> list[Point]:
    """The taut string through ``portals`` (the simple stupid funnel algorithm).

    ``portals[0]`` and ``portals[-1]`` are the start and goal (both sides equal); every portal
    in between is a channel edge given as (left, right) seen in the direction of travel.
    The string bends only at portal endpoints and stays inside the channel.
    """
    apex = left = right = portals[0][0]
    ax, ay = apex
    lx, ly = left
    rx, ry = right
    apex_i = left_i = right_i = 0
    path = [apex]
    i = 1
    n = len(portals)
    while i < n:
        pl, pr = portals[i]
        # tighten the right side: is pr left of (or on) the ray apex -> right?
        px, py = pr
        if (rx - ax) * (py - ay) - (ry - ay) * (px - ax) >= 0.0:
            if apex == right or (lx - ax) * (py - ay) - (ly - ay) * (px - ax) < 0.0:
                right, right_i, rx, ry = pr, i, px, py
            else:  # right crosses left: left becomes the new apex
                path.append(left)
                apex, apex_i, ax, ay = left, left_i, lx, ly
                right, right_i, rx, ry = left, left_i, lx, ly
                i = apex_i + 1
                continue
        # tighten the left side: is pl right of (or on) the ray apex -> left?
        px, py = pl
        if (lx - ax) * (py - ay) - (ly - ay) * (px - ax) <= 0.0:
            if apex == left or (rx - ax) * (py - ay) - (ry - ay) * (px - ax) > 0.0:
                left, left_i, lx, ly = pl, i, px, py
            else:  # left crosses right: right becomes the new apex
                path.append(right)
                apex, apex_i, ax, ay = right, right_i, rx, ry
                left, left_i, lx, ly = right, right_i, rx, ry
                i = apex_i + 1
                continue
        i += 1
    goal = portals[-1][0]
    if path[-1] != goal:
        path.append(goal)
    return path


def nearest_on(space: shapely.Geometry, p: Point) -> Point:
    """The point of ``space`` nearest to ``p``."""
    q = shapely.shortest_line(space, shapely.Point(p))
    x, y = shapely.get_coordinates(q)[0]
    return (float(x), float(y))
