"""Second stage: circles and walls -> vertices (snapped intersections) and edges (arcs, walls).

Near-tangent circle/circle and circle/wall pairs are resolved towards *overlap* (a forced
tiny lens of half-width ``MIN_HALF_CHORD`` times the smaller radius), which can only close
passages, never open one; so are circles nested a hair inside larger ones (``NEST_SLACK``).
Each circle has its own radius; vertices closer than ``SNAP * R`` (``R`` the smallest
radius) are merged.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from rearrange.geometry.region_graph.constants import (
    MIN_HALF_CHORD,
    NEST_SLACK,
    SNAP,
    TANGENT_SLACK,
    TWO_PI,
)
from rearrange.geometry.region_graph.records import Circles, Edges, Frame, Vertices, Walls


def find_vertices(frame: Frame, circles: Circles, walls: Walls) -> Vertices:
    """Ring corners, circle/circle and circle/wall intersections, snapped together."""
    R = frame.R
    pts = [walls.seg_a]  # ring vertices first: index s = start of segment s
    n_ring = len(walls.seg_a)
    cc_pts, cc_circ = _circle_circle_points(frame, circles)
    pts.append(cc_pts)
    # circle-segment intersections
    cs_pts, cs_circle, cs_seg, cs_t = _circle_segment_hits(R, circles, walls)
    pts.append(cs_pts)
    allp = np.vstack(pts)
    # snap: merge points closer than the snapping tolerance
    tol = SNAP * R
    tree = cKDTree(allp)
    close = tree.query_pairs(tol, output_type="ndarray")
    n = len(allp)
    if len(close):
        g = coo_matrix((np.ones(len(close)), (close[:, 0], close[:, 1])), shape=(n, n))
        _, lab = connected_components(g, directed=False)
        _uniq, first, inv = np.unique(lab, return_index=True, return_inverse=True)
        # keep the ring vertex (or first point) of each cluster as representative
        rep = allp[first]
        vid = inv
    else:
        rep = allp
        vid = np.arange(n)
    n_cc = len(cc_pts)
    return Vertices(
        vx=rep[:, 0].copy(),
        vy=rep[:, 1].copy(),
        ring_vid=vid[:n_ring],
        cc_vid=vid[n_ring : n_ring + n_cc],
        cc_circ=cc_circ,
        cs_vid=vid[n_ring + n_cc :],
        cs_circle=cs_circle,
        cs_seg=cs_seg,
        cs_t=cs_t,
    )


def _circle_circle_points(frame: Frame, circles: Circles) -> tuple[np.ndarray, np.ndarray]:
    """The two points of every pair of crossing circles, and the pair (near-tangent -> overlap).

    Equal radii: the points ``mid +- h perp`` of today.  Different radii ``R_i, R_j`` at
    distance ``d``: the radical line at ``a = (d^2 + R_i^2 - R_j^2) / 2d`` from ``c_i``.  A
    pair counts as crossing from external tangency (``d <= (R_i + R_j)(1 + TANGENT_SLACK)``)
    down to internal tangency (``d >= |R_i - R_j| - NEST_SLACK min(R_i, R_j)``): a circle
    nested a hair inside another gets a forced lens there, which closes the hair-thin
    crescent between them (sound) and keeps point location away from it.  Concentric and
    other clearly nested pairs do not cross; :mod:`.nesting` places them.

    References
    ----------
    P. Bourke, "Intersection of two circles", 1997 (the radical-line construction),
    https://paulbourke.net/geometry/circlesphere/
    """
    c, rad = circles.centers, circles.radii
    if frame.uniform:
        R = frame.R
        pairs = cKDTree(c).query_pairs(2 * R * (1 + TANGENT_SLACK), output_type="ndarray")
    else:
        reach = 2 * float(rad.max()) * (1 + TANGENT_SLACK)
        pairs = cKDTree(c).query_pairs(reach, output_type="ndarray")
        if len(pairs):
            ri, rj = rad[pairs[:, 0]], rad[pairs[:, 1]]
            d = np.hypot(*(c[pairs[:, 1]] - c[pairs[:, 0]]).T)
            cross = (d <= (ri + rj) * (1 + TANGENT_SLACK)) & (
                d >= np.abs(ri - rj) - NEST_SLACK * np.minimum(ri, rj)
            )
            pairs = pairs[cross & (d > 0)]
    if len(pairs) == 0:
        return np.empty((0, 2)), np.empty((0, 2), int)
    ci, cj = c[pairs[:, 0]], c[pairs[:, 1]]
    ri, rj = rad[pairs[:, 0]], rad[pairs[:, 1]]
    d_vec = cj - ci
    d = np.hypot(d_vec[:, 0], d_vec[:, 1])
    perp = np.stack([-d_vec[:, 1], d_vec[:, 0]], axis=1) / d[:, None]
    # equal radii: the midpoint and half chord of today
    h = np.sqrt(np.maximum(ri * ri - 0.25 * d * d, 0.0))
    base = 0.5 * (ci + cj)
    unequal = ri != rj
    if unequal.any():
        u = d_vec[unequal] / d[unequal, None]
        r_i, r_j, d_u = ri[unequal], rj[unequal], d[unequal]
        a_i = (d_u * d_u + (r_i - r_j) * (r_i + r_j)) / (2 * d_u)
        a_i = np.clip(a_i, -r_i, r_i)
        h[unequal] = np.sqrt(np.maximum(r_i * r_i - a_i * a_i, 0.0))
        base[unequal] = ci[unequal] + u * a_i[:, None]
    h = np.maximum(h, MIN_HALF_CHORD * np.minimum(ri, rj))
    p1 = base + perp * h[:, None]
    p2 = base - perp * h[:, None]
    return np.vstack([p1, p2]), np.concatenate([pairs, pairs])


def _circle_segment_hits(
    R: float, circles: Circles, walls: Walls
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Intersections of every circle with every wall segment (near-tangent -> overlap)."""
    a, b, c = walls.seg_a, walls.seg_b, circles.centers
    if len(a) == 0:
        return np.empty((0, 2)), np.empty(0, int), np.empty(0, int), np.empty(0)
    # candidate pairs: circle centre within its radius of the segment's bounding box
    reach = (circles.radii * (1 + TANGENT_SLACK))[:, None, None]
    lo = np.minimum(a, b)[None, :, :] - reach
    hi = np.maximum(a, b)[None, :, :] + reach
    inside = (
        (c[:, None, 0] >= lo[:, :, 0])
        & (c[:, None, 0] <= hi[:, :, 0])
        & (c[:, None, 1] >= lo[:, :, 1])
        & (c[:, None, 1] <= hi[:, :, 1])
    )
    ci, si = np.nonzero(inside)
    if len(ci) == 0:
        return np.empty((0, 2)), np.empty(0, int), np.empty(0, int), np.empty(0)
    A, B, C = a[si], b[si], c[ci]
    d = B - A
    L = np.hypot(d[:, 0], d[:, 1])
    u = d / L[:, None]
    t0 = np.einsum("ij,ij->i", C - A, u)  # foot of the perpendicular, in length units
    foot = A + u * t0[:, None]
    dist = np.hypot(C[:, 0] - foot[:, 0], C[:, 1] - foot[:, 1])
    Rc = circles.radii[ci]
    near = dist <= Rc * (1 + TANGENT_SLACK)
    h = np.sqrt(np.maximum(Rc * Rc - dist * dist, 0.0))
    h = np.maximum(h, MIN_HALF_CHORD * Rc)
    out_p, out_c, out_s, out_t = [], [], [], []
    slack = SNAP * R
    for sign in (-1.0, 1.0):
        t = t0 + sign * h
        ok = near & (t >= -slack) & (t <= L + slack)
        tt = np.clip(t[ok], 0.0, L[ok])
        out_p.append(A[ok] + u[ok] * tt[:, None])
        out_c.append(ci[ok])
        out_s.append(si[ok])
        out_t.append(tt / L[ok])
    return (
        np.vstack(out_p),
        np.concatenate(out_c),
        np.concatenate(out_s),
        np.concatenate(out_t),
    )


