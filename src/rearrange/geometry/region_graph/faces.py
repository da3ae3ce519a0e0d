"""Third stage: edges -> half-edges (angular order, ``next``) and faces (cycles of ``next``).

The face cycles are the orbits of the ``next`` permutation, found as the weakly connected
components of its graph; a cycle of positive signed area (chords plus circular segments)
bounds a face, a negative one is the outer boundary of a connected component of the
subdivision and is nested into the face around it (:mod:`.nesting`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from rearrange.geometry.region_graph.constants import TWO_PI
from rearrange.geometry.region_graph.nesting import nest_components
from rearrange.geometry.region_graph.records import Circles, Edges, Faces, Frame, HalfEdges


def link_half_edges(edges: Edges) -> HalfEdges:
    """Angular order at every vertex and the ``next`` permutation (face on the left)."""
    e_u, e_v, circ = edges.e_u, edges.e_v, edges.e_circle
    n_e = len(e_u)
    is_arc = circ >= 0
    org = np.empty(2 * n_e, np.int64)
    org[0::2] = e_u
    org[1::2] = e_v
    # direction of each half-edge at its origin
    dx = edges.vx[e_v] - edges.vx[e_u]
    dy = edges.vy[e_v] - edges.vy[e_u]
    seg_ang = np.arctan2(dy, dx)
    fwd = np.where(is_arc, edges.e_t0 + 0.5 * math.pi, seg_ang)
    bwd = np.where(is_arc, edges.e_t1 - 0.5 * math.pi, seg_ang + math.pi)
    ang = np.empty(2 * n_e)
    ang[0::2] = fwd
    ang[1::2] = bwd
    ang %= TWO_PI
    curv = np.zeros(2 * n_e)
    curv[0::2] = np.where(is_arc, 1.0, 0.0)
    curv[1::2] = np.where(is_arc, -1.0, 0.0)
    order = np.lexsort((curv, ang, org))
    pos = np.empty(2 * n_e, np.int64)
    pos[order] = np.arange(2 * n_e)
    sorted_org = org[order]
    starts = np.flatnonzero(np.r_[True, sorted_org[1:] != sorted_org[:-1]])
    counts = np.diff(np.r_[starts, 2 * n_e])
    group_start = np.repeat(starts, counts)
    group_end = np.repeat(starts + counts - 1, counts)
    # prev in CCW order, cyclic
    idx = np.arange(2 * n_e)
    prev_idx = np.where(idx == group_start, group_end, idx - 1)
    twin = np.arange(2 * n_e) ^ 1
    nxt = order[prev_idx[pos[twin]]]
    vertex_first = np.full(len(edges.vx), -1, np.int64)
    vertex_first[sorted_org[starts]] = starts
    vertex_count = np.zeros(len(edges.vx), np.int64)
    vertex_count[sorted_org[starts]] = counts
    return HalfEdges(
        org=org,
        ang=ang,
        next=nxt,
        sorted=order,
        vertex_first=vertex_first,
        vertex_count=vertex_count,
    )


def trace_faces(frame: Frame, circles: Circles, edges: Edges, half: HalfEdges) -> Faces:
    """Cycles of ``next``; nest components; faces inside the free space; renumber."""
    nxt = half.next
    n_he = len(nxt)
    g = coo_matrix((np.ones(n_he), (np.arange(n_he), nxt)), shape=(n_he, n_he))
    n_cyc, cyc = connected_components(g, directed=True, connection="weak")
    area = np.bincount(cyc, weights=_area_terms(circles.radii, edges), minlength=n_cyc)
    # connected components of the plane graph (through vertices)
    n_v = len(edges.vx)
    vg = coo_matrix((np.ones(len(edges.e_u)), (edges.e_u, edges.e_v)), shape=(n_v, n_v))
    _, vcomp = connected_components(vg, directed=False)
    used = np.unique(np.concatenate([edges.e_u, edges.e_v]))
    n_comp = len(np.unique(vcomp[used]))
    euler = (len(used), len(edges.e_u), int((area >= 0).sum()) + 1, n_comp)
    cyc_comp = np.empty(n_cyc, np.int64)
    cyc_comp[cyc] = vcomp[half.org]
    outer = area < 0
    # face of each cycle: positive cycles are faces; negative ones join their parent
    cyc_face = np.full(n_cyc, -1, np.int64)
    pos_cycles = np.flatnonzero(~outer)
    cyc_face[pos_cycles] = np.arange(len(pos_cycles))
    neg = np.flatnonzero(outer)
    # a component's outer cycle is nested in the face hit by a ray shot leftwards from
    # the component's leftmost point
    nest_components(frame, circles, edges, half, cyc, neg, cyc_comp, vcomp, cyc_face)
    he_face = cyc_face[cyc]
    # faces outside the free space: the unbounded face (-1) and any face bounded by a
    # wall half-edge that has the outside on its left (the backward copy of a wall piece)
    is_wall = edges.e_circle < 0
    back_wall_he = 2 * np.flatnonzero(is_wall) + 1
    n_faces0 = len(pos_cycles)
    outside = np.zeros(n_faces0 + 1, bool)
    bad = he_face[back_wall_he]
    outside[bad[bad >= 0]] = True
    keep_face = np.flatnonzero(~outside[:n_faces0])
    final = np.full(n_faces0 + 1, -1, np.int64)  # index n_faces0 stands for "-1"
    final[keep_face] = np.arange(len(keep_face))
    he_final = final[np.where(he_face >= 0, he_face, n_faces0)]
    n_faces = len(keep_face)
    # the cycles of each final face (for drawing): first half-edge of each cycle
    first_he = np.full(n_cyc, -1, np.int64)
    first_he[cyc[::-1]] = np.arange(n_he)[::-1]
    cyc_final = final[np.where(cyc_face >= 0, cyc_face, n_faces0)]
    cycles: list[list[int]] = [[] for _ in range(n_faces)]
    for cid in np.argsort(~outer, kind="stable")[::-1].tolist():  # positive cycles first
        f = cyc_final[cid]
        if f >= 0:
            cycles[f].append(int(first_he[cid]))
    return Faces(he_cycle=cyc, he_final=he_final, n_faces=n_faces, cycles=cycles, euler=euler)


def _area_terms(radii: np.ndarray, edges: Edges) -> np.ndarray:
    """Signed-area contribution of every half-edge (chord term plus circular segment, at
    the radius of the arc's circle)."""
    e_u, e_v, circ = edges.e_u, edges.e_v, edges.e_circle
    xu, yu, xv, yv = edges.vx[e_u], edges.vy[e_u], edges.vx[e_v], edges.vy[e_v]
    chord = 0.5 * (xu * yv - xv * yu)
    delta = edges.e_t1 - edges.e_t0
    R = radii[np.maximum(circ, 0)] if len(radii) else np.zeros(len(circ))
    seg = np.where(circ >= 0, 0.5 * R * R * (delta - np.sin(delta)), 0.0)
    terms = np.empty(2 * len(e_u))
    terms[0::2] = chord + seg
    terms[1::2] = -chord - seg
    return terms
