"""The region graph: faces of the free space cut by the 2r-circles around every pose.

Every pose ``p`` (start, goal, buffer) owns the disc ``D(p)`` of radius ``2r``: a disc centre
inside it collides with a disc standing at ``p``.  The circles bounding these discs cut the
free space ``C`` (the workspace eroded by ``r``) into faces; each face has a *label*, the set
of poses whose disc covers it, and two faces are adjacent when they share a boundary arc of
positive length (then their labels differ by exactly one circle).  A disc can slide from
pose ``a`` to pose ``b`` while the poses in ``S`` are occupied iff a walk joins the faces of
``a`` and ``b`` through faces whose labels avoid ``S``.

The arrangement is computed exactly with circular arcs (no polygonal approximation of the
circles), in floating point with explicit handling of the degenerate cases:

* circles are inflated by the factor ``1 + INFLATION``: every walk the graph allows keeps a
  margin of ``2r * INFLATION`` from every disc (sound), and a gap is closed only if it is
  narrower than ``4r * INFLATION`` (= 6e-4 r, tight);
* near-tangent circle/circle and circle/wall pairs are resolved towards *overlap* (a forced
  tiny lens), which can only close passages, never open one;
* poses closer than ``MERGE * R`` share one circle (the first one's): the shared circle,
  inflated, still contains every merged pose's true 2r-disc, so this stays sound, and it
  avoids near-coincident circles, whose hair-thin crescents broke the labels between about
  ``1e-8 R`` and ``1e-6 R``; vertices closer than ``1e-9 R`` are merged.

The construction is vectorised with numpy: intersections, arcs, the angular order of the
half-edges at every vertex and the face cycles (orbits of the ``next`` permutation).  Faces
of different connected components of the arrangement are nested by ray shooting, and labels
are propagated across arcs from exactly computed seeds.

Public API
----------
``RegionGraph.build(free_space, poses, radius, deadline=None) -> RegionGraph``
``g.n_poses, g.n_faces, g.n_adjacencies, g.build_seconds``
``g.labels[f]``      int bit mask of the poses whose 2r-disc covers face ``f``
``g.neighbors[f]``   tuple of faces sharing a boundary arc of positive length with ``f``
``g.pose_face[p]``   the face holding pose ``p``'s centre (-1 if the centre is on no face)
``g.query(src_pose, dst_pose, occupied) -> Query``
``g.find_walk(src_pose, dst_pose, occupied) -> tuple[int, ...] | None``
``g.reachable_poses(src_pose, occupied) -> int``  (mask of poses whose centre face is reachable)
``g.face_point(f) -> (x, y)`` and ``g.face_polygon(f) -> shapely Polygon`` (for drawing/tests)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.affinity
import shapely.ops
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from rearrange.deadline import Deadline

#: Relative inflation of the 2r-circles: the margin that makes the graph sound.
INFLATION = 1.5e-4
#: Vertices closer than this (times the circle radius) are one vertex.
_SNAP = 1e-9
#: poses closer than ``MERGE * R`` share one circle (well below ``INFLATION``, so sound)
MERGE = 1e-5
#: Near-tangent pairs get a lens of at least this half-width (times the circle radius).
_MIN_HALF_CHORD = 1e-6
#: Pairs this close to tangency (relative) are treated as overlapping.
_TANGENT_SLACK = 1e-9
_TWO_PI = 2.0 * math.pi
#: The construction works in a frame rotated by this generic angle, so that the horizontal
#: rays used for point location never run along the walls or through the symmetric
#: vertices of hand-made instances (axis-aligned rooms, discs in rows).
_ROTATION = 0.5772156649015329


@dataclass(frozen=True)
class Query:
    """The answer to "can a disc at ``src`` reach ``dst`` with ``occupied`` taken?".

    ``walk`` lists faces from ``src``'s face to ``dst``'s; ``touched`` is the union of their
    labels (the walk's interference set).  On failure ``blockers`` is a subset of ``occupied``
    that alone makes the query fail: it fails for every ``occupied' >= blockers``.
    """

    ok: bool
    walk: tuple[int, ...] | None = None
    touched: int = 0
    blockers: int = 0


@dataclass
class _Arrangement:
    """The raw planar structure (half-edges, cycles) kept for drawing and diagnostics."""

    vx: np.ndarray
    vy: np.ndarray
    centers: np.ndarray
    R: float
    e_u: np.ndarray
    e_v: np.ndarray
    e_circle: np.ndarray  # -1 for wall segments
    e_t0: np.ndarray
    e_t1: np.ndarray
    he_face: np.ndarray  # final face id per half-edge (-1 outside the free space)
    he_next: np.ndarray
    face_cycles: list[list[int]] = field(default_factory=list)  # first half-edge per cycle
    rotation: float = _ROTATION  # the arrays live in a frame rotated by this angle
    #: counts for Euler's formula V - E + F = 1 + K (F counts the unbounded face and the
    #: faces outside the free space; K is the number of connected components)
    euler: tuple[int, int, int, int] = (0, 0, 0, 0)


class RegionGraph:
    """Faces, labels and adjacency of the free space cut by the (inflated) 2r-circles."""

    def __init__(
        self,
        poses: np.ndarray,
        radius: float,
        labels: list[int],
        neighbors: list[tuple[int, ...]],
        pose_face: list[int],
        arrangement: _Arrangement | None,
        build_seconds: float,
        touch: list[int] | None = None,
        builder: _Builder | None = None,
    ) -> None:
        self.poses = np.asarray(poses, dtype=float)
        self.radius = float(radius)
        self.labels = labels
        self.neighbors = neighbors
        self.pose_face = pose_face
        self._arr = arrangement
        self.build_seconds = build_seconds
        self.n_poses = len(self.poses)
        self.n_faces = len(labels)
        self.n_adjacencies = sum(len(nb) for nb in neighbors) // 2
        face_poses = [0] * self.n_faces
        for p, f in enumerate(pose_face):
            if f >= 0:
                face_poses[f] |= 1 << p
        self._face_poses = face_poses
        self._polygons: dict[int, Polygon] = {}
        #: touch[p]: poses whose disc merely touches pose p's disc (centres 2r to 2r(1+eps)
        #: apart): their inflated circles cover p, yet both discs may stand there at once
        self.touch = touch if touch is not None else [0] * self.n_poses
        self._builder = builder
        self._escapes: dict[tuple[int, int], list[int]] = {}

    # ------------------------------------------------------------------ construction
    @classmethod
    def build(
        cls,
        free_space: Polygon,
        poses: np.ndarray,
        radius: float,
        deadline: Deadline | None = None,
    ) -> RegionGraph:
        """Build the region graph of ``poses`` (``(P, 2)``) in ``free_space``.

        ``free_space`` is where disc centres may be (``Instance.free_space``); ``radius`` is
        the disc radius ``r`` (the circles have radius ``2r``).  Polls ``deadline``.
        """
        t0 = time.perf_counter()
        deadline = deadline or Deadline.never()
        poses = np.asarray(poses, dtype=float).reshape(-1, 2)
        builder = _Builder(free_space, poses, float(radius), deadline)
        labels, neighbors, pose_face, arr = builder.run()
        return cls(
            poses,
            radius,
            labels,
            neighbors,
            pose_face,
            arr,
            time.perf_counter() - t0,
            touch=builder.touch,
            builder=builder if arr is not None else None,
        )

    # ------------------------------------------------------------------ queries
    def query(self, src: int, dst: int, occupied: int) -> Query:
        """Can a disc at pose ``src`` reach pose ``dst`` while ``occupied`` holds discs?

        ``occupied`` is a pose bit mask that must not contain ``src``.  Breadth-first search
        over faces whose label avoids ``occupied``.
        """
        pose_face = self.pose_face
        fs = pose_face[src]
        fd = pose_face[dst]
        if fs < 0 or fd < 0:
            return Query(False)
        labels = self.labels
        starts = ends = None
        block_s = block_d = 0
        hit = labels[fs] & occupied
        if hit:  # only discs touching src may be tolerated: leave them first
            starts, block_s = self._escape_faces(src, hit, occupied)
            if not starts:
                return Query(False, blockers=block_s)
        hit = labels[fd] & occupied
        if hit:
            ends, block_d = self._escape_faces(dst, hit, occupied)
            if not ends:
                return Query(False, blockers=block_d)
        if starts is None and ends is None and fs == fd:
            return Query(True, (fs,), labels[fs])
        if starts is None:
            starts = [fs]
        if ends is None:
            ends = [fd]
        # bidirectional breadth-first search, always growing the smaller frontier: a pocket
        # around either end is exhausted quickly, and successes meet half way
        neighbors = self.neighbors
        par_s = dict.fromkeys(starts, -1)
        par_d = dict.fromkeys(ends, -1)
        for f in starts:
            if f in par_d:
                return self._joined(f, par_s, par_d)
        front_s = list(starts)
        front_d = list(ends)
        while front_s and front_d:
            grow_s = len(front_s) <= len(front_d)
            front, par, other = (front_s, par_s, par_d) if grow_s else (front_d, par_d, par_s)
            new = []
            blocked = 0
            for f in front:
                for g in neighbors[f]:
                    if g in par:
                        continue
                    hit = labels[g] & occupied
                    if hit:
                        blocked |= hit
                        par[g] = -2
                        continue
                    par[g] = f
                    if g in other:
                        return self._joined(g, par_s, par_d)
                    new.append(g)
            if grow_s:
                front_s = new
                block_s |= blocked
            else:
                front_d = new
                block_d |= blocked
        return Query(False, blockers=block_s if not front_s else block_d)

    def _joined(self, meet: int, par_s: dict[int, int], par_d: dict[int, int]) -> Query:
        """The walk through ``meet`` of a bidirectional search, and its interference set."""
        labels = self.labels
        walk = []
        f = meet
        while f >= 0:
            walk.append(f)
            f = par_s[f]
        walk.reverse()
        f = par_d[meet]
        while f >= 0:
            walk.append(f)
            f = par_d[f]
        touched = 0
        for f in walk:
            touched |= labels[f]
        return Query(True, tuple(walk), touched)

    def find_walk(self, src: int, dst: int, occupied: int) -> tuple[int, ...] | None:
        """The faces of a walk from ``src`` to ``dst`` avoiding ``occupied``, or ``None``."""
        return self.query(src, dst, occupied).walk

    def reachable_poses(self, src: int, occupied: int) -> int:
        """Bit mask of the poses whose centre lies in a face reachable from pose ``src``."""
        fs = self.pose_face[src]
        if fs < 0:
            return 0
        hit = self.labels[fs] & occupied
        starts = self._escape_faces(src, hit, occupied)[0] if hit else [fs]
        labels, neighbors, face_poses = self.labels, self.neighbors, self._face_poses
        seen = set(starts)
        frontier = list(starts)
        mask = 0
        for f in starts:
            mask |= face_poses[f]
        for f in frontier:
            for g in neighbors[f]:
                if g in seen:
                    continue
                seen.add(g)
                if labels[g] & occupied:
                    continue
                mask |= face_poses[g]
                frontier.append(g)
        return mask

    def escape_faces(self, p: int, touching: int) -> list[int]:
        """Faces reached from pose ``p`` by a short exact step away from the discs in
        ``touching`` (a subset of ``self.touch[p]``): where the walk of a disc that starts
        (or ends) beside touching discs begins (or ends)."""
        key = (p, touching)
        cands = self._escapes.get(key)
        if cands is None:
            cands = self._builder.escape_candidates(p, touching) if self._builder else []
            self._escapes[key] = cands
        return cands

    def _escape_faces(self, p: int, hit: int, occupied: int) -> tuple[list[int], int]:
        """Faces a disc at pose ``p`` reaches by first leaving the discs it merely touches.

        ``hit`` (the occupied poses covering ``p``'s face) may only hold discs that touch
        ``p`` (centres between ``2r`` and the inflated ``2r``): touching is allowed, but the
        inflated circles put ``p`` inside theirs.  A short exact step away from them reaches
        faces outside their circles; returns the free ones and a blocking set (a subset of
        ``occupied`` under whose supersets the escape fails too).
        """
        if hit & ~self.touch[p]:
            return [], hit & ~self.touch[p]
        cands = self.escape_faces(p, hit)
        free = []
        blocked = hit
        labels = self.labels
        for f in cands:
            b = labels[f] & occupied
            if b:
                blocked |= b
            else:
                free.append(f)
        return free, blocked

    def euler_counts(self) -> tuple[int, int, int, int]:
        """``(V, E, F, K)`` of the underlying planar arrangement: ``V - E + F == 1 + K``."""
        return self._arr.euler if self._arr is not None else (0, 0, 1, 0)

    def face_depth(self, f: int) -> int:
        """How many poses cover face ``f``."""
        return self.labels[f].bit_count()

    # ------------------------------------------------------------------ geometry of faces
    def face_polygon(self, f: int) -> Polygon:
        """The shape of face ``f`` (its arcs sampled finely); for drawing and tests."""
        poly = self._polygons.get(f)
        if poly is None:
            poly = _face_polygon(self._arr, f) if self._arr is not None else Polygon()
            self._polygons[f] = poly
        return poly

    def face_point(self, f: int) -> tuple[float, float]:
        """A point inside face ``f``."""
        poly = self.face_polygon(f)
        if poly.is_empty:
            return (math.nan, math.nan)
        p = poly.point_on_surface()
        return (p.x, p.y)

    def __repr__(self) -> str:
        return (
            f"RegionGraph(poses={self.n_poses}, faces={self.n_faces}, "
            f"adjacencies={self.n_adjacencies}, build={self.build_seconds * 1e3:.1f} ms)"
        )


# ====================================================================== the construction
class _Builder:
    """One construction of the arrangement; see the module docstring for the method."""

    def __init__(self, free: Polygon, poses: np.ndarray, r: float, deadline: Deadline) -> None:
        ca, sa = math.cos(_ROTATION), math.sin(_ROTATION)
        self.free = shapely.affinity.rotate(free, _ROTATION, origin=(0, 0), use_radians=True)
        self.poses = poses @ np.array([[ca, sa], [-sa, ca]])
        self.r = r
        self.R = 2.0 * r * (1.0 + INFLATION)
        self.deadline = deadline

    # -------------------------------------------------------------- driver
    def run(self) -> tuple[list[int], list[tuple[int, ...]], list[int], _Arrangement | None]:
        n_poses = len(self.poses)
        self.touch = self._touching()
        if self.free.is_empty or self.free.area <= 0 or n_poses == 0:
            return [], [], [-1] * n_poses, None
        self._circles()
        self._rings()
        self.deadline.check()
        self._vertices()
        self.deadline.check()
        self._edges()
        self.deadline.check()
        self._half_edges()
        self.deadline.check()
        self._faces()
        self.deadline.check()
        pose_face = self._locate_poses()
        labels, neighbors = self._labels_and_adjacency(pose_face)
        arr = self._arrangement(_ROTATION)
        return labels, neighbors, pose_face, arr

    def _arrangement(self, rotation: float) -> _Arrangement:
        """The planar structure, its coordinates rotated back by ``rotation`` when drawn."""
        return _Arrangement(
            self.vx,
            self.vy,
            self.centers,
            self.R,
            self.e_u,
            self.e_v,
            self.e_circle,
            self.e_t0,
            self.e_t1,
            self.he_final,
            self.he_next,
            self.final_cycles,
            rotation=rotation,
            euler=self.euler,
        )

    # -------------------------------------------------------------- circles and walls
    def _circles(self) -> None:
        """Group poses closer than ``MERGE * R`` into one circle (see the module docstring)."""
        tol = MERGE * self.R
        tree = cKDTree(self.poses)
        pairs = tree.query_pairs(tol, output_type="ndarray")
        n = len(self.poses)
        if len(pairs):
            g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
            _, group = connected_components(g, directed=False)
        else:
            group = np.arange(n)
        uniq, first, inverse = np.unique(group, return_index=True, return_inverse=True)
        self.circle_of_pose = inverse
        self.centers = self.poses[first]
        masks = [0] * len(uniq)
        for p, c in enumerate(inverse.tolist()):
            masks[c] |= 1 << p
        self.circle_mask = masks

    def _rings(self) -> None:
        """The boundary segments of the free space, oriented with the free space on the left."""
        geom = shapely.orient_polygons(self.free)
        polys = list(geom.geoms) if hasattr(geom, "geoms") else [geom]
        a_list, b_list = [], []
        for poly in polys:
            if poly.is_empty:
                continue
            for ring in [poly.exterior, *poly.interiors]:
                xy = np.asarray(ring.coords, dtype=float)[:-1]
                keep = np.ones(len(xy), bool)
                keep[1:] = np.any(np.abs(np.diff(xy, axis=0)) > 0, axis=1)
                xy = xy[keep]
                if len(xy) < 3:
                    continue
                a_list.append(xy)
                b_list.append(np.roll(xy, -1, axis=0))
        self.seg_a = np.vstack(a_list) if a_list else np.empty((0, 2))
        self.seg_b = np.vstack(b_list) if b_list else np.empty((0, 2))
        # ring vertex ids: segment s starts at ring vertex s and ends at ring vertex next(s)
        ends = []
        start = 0
        for xy in a_list:
            k = len(xy)
            ends.append((np.arange(k) + 1) % k + start)
            start += k
        self.seg_next_vertex = np.concatenate(ends) if ends else np.empty(0, int)

    # -------------------------------------------------------------- vertices
    def _vertices(self) -> None:
        R = self.R
        c = self.centers
        pts = [self.seg_a]  # ring vertices first: index s = start of segment s
        n_ring = len(self.seg_a)
        # circle-circle intersections
        tree = cKDTree(c)
        pairs = tree.query_pairs(2 * R * (1 + _TANGENT_SLACK), output_type="ndarray")
        self.pairs = pairs
        if len(pairs):
            ci, cj = c[pairs[:, 0]], c[pairs[:, 1]]
            d_vec = cj - ci
            d = np.hypot(d_vec[:, 0], d_vec[:, 1])
            h = np.sqrt(np.maximum(R * R - 0.25 * d * d, 0.0))
            h = np.maximum(h, _MIN_HALF_CHORD * R)
            mid = 0.5 * (ci + cj)
            perp = np.stack([-d_vec[:, 1], d_vec[:, 0]], axis=1) / d[:, None]
            p1 = mid + perp * h[:, None]
            p2 = mid - perp * h[:, None]
            cc_pts = np.vstack([p1, p2])
            cc_circ = np.concatenate([pairs, pairs])  # (2m, 2): the two circles of each point
        else:
            cc_pts = np.empty((0, 2))
            cc_circ = np.empty((0, 2), int)
        pts.append(cc_pts)
        # circle-segment intersections
        cs_pts, cs_circle, cs_seg, cs_t = self._circle_segment_hits()
        pts.append(cs_pts)
        allp = np.vstack(pts)
        # snap: merge points closer than the snapping tolerance
        tol = _SNAP * R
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
        self.vx = rep[:, 0].copy()
        self.vy = rep[:, 1].copy()
        n_cc = len(cc_pts)
        self.ring_vid = vid[:n_ring]
        self.cc_vid = vid[n_ring : n_ring + n_cc]
        self.cc_circ = cc_circ
        self.cs_vid = vid[n_ring + n_cc :]
        self.cs_circle = cs_circle
        self.cs_seg = cs_seg
        self.cs_t = cs_t

    def _circle_segment_hits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Intersections of every circle with every wall segment (near-tangent -> overlap)."""
        R = self.R
        a, b, c = self.seg_a, self.seg_b, self.centers
        if len(a) == 0:
            return np.empty((0, 2)), np.empty(0, int), np.empty(0, int), np.empty(0)
        # candidate pairs: circle centre within R of the segment's bounding box
        lo = np.minimum(a, b) - R * (1 + _TANGENT_SLACK)
        hi = np.maximum(a, b) + R * (1 + _TANGENT_SLACK)
        inside = (
            (c[:, None, 0] >= lo[None, :, 0])
            & (c[:, None, 0] <= hi[None, :, 0])
            & (c[:, None, 1] >= lo[None, :, 1])
            & (c[:, None, 1] <= hi[None, :, 1])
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
        near = dist <= R * (1 + _TANGENT_SLACK)
        h = np.sqrt(np.maximum(R * R - dist * dist, 0.0))
        h = np.maximum(h, _MIN_HALF_CHORD * R)
        out_p, out_c, out_s, out_t = [], [], [], []
        slack = _SNAP * R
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

    # -------------------------------------------------------------- edges
    def _edges(self) -> None:
        """Arcs between consecutive vertices on each circle (kept if inside C) and wall pieces."""
        R = self.R
        cx, cy = self.centers[:, 0], self.centers[:, 1]
        m = len(self.centers)
        # vertices on circles
        circ = np.concatenate([self.cc_circ[:, 0], self.cc_circ[:, 1], self.cs_circle])
        vids = np.concatenate([self.cc_vid, self.cc_vid, self.cs_vid])
        ang = np.arctan2(self.vy[vids] - cy[circ], self.vx[vids] - cx[circ]) % _TWO_PI
        order = np.lexsort((ang, circ))
        circ, vids, ang = circ[order], vids[order], ang[order]
        # drop repeated vertices along a circle
        keep = np.ones(len(circ), bool)
        keep[1:] = (circ[1:] != circ[:-1]) | (vids[1:] != vids[:-1])
        circ, vids, ang = circ[keep], vids[keep], ang[keep]
        # circles with no vertex at all: one artificial vertex at angle 0
        lonely = np.setdiff1d(np.arange(m), circ)
        if len(lonely):
            new_ids = np.arange(len(self.vx), len(self.vx) + len(lonely))
            self.vx = np.concatenate([self.vx, cx[lonely] + R])
            self.vy = np.concatenate([self.vy, cy[lonely]])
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
        a1 = np.where(a1 <= a0, a1 + _TWO_PI, a1)
        single = nxt == np.arange(len(circ))
        a1 = np.where(single, a0 + _TWO_PI, a1)
        # keep arcs whose midpoint lies inside the free space
        mid = 0.5 * (a0 + a1)
        mx = cx[circ] + R * np.cos(mid)
        my = cy[circ] + R * np.sin(mid)
        inside = self._inside_free(mx, my)
        arc_u = vids[inside]
        arc_v = vids[nxt][inside]
        arc_c = circ[inside]
        arc_t0 = a0[inside]
        arc_t1 = a1[inside]
        # wall pieces: every segment split at the circle hits on it
        n_seg = len(self.seg_a)
        seg_ids = np.concatenate([np.arange(n_seg), np.arange(n_seg), self.cs_seg])
        seg_t = np.concatenate([np.zeros(n_seg), np.ones(n_seg), self.cs_t])
        seg_v = np.concatenate([self.ring_vid, self.ring_vid[self.seg_next_vertex], self.cs_vid])
        order = np.lexsort((seg_t, seg_ids))
        seg_ids, seg_t, seg_v = seg_ids[order], seg_t[order], seg_v[order]
        same = seg_ids[1:] == seg_ids[:-1]
        w_u = seg_v[:-1][same]
        w_v = seg_v[1:][same]
        nondeg = w_u != w_v
        w_u, w_v = w_u[nondeg], w_v[nondeg]
        n_w = len(w_u)
        self.e_u = np.concatenate([arc_u, w_u]).astype(np.int64)
        self.e_v = np.concatenate([arc_v, w_v]).astype(np.int64)
        self.e_circle = np.concatenate([arc_c, -np.ones(n_w, int)]).astype(np.int64)
        self.e_t0 = np.concatenate([arc_t0, np.zeros(n_w)])
        self.e_t1 = np.concatenate([arc_t1, np.zeros(n_w)])

    def _inside_free(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return shapely.contains_xy(self.free, x, y)

    # -------------------------------------------------------------- half-edges
    def _half_edges(self) -> None:
        """Angular order at every vertex and the ``next`` permutation (face on the left)."""
        e_u, e_v, circ = self.e_u, self.e_v, self.e_circle
        n_e = len(e_u)
        is_arc = circ >= 0
        org = np.empty(2 * n_e, np.int64)
        org[0::2] = e_u
        org[1::2] = e_v
        # direction of each half-edge at its origin
        dx = self.vx[e_v] - self.vx[e_u]
        dy = self.vy[e_v] - self.vy[e_u]
        seg_ang = np.arctan2(dy, dx)
        fwd = np.where(is_arc, self.e_t0 + 0.5 * math.pi, seg_ang)
        bwd = np.where(is_arc, self.e_t1 - 0.5 * math.pi, seg_ang + math.pi)
        ang = np.empty(2 * n_e)
        ang[0::2] = fwd
        ang[1::2] = bwd
        ang %= _TWO_PI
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
        self.he_org = org
        self.he_ang = ang
        self.he_next = nxt
        self.he_sorted = order
        self.vertex_first = np.full(len(self.vx), -1, np.int64)
        self.vertex_first[sorted_org[starts]] = starts
        self.vertex_count = np.zeros(len(self.vx), np.int64)
        self.vertex_count[sorted_org[starts]] = counts

    # -------------------------------------------------------------- faces
    def _faces(self) -> None:
        """Cycles of ``next``; nest components; faces inside the free space; renumber."""
        nxt = self.he_next
        n_he = len(nxt)
        g = coo_matrix((np.ones(n_he), (np.arange(n_he), nxt)), shape=(n_he, n_he))
        n_cyc, cyc = connected_components(g, directed=True, connection="weak")
        self.he_cycle = cyc
        area = np.bincount(cyc, weights=self._area_terms(), minlength=n_cyc)
        # connected components of the plane graph (through vertices)
        n_v = len(self.vx)
        vg = coo_matrix((np.ones(len(self.e_u)), (self.e_u, self.e_v)), shape=(n_v, n_v))
        _, vcomp = connected_components(vg, directed=False)
        used = np.unique(np.concatenate([self.e_u, self.e_v]))
        n_comp = len(np.unique(vcomp[used]))
        self.euler = (len(used), len(self.e_u), int((area >= 0).sum()) + 1, n_comp)
        cyc_comp = np.empty(n_cyc, np.int64)
        cyc_comp[cyc] = vcomp[self.he_org]
        outer = area < 0
        # face of each cycle: positive cycles are faces; negative ones join their parent
        cyc_face = np.full(n_cyc, -1, np.int64)
        pos_cycles = np.flatnonzero(~outer)
        cyc_face[pos_cycles] = np.arange(len(pos_cycles))
        neg = np.flatnonzero(outer)
        # a component's outer cycle is nested in the face hit by a ray shot leftwards from
        # the component's leftmost point
        self._nest(neg, cyc_comp, vcomp, cyc_face)
        he_face = cyc_face[cyc]
        # faces outside the free space: the unbounded face (-1) and any face bounded by a
        # wall half-edge that has the outside on its left (the backward copy of a wall piece)
        is_wall = self.e_circle < 0
        back_wall_he = 2 * np.flatnonzero(is_wall) + 1
        n_faces0 = len(pos_cycles)
        outside = np.zeros(n_faces0 + 1, bool)
        bad = he_face[back_wall_he]
        outside[bad[bad >= 0]] = True
        keep_face = np.flatnonzero(~outside[:n_faces0])
        final = np.full(n_faces0 + 1, -1, np.int64)  # index n_faces0 stands for "-1"
        final[keep_face] = np.arange(len(keep_face))
        he_final = final[np.where(he_face >= 0, he_face, n_faces0)]
        self.he_final = he_final
        self.n_faces = len(keep_face)
        # the cycles of each final face (for drawing): first half-edge of each cycle
        first_he = np.full(n_cyc, -1, np.int64)
        first_he[cyc[::-1]] = np.arange(n_he)[::-1]
        cyc_final = final[np.where(cyc_face >= 0, cyc_face, n_faces0)]
        cycles: list[list[int]] = [[] for _ in range(self.n_faces)]
        for cid in np.argsort(~outer, kind="stable")[::-1].tolist():  # positive cycles first
            f = cyc_final[cid]
            if f >= 0:
                cycles[f].append(int(first_he[cid]))
        self.final_cycles = cycles

    def _area_terms(self) -> np.ndarray:
        """Signed-area contribution of every half-edge (chord term plus circular segment)."""
        e_u, e_v, circ = self.e_u, self.e_v, self.e_circle
        xu, yu, xv, yv = self.vx[e_u], self.vy[e_u], self.vx[e_v], self.vy[e_v]
        chord = 0.5 * (xu * yv - xv * yu)
        delta = self.e_t1 - self.e_t0
        seg = np.where(circ >= 0, 0.5 * self.R * self.R * (delta - np.sin(delta)), 0.0)
        terms = np.empty(2 * len(e_u))
        terms[0::2] = chord + seg
        terms[1::2] = -chord - seg
        return terms

    def _nest(
        self, neg: np.ndarray, cyc_comp: np.ndarray, vcomp: np.ndarray, cyc_face: np.ndarray
    ) -> None:
        """Give every component's outer (negative) cycle the face that contains it.

        A ray shot towards -x from the component's leftmost point hits either a bounded face
        (positive cycle), the outer cycle of another component (then the parent of that
        component), or nothing (the unbounded face).
        """
        edge_comp = vcomp[self.e_u]
        ref: dict[int, tuple[str, int]] = {}
        for k, cyc_id in enumerate(neg.tolist()):
            if k % 16 == 0:
                self.deadline.check()
            comp = cyc_comp[cyc_id]
            mine = edge_comp == comp
            x0, y0 = self._leftmost(np.flatnonzero(mine))
            others = np.flatnonzero(~mine)
            he = self._shoot(
                np.array([x0]), np.array([y0]), np.zeros(len(others), np.int64), others
            )[0]
            if he < 0:
                ref[cyc_id] = ("face", -1)
            elif cyc_face[self.he_cycle[he]] >= 0:
                ref[cyc_id] = ("face", int(cyc_face[self.he_cycle[he]]))
            else:
                ref[cyc_id] = ("cycle", int(self.he_cycle[he]))

        def resolve(cid: int, depth: int = 0) -> int:
            kind, val = ref[cid]
            if kind == "face" or depth > len(ref):
                return val if kind == "face" else -1
            return resolve(val, depth + 1)

        for cid in ref:
            cyc_face[cid] = resolve(cid)

    def _leftmost(self, edges: np.ndarray) -> tuple[float, float]:
        """The leftmost point of a set of edges (arcs may reach past their end vertices)."""
        xs = [self.vx[self.e_u[edges]], self.vx[self.e_v[edges]]]
        ys = [self.vy[self.e_u[edges]], self.vy[self.e_v[edges]]]
        arcs = edges[self.e_circle[edges] >= 0]
        if len(arcs):
            t0, t1 = self.e_t0[arcs], self.e_t1[arcs]
            target = np.where(t0 <= math.pi, math.pi, 3 * math.pi)
            spans = (t0 <= target) & (target <= t1)
            c = self.centers[self.e_circle[arcs[spans]]]
            xs.append(c[:, 0] - self.R)
            ys.append(c[:, 1])
        x = np.concatenate(xs)
        y = np.concatenate(ys)
        i = int(np.argmin(x))
        return float(x[i]), float(y[i])

    def _shoot(
        self, x0: np.ndarray, y0: np.ndarray, pair_o: np.ndarray, pair_e: np.ndarray
    ) -> np.ndarray:
        """For rays from ``(x0[k], y0[k])`` towards -x, the half-edge first hit.

        Only the candidate edges ``pair_e`` of origin ``pair_o`` are tested.  Returns, per
        origin, the hit half-edge that has the ray's origin on its left (-1: no hit).  A hit
        on a vertex is resolved by the angular wedge at that vertex.
        """
        R = self.R
        tol = _SNAP * R * 10
        n_o = len(x0)
        eu, ev = self.e_u[pair_e], self.e_v[pair_e]
        circ = self.e_circle[pair_e]
        X0, Y0 = x0[pair_o], y0[pair_o]
        hits_x, hits_he, hits_o = [], [], []
        # wall segments (forward half-edge going down has +x on its left)
        w = circ < 0
        if w.any():
            ax, ay = self.vx[eu[w]], self.vy[eu[w]]
            bx, by = self.vx[ev[w]], self.vy[ev[w]]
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
            c = self.centers[circ[a]]
            dy = Y0[a] - c[:, 1]
            dx = np.sqrt(np.maximum(R * R - dy * dy, 0.0))
            live = np.abs(dy) < R * (1 - 1e-12)
            t0, t1 = self.e_t0[ea], self.e_t1[ea]
            for sign in (-1.0, 1.0):
                xh = c[:, 0] + sign * dx
                phi = np.arctan2(dy, sign * dx) % _TWO_PI
                phi = np.where(phi < t0, phi + _TWO_PI, phi)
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
        for end in (self.e_u[e], self.e_v[e]):
            near = (np.abs(self.vx[end] - best_x) <= tol) & (
                np.abs(self.vy[end] - y0[best_o]) <= tol
            )
            if near.any():
                vv = end[near]
                best_he[near] = self.he_sorted[self.vertex_first[vv] + self.vertex_count[vv] - 1]
        out[best_o] = best_he
        return out

    # -------------------------------------------------------------- point location
    def _touching(self) -> list[int]:
        """Per pose, the poses whose centre lies 2r to 2r(1+eps) away (discs that touch)."""
        n = len(self.poses)
        out = [0] * n
        if n < 2:
            return out
        pairs = cKDTree(self.poses).query_pairs(self.R * (1 + 1e-9), output_type="ndarray")
        if len(pairs) == 0:
            return out
        d = np.hypot(*(self.poses[pairs[:, 0]] - self.poses[pairs[:, 1]]).T)
        band = d >= 2 * self.r * (1 - 1e-7)
        for i, j in pairs[band].tolist():
            out[i] |= 1 << j
            out[j] |= 1 << i
        return out

    def escape_candidates(self, p: int, hit: int) -> list[int]:
        """Faces reached from pose ``p`` by a short straight step that leaves, exactly, every
        disc in ``hit`` (all touching ``p``): sampled directions and step lengths."""
        c = self.poses[p]
        qs = self.poses[[q for q in range(len(self.poses)) if hit >> q & 1]]
        ang = np.linspace(0.0, _TWO_PI, 48, endpoint=False)
        away = (c - qs) / np.hypot(*(c - qs).T)[:, None]
        mean = away.sum(axis=0)
        # sampled directions, straight away from each touched disc, and along each touched
        # disc (between two discs touching from opposite sides only that way is open)
        perp = np.stack([-away[:, 1], away[:, 0]], axis=1)
        dirs = np.vstack([np.stack([np.cos(ang), np.sin(ang)], axis=1), away, perp, -perp])
        if np.hypot(*mean) > 1e-9:
            dirs = np.vstack([mean / np.hypot(*mean), dirs])
        margin = self.R - 2 * self.r
        steps = np.array([3 * margin, 0.03 * 2 * self.r, 0.1 * 2 * self.r])
        pts = (c[None, None, :] + steps[None, :, None] * dirs[:, None, :]).reshape(-1, 2)
        # outside every touched (inflated) circle, and the step keeps >= 2r from each disc
        d_end = np.hypot(pts[:, None, 0] - qs[None, :, 0], pts[:, None, 1] - qs[None, :, 1])
        ok = np.all(d_end > self.R * (1 + 1e-9), axis=1)
        seg = pts - c
        rel = qs[None, :, :] - c  # (1, Q, 2)
        t = (rel * seg[:, None, :]).sum(axis=2) / (seg * seg).sum(axis=1)[:, None]
        closest = c + np.clip(t, 0.0, 1.0)[:, :, None] * seg[:, None, :]
        d_seg = np.hypot(*(closest - qs[None, :, :]).transpose(2, 0, 1))
        ok &= np.all(d_seg >= 2 * self.r * (1 - 1e-9), axis=1)
        ok &= shapely.contains_xy(self.free, pts[:, 0], pts[:, 1])
        pts = pts[ok]
        if len(pts) == 0:
            return []
        faces = self._locate(pts)
        seen: list[int] = []
        for f in faces:
            if f >= 0 and f not in seen:
                seen.append(f)
        return seen

    def _locate_poses(self) -> list[int]:
        """Face of every pose centre (centres on the wall are nudged inwards first)."""
        pts = self.poses.copy()
        nudge = 1e-7 * self.r
        bd = shapely.distance(self.free.boundary, shapely.points(pts))
        near = np.flatnonzero(bd < nudge)
        if len(near):
            shrunk = self.free.buffer(-2 * nudge)
            for i in near.tolist():
                q = shapely.ops.nearest_points(shrunk, shapely.Point(*pts[i]))[0]
                pts[i] = (q.x, q.y)
        self.deadline.check()
        return self._locate(pts)

    def _locate(self, pts: np.ndarray) -> list[int]:
        """Faces holding the points ``pts``, each within ``R`` of some pose centre."""
        # the first hit of a leftward ray from a pose centre lies within R (its own circle,
        # or the wall before it): test the arcs of circles within 2R and nearby wall pieces
        R = self.R
        tree = cKDTree(self.centers)
        near_c = tree.query_ball_point(pts, 2.2 * R)
        arc_ids = np.flatnonzero(self.e_circle >= 0)
        by_circle = arc_ids[np.argsort(self.e_circle[arc_ids], kind="stable")]
        counts = np.bincount(self.e_circle[arc_ids], minlength=len(self.centers))
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        lens = np.fromiter((len(cs) for cs in near_c), np.int64, len(near_c))
        pc_o = np.repeat(np.arange(len(pts)), lens)
        pc_c = np.fromiter((c for cs in near_c for c in cs), np.int64, int(lens.sum()))
        # only circles that the leftward ray can meet: |dy| < R and reaching left of x0
        cc = self.centers[pc_c]
        live = (np.abs(cc[:, 1] - pts[pc_o, 1]) < R) & (cc[:, 0] - R < pts[pc_o, 0])
        pc_o, pc_c = pc_o[live], pc_c[live]
        n_arcs = counts[pc_c]
        total = int(n_arcs.sum())
        offs = np.repeat(np.cumsum(n_arcs) - n_arcs, n_arcs)
        within = np.arange(total) - offs
        po = [np.repeat(pc_o, n_arcs)]
        pe = [by_circle[np.repeat(starts[pc_c], n_arcs) + within]]
        walls = np.flatnonzero(self.e_circle < 0)
        if len(walls):
            wx0 = np.minimum(self.vx[self.e_u[walls]], self.vx[self.e_v[walls]])
            wx1 = np.maximum(self.vx[self.e_u[walls]], self.vx[self.e_v[walls]])
            wy0 = np.minimum(self.vy[self.e_u[walls]], self.vy[self.e_v[walls]])
            wy1 = np.maximum(self.vy[self.e_u[walls]], self.vy[self.e_v[walls]])
            m = (
                (wy0[None, :] <= pts[:, 1:2])
                & (wy1[None, :] >= pts[:, 1:2])
                & (wx0[None, :] <= pts[:, 0:1])
                & (wx1[None, :] >= pts[:, 0:1] - 1.1 * R)
            )
            ko, kw = np.nonzero(m)
            po.append(ko)
            pe.append(walls[kw])
        if not po:
            return [-1] * len(pts)
        pair_o = np.concatenate(po)
        pair_e = np.concatenate(pe)
        he = self._shoot(pts[:, 0], pts[:, 1], pair_o, pair_e)
        face = np.where(he >= 0, self.he_final[np.maximum(he, 0)], -1)
        return face.tolist()

    # -------------------------------------------------------------- labels, adjacency
    def _labels_and_adjacency(
        self, pose_face: list[int]
    ) -> tuple[list[int], list[tuple[int, ...]]]:
        """Adjacency through shared arcs; labels propagated across arcs from exact seeds.

        Crossing an arc of circle ``c`` from outside to inside adds ``c``'s poses to the
        label.  Each connected part of the face graph is seeded with the exact circle test
        at a pose centre lying in it (robust: pose centres are far from circles).
        """
        nf = self.n_faces
        if nf == 0:
            return [], []
        arcs = np.flatnonzero(self.e_circle >= 0)
        f_in = self.he_final[2 * arcs]  # left of the CCW half-edge: inside the circle
        f_out = self.he_final[2 * arcs + 1]
        ok = (f_in >= 0) & (f_out >= 0) & (f_in != f_out)
        f_in, f_out, circ = f_in[ok], f_out[ok], self.e_circle[arcs[ok]]
        key = np.minimum(f_in, f_out) * nf + np.maximum(f_in, f_out)
        _, first = np.unique(key, return_index=True)
        fa, fb, fc = f_in[first], f_out[first], circ[first]
        # directed copies: (outside -> inside) enters circle c, (inside -> outside) leaves it
        src = np.concatenate([fb, fa])
        dst = np.concatenate([fa, fb])
        enter = np.concatenate([np.ones(len(fa), bool), np.zeros(len(fa), bool)])
        dcirc = np.concatenate([fc, fc])
        order = np.lexsort((dst, src))
        src, dst, enter, dcirc = src[order], dst[order], enter[order], dcirc[order]
        indptr = np.r_[0, np.cumsum(np.bincount(src, minlength=nf))].tolist()
        dst_list = dst.tolist()
        neighbors = [tuple(dst_list[indptr[i] : indptr[i + 1]]) for i in range(nf)]
        self.deadline.check()
        graph = coo_matrix((np.ones(len(src)), (src, dst)), shape=(nf, nf)).tocsr()
        n_parts, part = connected_components(graph, directed=False)
        seed_of_part = np.full(n_parts, -1, np.int64)
        seed_pose = np.full(n_parts, -1, np.int64)
        for p, f in enumerate(pose_face):
            if f >= 0 and seed_of_part[part[f]] < 0:
                seed_of_part[part[f]] = f
                seed_pose[part[f]] = p
        labels = [0] * nf
        masks = self.circle_mask
        dkey = src * nf + dst
        for k in range(n_parts):
            seed = int(seed_of_part[k])
            if seed < 0:
                seed = int(np.flatnonzero(part == k)[0])
                # a free-space part holding no pose: the exact test at a point inside
                # (the builder's own frame, hence rotation 0)
                q = _face_polygon(self._arrangement(0.0), seed).point_on_surface()
                point = np.array([q.x, q.y])
            else:
                point = self.poses[seed_pose[k]]
            labels[seed] = self._exact_label(point)
            nodes, pred = breadth_first_order(graph, seed, directed=False)
            nodes = nodes[1:]
            parents = pred[nodes]
            idx = np.searchsorted(dkey, parents * nf + nodes)
            for f, par, c, ent in zip(
                nodes.tolist(),
                parents.tolist(),
                dcirc[idx].tolist(),
                enter[idx].tolist(),
                strict=True,
            ):
                labels[f] = (labels[par] | masks[c]) if ent else (labels[par] & ~masks[c])
        return labels, neighbors

    def _exact_label(self, point: np.ndarray) -> int:
        p = np.asarray(point, dtype=float).reshape(2)
        d = np.hypot(self.centers[:, 0] - p[0], self.centers[:, 1] - p[1])
        mask = 0
        for c in np.flatnonzero(d < self.R).tolist():
            mask |= self.circle_mask[c]
        return mask


# ====================================================================== face shapes
def _cycle_points(arr: _Arrangement, first_he: int, per_radian: float = 24.0) -> np.ndarray:
    pts = []
    he = first_he
    while True:
        e = he >> 1
        c = arr.e_circle[e]
        if c < 0:
            u = arr.e_u[e] if he % 2 == 0 else arr.e_v[e]
            pts.append((arr.vx[u], arr.vy[u]))
        else:
            t0, t1 = arr.e_t0[e], arr.e_t1[e]
            k = max(2, math.ceil((t1 - t0) * per_radian))
            ts = np.linspace(t0, t1, k + 1)[:-1] if he % 2 == 0 else np.linspace(t1, t0, k + 1)[:-1]
            cx, cy = arr.centers[c]
            pts.extend(
                zip(
                    (cx + arr.R * np.cos(ts)).tolist(),
                    (cy + arr.R * np.sin(ts)).tolist(),
                    strict=False,
                )
            )
        he = int(arr.he_next[he])
        if he == first_he:
            break
    ca, sa = math.cos(arr.rotation), math.sin(arr.rotation)
    return np.asarray(pts) @ np.array([[ca, -sa], [sa, ca]])


def _face_polygon(arr: _Arrangement, f: int) -> Polygon:
    cycles = arr.face_cycles[f]
    if not cycles:
        return Polygon()
    rings = [_cycle_points(arr, he) for he in cycles]
    shell, holes = rings[0], [r for r in rings[1:] if len(r) >= 3]
    poly = Polygon(shell, holes)
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
        if poly.geom_type != "Polygon":
            parts = [g for g in getattr(poly, "geoms", []) if g.geom_type == "Polygon"]
            poly = max(parts, key=lambda g: g.area) if parts else Polygon()
    return poly