def split_edges(frame: Frame, circles: Circles, walls: Walls, verts: Vertices) -> Edges:
    """Arcs between consecutive vertices on each circle (kept if inside C) and wall pieces."""
    rad = circles.radii
    cx, cy = circles.centers[:, 0], circles.centers[:, 1]
    m = len(circles.centers)
    vx, vy = verts.vx, verts.vy
    # vertices on circles
    circ = np.concatenate([verts.cc_circ[:, 0], verts.cc_circ[:, 1], verts.cs_circle])
    vids = np.concatenate([verts.cc_vid, verts.cc_vid, verts.cs_vid])
    ang = np.arctan2(vy[vids] - cy[circ], vx[vids] - cx[circ]) % TWO_PI
    order = np.lexsort((ang, circ))
    circ, vids, ang = circ[order], vids[order], ang[order]
    # drop repeated vertices along a circle
    keep = np.ones(len(circ), bool)
    keep[1:] = (circ[1:] != circ[:-1]) | (vids[1:] != vids[:-1])
    circ, vids, ang = circ[keep], vids[keep], ang[keep]
    # circles with no vertex at all: one artificial vertex at angle 0
    lonely = np.setdiff1d(np.arange(m), circ)
    if len(lonely):
        new_ids = np.arange(len(vx), len(vx) + len(lonely))
        vx = np.concatenate([vx, cx[lonely] + rad[lonely]])
        vy = np.concatenate([vy, cy[lonely]])
        circ = np.concatenate([circ, lonely])
        vids = np.concatenate([vids, new_ids])
        ang = np.concatenate([ang, np.zeros(len(lonely))])
        order = np.lexsort((ang, circ))
        circ, vids, ang = circ[order], vids[order], ang[order]
    # consecutive pairs per circle, cyclically
    nxt = np.arange(1, len(circ) + 1)
    last = np.ones(len(circ), bool)
    last[:-1] = circ[1:] != circ[:-1]
    first_idx = np.flatnonzero(np.r_[True, circ[1:] != circ[:-1]])
    group_first = np.repeat(first_idx, np.diff(np.r_[first_idx, len(circ)]))
    nxt[last] = group_first[last]
    a0 = ang
    a1 = ang[nxt]
    a1 = np.where(a1 <= a0, a1 + TWO_PI, a1)
    single = nxt == np.arange(len(circ))
    a1 = np.where(single, a0 + TWO_PI, a1)
    # keep arcs whose midpoint lies inside the free space
    mid = 0.5 * (a0 + a1)
    mx = cx[circ] + rad[circ] * np.cos(mid)
    my = cy[circ] + rad[circ] * np.sin(mid)
    inside = shapely.contains_xy(frame.free, mx, my)
    arc_u = vids[inside]
    arc_v = vids[nxt][inside]
    arc_c = circ[inside]
    arc_t0 = a0[inside]
    arc_t1 = a1[inside]
    # wall pieces: every segment split at the circle hits on it
    n_seg = len(walls.seg_a)
    seg_ids = np.concatenate([np.arange(n_seg), np.arange(n_seg), verts.cs_seg])
    seg_t = np.concatenate([np.zeros(n_seg), np.ones(n_seg), verts.cs_t])
    seg_v = np.concatenate([verts.ring_vid, verts.ring_vid[walls.seg_next_vertex], verts.cs_vid])
    order = np.lexsort((seg_t, seg_ids))
    seg_ids, seg_t, seg_v = seg_ids[order], seg_t[order], seg_v[order]
    same = seg_ids[1:] == seg_ids[:-1]
    w_u = seg_v[:-1][same]
    w_v = seg_v[1:][same]
    nondeg = w_u != w_v
    w_u, w_v = w_u[nondeg], w_v[nondeg]
    n_w = len(w_u)
    return Edges(
        vx=vx,
        vy=vy,
        e_u=np.concatenate([arc_u, w_u]).astype(np.int64),
        e_v=np.concatenate([arc_v, w_v]).astype(np.int64),
        e_circle=np.concatenate([arc_c, -np.ones(n_w, int)]).astype(np.int64),
        e_t0=np.concatenate([arc_t0, np.zeros(n_w)]),
        e_t1=np.concatenate([arc_t1, np.zeros(n_w)]),
    )
