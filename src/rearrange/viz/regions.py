"""Draw a region graph: faces shaded by how many poses cover them, adjacency over face points."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import shapely
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Colormap, Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import PathPatch

from rearrange.viz import style
from rearrange.viz.instance import Z_ADJACENCY, Z_REGIONS
from rearrange.viz.shapes import polygon_patch


class RegionGraphLike(Protocol):
    """The part of :class:`rearrange.geometry.region_graph.RegionGraph` a picture needs."""

    n_faces: int
    neighbors: Any

    def face_polygon(self, f: int) -> Any: ...
    def face_depth(self, f: int) -> int: ...
    def face_point(self, f: int) -> tuple[float, float]: ...


@dataclass
class RegionArtists:
    """The artists :func:`draw_regions` added, and the colour scale (for a colorbar)."""

    faces: list[PathPatch] = field(default_factory=list)
    depths: list[int] = field(default_factory=list)
    adjacency: LineCollection | None = None
    points: Line2D | None = None
    mappable: ScalarMappable | None = None


def depth_scale(max_depth: int, cmap: str | Colormap = style.REGION_CMAP) -> ScalarMappable:
    """A discrete colour scale, one colour per depth ``0..max_depth`` (lightest = 0)."""
    base = colormaps[cmap] if isinstance(cmap, str) else cmap
    levels = max(max_depth, 0) + 1
    # skip the near-white start and the near-black end of sequential colormaps
    colors = base(np.linspace(0.08, 0.85, levels)) if levels > 1 else base([0.08])
    from matplotlib.colors import ListedColormap

    mappable = ScalarMappable(
        norm=Normalize(vmin=-0.5, vmax=levels - 0.5), cmap=ListedColormap(colors)
    )
    mappable.set_array(np.arange(levels))
    return mappable


def _shared_midpoint(face_a: Any, face_b: Any) -> tuple[float, float] | None:
    """The middle of the longest piece of boundary two faces share, or None."""
    if face_a is None or face_b is None or face_a.is_empty or face_b.is_empty:
        return None
    x0, y0, x1, y1 = face_a.bounds
    eps = 1e-6 * max(x1 - x0, y1 - y0, 1e-12)
    shared = face_b.boundary.intersection(face_a.buffer(eps))
    if shared.is_empty or shared.length <= 0:
        return None
    if hasattr(shared, "geoms"):  # several pieces: take the longest
        shared = max(shared.geoms, key=lambda g: g.length)
    p = shared.interpolate(0.5, normalized=True)
    return (p.x, p.y)


class FaceRouter:
    """Polylines that stay inside one face; the face's triangulation is built once, lazily."""

    def __init__(self, face: Any) -> None:
        self.face = face
        x0, y0, x1, y1 = face.bounds
        self.room = face.buffer(1e-6 * max(x1 - x0, y1 - y0, 1e-12))
        shapely.prepare(self.room)
        self._tris: np.ndarray | None = None
        self._corners: list[np.ndarray] = []
        self._by_edge: dict[tuple[Any, Any], list[int]] = {}

    def fits(self, p: Sequence[float], q: Sequence[float]) -> bool:
        """Does the straight segment ``p``-``q`` stay inside the face?"""
        return bool(self.room.covers(shapely.LineString([p, q])))

    @staticmethod
    def _key(c: np.ndarray, i: int) -> tuple[Any, Any]:
        a, b = tuple(c[i]), tuple(c[(i + 1) % 3])
        return (a, b) if a <= b else (b, a)

    def _triangulate(self) -> np.ndarray:
        if self._tris is None:
            tris = shapely.get_parts(shapely.constrained_delaunay_triangles(self.face))
            self._tris = np.asarray(tris, dtype=object)
            self._corners = [np.round(np.asarray(t.exterior.coords)[:3], 12) for t in tris]
            for k, c in enumerate(self._corners):
                for i in range(3):
                    self._by_edge.setdefault(self._key(c, i), []).append(k)
        return self._tris

    def route(self, a: Sequence[float], b: Sequence[float]) -> np.ndarray:
        """A polyline from ``a`` to ``b`` inside the face (``a``, ``b`` in or on it).

        A straight segment when it fits; otherwise the triangles (constrained Delaunay) from
        ``a``'s to ``b``'s are joined through the midpoints of their shared edges, and the
        chain is pulled tight wherever a straight cut stays inside.
        """
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        if self.fits(a, b):
            return np.asarray([a, b])
        tris = self._triangulate()
        if len(tris) == 0:
            return np.asarray([a, b])
        start = int(np.argmin(shapely.distance(tris, shapely.Point(a))))
        goal = int(np.argmin(shapely.distance(tris, shapely.Point(b))))
        via: dict[int, tuple[int, np.ndarray]] = {start: (-1, a)}
        queue = deque([start])
        while queue and goal not in via:
            k = queue.popleft()
            c = self._corners[k]
            for i in range(3):
                for nb in self._by_edge[self._key(c, i)]:
                    if nb not in via:
                        via[nb] = (k, (c[i] + c[(i + 1) % 3]) / 2)
                        queue.append(nb)
        if goal not in via:
            return np.asarray([a, b])
        chain = [b]
        k = goal
        while k != start:
            k, point = via[k]
            chain.append(point)
        chain.append(a)
        chain.reverse()
        out = [chain[0]]  # string pulling: jump to the farthest point still in plain sight
        i = 0
        while i < len(chain) - 1:
            j = len(chain) - 1
            while j > i + 1 and not self.fits(chain[i], chain[j]):
                j -= 1
            out.append(chain[j])
            i = j
        return np.asarray(out)


