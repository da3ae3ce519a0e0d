"""Face shapes: a face's cycles with their arcs sampled, as a shapely polygon (for drawing)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from rearrange.geometry.region_graph.records import Subdivision


def cycle_points(sub: Subdivision, first_he: int, per_radian: float = 24.0) -> np.ndarray:
    """The points of the cycle through ``first_he``, rotated back by ``sub.rotation``."""
    pts = []
    he = first_he
    while True:
        e = he >> 1
        c = sub.e_circle[e]
        if c < 0:
            u = sub.e_u[e] if he % 2 == 0 else sub.e_v[e]
            pts.append((sub.vx[u], sub.vy[u]))
        else:
            t0, t1 = sub.e_t0[e], sub.e_t1[e]
            k = max(2, math.ceil((t1 - t0) * per_radian))
            ts = np.linspace(t0, t1, k + 1)[:-1] if he % 2 == 0 else np.linspace(t1, t0, k + 1)[:-1]
            cx, cy = sub.centers[c]
            rc = sub.radii[c]
            pts.extend(
                zip(
                    (cx + rc * np.cos(ts)).tolist(),
                    (cy + rc * np.sin(ts)).tolist(),
                    strict=False,
                )
            )
        he = int(sub.he_next[he])
        if he == first_he:
            break
    ca, sa = math.cos(sub.rotation), math.sin(sub.rotation)
    xy = np.asarray(pts) @ np.array([[ca, -sa], [sa, ca]])
    if sub.origin != (0.0, 0.0) or sub.scale != 1.0:
        xy = xy * sub.scale + np.asarray(sub.origin)
    return xy


def face_polygon(sub: Subdivision, f: int) -> Polygon:
    """Face ``f`` as a polygon: its outer cycle with its inner cycles as holes."""
    cycles = sub.face_cycles[f]
    if not cycles:
        return Polygon()
    rings = [cycle_points(sub, he) for he in cycles]
    shell, holes = rings[0], [r for r in rings[1:] if len(r) >= 3]
    poly = Polygon(shell, holes)
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
        if poly.geom_type != "Polygon":
            parts = [g for g in getattr(poly, "geoms", []) if g.geom_type == "Polygon"]
            poly = max(parts, key=lambda g: g.area) if parts else Polygon()
    return poly
