"""Shapely geometry as matplotlib patches (polygons with holes, multi-polygons)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.patches import PathPatch
from matplotlib.path import Path
from shapely.geometry import GeometryCollection, MultiPolygon, Polygon
from shapely.geometry.polygon import orient


def _ring_path(coords: Any) -> tuple[np.ndarray, list[int]]:
    pts = np.asarray(coords, dtype=float)[:, :2]
    codes = [Path.MOVETO] + [Path.LINETO] * (len(pts) - 2) + [Path.CLOSEPOLY]
    return pts, codes


def polygon_path(geom: Polygon | MultiPolygon | GeometryCollection) -> Path | None:
    """A compound matplotlib path of every polygon in ``geom`` (holes cut out), or None."""
    polys: list[Polygon]
    if isinstance(geom, Polygon):
        polys = [geom]
    elif isinstance(geom, MultiPolygon | GeometryCollection):
        polys = [g for g in geom.geoms if isinstance(g, Polygon)]
    else:
        polys = []
    verts: list[np.ndarray] = []
    codes: list[int] = []
    for poly in polys:
        if poly.is_empty:
            continue
        poly = orient(poly, sign=1.0)  # exterior counter-clockwise, holes clockwise
        for ring in [poly.exterior, *poly.interiors]:
            v, c = _ring_path(ring.coords)
            if len(v) < 3:
                continue
            verts.append(v)
            codes.extend(c)
    if not verts:
        return None
    return Path(np.vstack(verts), codes)


def polygon_patch(geom: Polygon | MultiPolygon | GeometryCollection, **kwargs: Any) -> PathPatch:
    """A patch for ``geom``; an empty patch (nothing drawn) if ``geom`` is empty."""
    path = polygon_path(geom)
    if path is None:
        path = Path(np.zeros((1, 2)), [Path.MOVETO])
    return PathPatch(path, **kwargs)
