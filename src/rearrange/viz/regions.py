"""Draw a region graph: faces shaded by how many poses cover them, adjacency over face points."""

from __future__ import annotations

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
    """The part of :class:`rearrange.geometry.arrangement.RegionGraph` a picture needs."""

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


def adjacency_polyline(
    face_a: Any, face_b: Any, point_a: np.ndarray, point_b: np.ndarray
) -> np.ndarray:
    """A line from ``point_a`` to ``point_b`` through the middle of the faces' shared boundary.

    Going through the shared arc keeps the drawn edge from cutting across walls or other
    faces, as a straight line between two face points of non-convex faces would.
    """
    a = shapely.geometry.Polygon() if face_a is None else face_a
    b = shapely.geometry.Polygon() if face_b is None else face_b
    mid = None
    if not a.is_empty and not b.is_empty:
        x0, y0, x1, y1 = a.bounds
        eps = 1e-6 * max(x1 - x0, y1 - y0, 1e-12)
        shared = b.boundary.intersection(a.buffer(eps))
        if not shared.is_empty and shared.length > 0:
            if hasattr(shared, "geoms"):  # several pieces: take the longest
                shared = max(shared.geoms, key=lambda g: g.length)
            p = shared.interpolate(0.5, normalized=True)
            mid = (p.x, p.y)
    if mid is None:
        return np.asarray([point_a, point_b], dtype=float)
    return np.asarray([point_a, mid, point_b], dtype=float)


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
    for f in range(n):
        patch = polygon_patch(
            graph.face_polygon(f),
            facecolor=scale.to_rgba(depths[f]),
            edgecolor="#ffffff",
            linewidth=0.4,
            alpha=alpha,
            zorder=Z_REGIONS,
            gid=f"face-{f}",
        )
        ax.add_patch(patch)
        art.faces.append(patch)
    pts = np.asarray([graph.face_point(f) for f in range(n)], dtype=float).reshape(-1, 2)
    if adjacency and n:
        polys = [graph.face_polygon(f) for f in range(n)]
        segs = [
            adjacency_polyline(polys[f], polys[g], pts[f], pts[g])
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
