"""Nesting of components by ray shooting: which face (or cycle) a leftward ray first meets.

:func:`shoot_left` is also the core of point location (:mod:`.location`): the face holding
a point is the face on the left of the first half-edge a ray towards ``-x`` hits.
"""

from __future__ import annotations

import math

import numpy as np

from rearrange.geometry.region_graph.constants import SNAP, TWO_PI
from rearrange.geometry.region_graph.records import Circles, Edges, Frame, HalfEdges

#: Rays of several components are shot together, up to about this many (ray, edge) pairs.
PAIRS_PER_BATCH = 200_000


def nest_components(
    frame: Frame,
    circles: Circles,
    edges: Edges,
    half: HalfEdges,
    he_cycle: np.ndarray,
    neg: np.ndarray,
    cyc_comp: np.ndarray,
    vcomp: np.ndarray,
    cyc_face: np.ndarray,
) -> None:
    """Give every component's outer (negative) cycle the face that contains it, in place.

    A ray shot towards -x from the component's leftmost point hits either a bounded face
    (positive cycle), the outer cycle of another component (then the parent of that
    component), or nothing (the unbounded face).  The rays are shot in vectorised batches.
    """
    edge_comp = vcomp[edges.e_u]
    comps = cyc_comp[neg]
    x0 = np.empty(len(neg))
    y0 = np.empty(len(neg))
    for k, comp in enumerate(comps.tolist()):
        x0[k], y0[k] = leftmost_point(circles, edges, np.flatnonzero(edge_comp == comp))
    # all rays in batches of about PAIRS_PER_BATCH (origin, edge of another component)
    # pairs: per origin the same candidates in the same order as one ray at a time
    n_e = len(edge_comp)
    step = max(1, PAIRS_PER_BATCH // max(n_e, 1))
    hit = np.empty(len(neg), np.int64)
    for lo in range(0, len(neg), step):
        frame.deadline.check()
        k = np.arange(lo, min(lo + step, len(neg)))
        pair_o = np.repeat(np.arange(len(k)), n_e)
        pair_e = np.tile(np.arange(n_e), len(k))
        other = edge_comp[pair_e] != comps[k][pair_o]
        hit[k] = shoot_left(
            frame.R, circles, edges, half, x0[k], y0[k], pair_o[other], pair_e[other]
        )
    ref: dict[int, tuple[str, int]] = {}
    for cyc_id, he in zip(neg.tolist(), hit.tolist(), strict=True):
        if he < 0:
            ref[cyc_id] = ("face", -1)
        elif cyc_face[he_cycle[he]] >= 0:
            ref[cyc_id] = ("face", int(cyc_face[he_cycle[he]]))
        else:
            ref[cyc_id] = ("cycle", int(he_cycle[he]))

    def resolve(cid: int, depth: int = 0) -> int:
        kind, val = ref[cid]
        if kind == "face" or depth > len(ref):
            return val if kind == "face" else -1
        return resolve(val, depth + 1)

    for cid in ref:
        cyc_face[cid] = resolve(cid)


def leftmost_point(circles: Circles, edges: Edges, which: np.ndarray) -> tuple[float, float]:
    """The leftmost point of the edges ``which`` (arcs may reach past their end vertices)."""
    e_u, e_v = edges.e_u[which], edges.e_v[which]
    xs = [edges.vx[e_u], edges.vx[e_v]]
    ys = [edges.vy[e_u], edges.vy[e_v]]
    arcs = which[edges.e_circle[which] >= 0]
    if len(arcs):
        t0, t1 = edges.e_t0[arcs], edges.e_t1[arcs]
        target = np.where(t0 <= math.pi, math.pi, 3 * math.pi)
        spans = (t0 <= target) & (target <= t1)
        k = edges.e_circle[arcs[spans]]
        c = circles.centers[k]
        xs.append(c[:, 0] - circles.radii[k])
        ys.append(c[:, 1])
    x = np.concatenate(xs)
    y = np.concatenate(ys)
    i = int(np.argmin(x))
    return float(x[i]), float(y[i])


def shoot_left(
    R: float,
    circles: Circles,
    edges: Edges,
    half: HalfEdges,
    x0: np.ndarray,
    y0: np.ndarray,
    pair_o: np.ndarray,
    pair_e: np.ndarray,
) -> np.ndarray:
    """For rays from ``(x0[k], y0[k])`` towards -x, the half-edge first hit.

    Only the candidate edges ``pair_e`` of origin ``pair_o`` are tested; ``R`` (the smallest
    circle radius) scales the tolerance, each arc is met at its own circle's radius.  Returns, per
    origin, the hit half-edge that has the ray's origin on its left (-1: no hit).  A hit
    on a vertex is resolved by the angular wedge at that vertex.
    """
    vx, vy = edges.vx, edges.vy
    tol = SNAP * R * 10
    n_o = len(x0)
    eu, ev = edges.e_u[pair_e], edges.e_v[pair_e]
    circ = edges.e_circle[pair_e]
    X0, Y0 = x0[pair_o], y0[pair_o]
    hits_x, hits_he, hits_o = [], [], []
    # wall segments (forward half-edge going down has +x on its left)
    w = circ < 0
    if w.any():
        ax, ay = vx[eu[w]], vy[eu[w]]
        bx, by = vx[ev[w]], vy[ev[w]]
        yy, xx = Y0[w], X0[w]
        cross = (ay > yy) != (by > yy)
        with np.errstate(divide="ignore", invalid="ignore"):
            xh = ax + (yy - ay) * (bx - ax) / (by - ay)
        ok = cross & (xh < xx - tol)
        hits_x.append(xh[ok])
        hits_he.append(2 * pair_e[w][ok] + np.where(by[ok] < ay[ok], 0, 1))
        hits_o.append(pair_o[w][ok])
    a = ~w
    if a.any():
        ea = pair_e[a]
        c = circles.centers[circ[a]]
        Rc = circles.radius_of(circ[a])
        dy = Y0[a] - c[:, 1]
        dx = np.sqrt(np.maximum(Rc * Rc - dy * dy, 0.0))
        live = np.abs(dy) < Rc * (1 - 1e-12)
        t0, t1 = edges.e_t0[ea], edges.e_t1[ea]
        for sign in (-1.0, 1.0):
            xh = c[:, 0] + sign * dx
            phi = np.arctan2(dy, sign * dx) % TWO_PI
            phi = np.where(phi < t0, phi + TWO_PI, phi)
            ok = live & (phi >= t0) & (phi <= t1) & (xh < X0[a] - tol)
            hits_x.append(xh[ok])
            hits_he.append(2 * ea[ok] + (0 if sign < 0 else 1))
            hits_o.append(pair_o[a][ok])
    out = np.full(n_o, -1, np.int64)
    if not hits_x:
        return out
    hx = np.concatenate(hits_x)
    hh = np.concatenate(hits_he)
    ho = np.concatenate(hits_o)
    if len(hx) == 0:
        return out
    order = np.lexsort((hx, ho))  # per origin, the largest x (closest hit) last
    ho_s = ho[order]
    last = np.r_[ho_s[1:] != ho_s[:-1], True]
    sel = order[last]
    best_o, best_x, best_he = ho[sel], hx[sel], hh[sel]
    # a hit at an end vertex of the edge: use the wedge of that vertex instead
    e = best_he >> 1
    for end in (edges.e_u[e], edges.e_v[e]):
        near = (np.abs(vx[end] - best_x) <= tol) & (np.abs(vy[end] - y0[best_o]) <= tol)
        if near.any():
            vv = end[near]
            best_he[near] = half.sorted[half.vertex_first[vv] + half.vertex_count[vv] - 1]
    out[best_o] = best_he
    return out