def route_inside(face: Any, a: Sequence[float], b: Sequence[float]) -> np.ndarray:
    """A polyline from ``a`` to ``b`` that stays inside ``face`` (see :class:`FaceRouter`)."""
    return FaceRouter(face).route(a, b)


def adjacency_polyline(
    face_a: Any,
    face_b: Any,
    point_a: np.ndarray,
    point_b: np.ndarray,
    routers: tuple[FaceRouter, FaceRouter] | None = None,
) -> np.ndarray:
    """A line from ``point_a`` to ``point_b`` through the middle of the faces' shared boundary.

    Each half runs inside its own face (see :class:`FaceRouter`; pass ``routers`` to reuse
    them), so the drawn edge never cuts across walls, holes or other faces, as a straight
    line between the face points of two non-convex faces (crescents, an L-shaped room) would.
    """
    mid = _shared_midpoint(face_a, face_b)
    if mid is None:
        return np.asarray([point_a, point_b], dtype=float)
    ra, rb = routers if routers is not None else (FaceRouter(face_a), FaceRouter(face_b))
    first = ra.route(point_a, mid)
    second = rb.route(mid, point_b)
    return np.vstack([first, second[1:]])


def draw_regions(
    ax: Axes,
    graph: RegionGraphLike,
    *,
    cmap: str | Colormap = style.REGION_CMAP,
    adjacency: bool = True,
    points: bool = True,
    alpha: float = 1.0,
) -> RegionArtists:
    """Draw the faces of ``graph`` shaded by depth, and its adjacency as a graph.

    Each face is filled with the colour of its depth (the number of poses whose 2r-disc
    covers it); adjacent faces are joined by a thin line between their face points.  Returns
    the artists and a ``mappable`` for ``fig.colorbar``.
    """
    n = int(graph.n_faces)
    depths = [int(graph.face_depth(f)) for f in range(n)]
    scale = depth_scale(max(depths, default=0), cmap)
    art = RegionArtists(depths=depths, mappable=scale)
    polys = [graph.face_polygon(f) for f in range(n)]
    for f in range(n):
        patch = polygon_patch(
            polys[f],
            facecolor=scale.to_rgba(depths[f]),
            edgecolor="#ffffff",
            linewidth=0.4,
            alpha=alpha,
            zorder=Z_REGIONS,
            gid=f"face-{f}",
        )
        ax.add_artist(patch)  # not add_patch: data limits are updated once, below
        art.faces.append(patch)
    if n:
        bounds = np.asarray([p.bounds for p in polys if not p.is_empty], dtype=float)
        if len(bounds):
            ax.update_datalim([bounds[:, :2].min(axis=0), bounds[:, 2:].max(axis=0)])
            ax.autoscale_view()
    pts = np.asarray([graph.face_point(f) for f in range(n)], dtype=float).reshape(-1, 2)
    if adjacency and n:
        routers: dict[int, FaceRouter] = {}

        def router(f: int) -> FaceRouter:
            if f not in routers:
                routers[f] = FaceRouter(polys[f])
            return routers[f]

        segs = [
            adjacency_polyline(polys[f], polys[g], pts[f], pts[g], (router(f), router(int(g))))
            for f in range(n)
            for g in graph.neighbors[f]
            if f < int(g) < n
        ]
        lc = LineCollection(
            segs,
            colors=style.ADJACENCY_EDGE,
            linewidths=0.7,
            alpha=0.8,
            zorder=Z_ADJACENCY,
            gid="adjacency",
        )
        ax.add_collection(lc)
        art.adjacency = lc
    if points and n:
        (dots,) = ax.plot(
            pts[:, 0],
            pts[:, 1],
            linestyle="none",
            marker="o",
            markersize=2.2,
            color=style.ADJACENCY_EDGE,
            zorder=Z_ADJACENCY,
            gid="face-points",
        )
        art.points = dots
    return art
