"""Erosion of a polygon workspace by the disc radius: where a disc centre may be.

The free space of a polygon ``W`` (with holes) for discs of radius ``r`` is
``F = {x in W : dist(x, boundary of W) >= r}``.  It is bounded by the edges of ``W`` offset
inwards by exactly ``r`` and, at every reflex corner of ``W`` (a convex corner of a hole or
a notch of the outline), by an arc of radius ``r`` round that corner.

:func:`erode_polygon` builds ``F`` as ``W`` minus

* one rectangle per edge, the edge swept by ``r`` along its inward and outward normal: its
  long sides lie at distance exactly ``r``, so straight walls are eroded *exactly* (a disc
  touching a wall has its centre on the boundary of ``F``: it can leave the wall); at a
  convex corner the two rectangles cover the corner's whole ``r``-disc, so nothing else is
  needed there;
* one polygon per reflex corner that *contains* the corner's ``r``-disc: its edges are
  tangent to the circle, at ``QUARTER_SEGMENTS`` directions per quarter turn (vertex radius
  ``r / cos(pi / 256)``, overshoot ``7.6e-5 r``, the path finder's fine resolution and less
  than the region graph's inflation margin), plus an exact tangent towards every given
  ``touching`` point near the corner, so a disc touching a corner is on the boundary too.

So ``F`` computed here lies inside the true free space (sound: a walk in it never collides
with a wall) and contains every disc centre that touches the walls (tight); the only loss is
the sliver between a corner's arc and its tangent polygon, thinner than ``7.6e-5 r``.

References
----------
* J. Serra, *Image Analysis and Mathematical Morphology* (1982): erosion as the complement
  of the dilation of the complement, ``W - D_r = (W^c + D_r)^c``.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

#: Tangent directions per quarter turn of a reflex corner's containing polygon.
QUARTER_SEGMENTS = 64
_FINE = 4 * QUARTER_SEGMENTS


def erode_polygon(
    workspace: Polygon, r: float, touching: np.ndarray | None = None
) -> Polygon | MultiPolygon:
    """The free space of discs of radius ``r`` in ``workspace`` (see the module docstring).

    ``touching`` are points (disc centres) that get an exact tangent at every reflex corner
    they touch.  Returns a (possibly empty) polygon or multipolygon.
    """
    ws = shapely.orient_polygons(workspace)  # exterior CCW, holes CW: inside on the left
    rings = [np.asarray(ws.exterior.coords, dtype=float)[:-1]]
    rings += [np.asarray(h.coords, dtype=float)[:-1] for h in ws.interiors]
    pts = np.empty((0, 2)) if touching is None else np.asarray(touching, float).reshape(-1, 2)
    cutters = []
    for xy in rings:
        xy = _drop_repeats(xy)
        if len(xy) < 3:
            continue
        a, b = xy, np.roll(xy, -1, axis=0)
        d = b - a
        length = np.hypot(d[:, 0], d[:, 1])
        n = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None] * r  # inward (left) normal
        quads = np.stack([a - n, b - n, b + n, a + n], axis=1)
        cutters.extend(shapely.polygons(quads).tolist())
        # reflex corners: the boundary turns right there (inside on the left)
        prev = np.roll(d, 1, axis=0)
        turn = prev[:, 0] * d[:, 1] - prev[:, 1] * d[:, 0]
        for i in np.flatnonzero(turn < 0).tolist():
            cutters.append(_corner_polygon(xy[i], r, pts))
    if not cutters:
        return Polygon()
    free = shapely.difference(ws, shapely.union_all(cutters))
    parts = [p for p in shapely.get_parts(free) if p.geom_type == "Polygon" and p.area > 0.0]
    if not parts:
        return Polygon()
    return parts[0] if len(parts) == 1 else MultiPolygon(parts)


def _corner_polygon(v: np.ndarray, r: float, touching: np.ndarray) -> Polygon:
    """A polygon containing the disc of radius ``r`` round ``v``, tangent towards the
    ``touching`` points within reach (so those lie on its boundary, not inside)."""
    angles = np.arange(_FINE) * (2 * math.pi / _FINE)
    reach = r / math.cos(math.pi / _FINE)
    if len(touching):
        rel = touching - v
        near = np.hypot(rel[:, 0], rel[:, 1]) < reach * (1 + 1e-9)
        if near.any():
            extra = np.arctan2(rel[near, 1], rel[near, 0]) % (2 * math.pi)
            angles = np.unique(np.concatenate([angles, extra]))
    gap = np.diff(np.r_[angles, angles[0] + 2 * math.pi])
    keep = gap > 1e-12  # the same tangent given twice
    angles = angles[keep]
    gap = np.diff(np.r_[angles, angles[0] + 2 * math.pi])
    mid = angles + gap / 2
    rad = r / np.cos(gap / 2)
    xy = v + rad[:, None] * np.stack([np.cos(mid), np.sin(mid)], axis=1)
    return Polygon(xy)


def _drop_repeats(xy: np.ndarray) -> np.ndarray:
    keep = np.r_[True, np.any(xy[1:] != xy[:-1], axis=1)]
    xy = xy[keep]
    while len(xy) > 1 and np.all(xy[0] == xy[-1]):
        xy = xy[:-1]
    return xy
