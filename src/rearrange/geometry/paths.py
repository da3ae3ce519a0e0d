"""Collision-free polylines for one move: a disc's centre from a start to a goal.

The space a moving disc's centre may use is the instance's free space (the workspace eroded by
``r``) minus the discs of radius ``2r`` around every other disc's centre.  :func:`find_path`
approximates each such disc by a polygon that *contains* it (so any path outside the polygons
is truly clear), triangulates what is left (GEOS constrained Delaunay), searches the triangle
graph (Dijkstra in scipy) and pulls the string tight through the triangle channel (the funnel
algorithm), so the result is short and stays inside the channel, hence valid.

Speed comes from doing little work for the common case and more only when needed, in stages
that each can only *remove* freedom (so a path found at any stage is valid):

1. the straight segment, if an exact test shows it is clear;
2. corridors round the straight segment (or round a ``guide`` polyline derived from the
   region graph's face walk), with only the obstacles near them (see :data:`GUIDED` and
   :data:`STRAIGHT`);
3. the whole free space, first with coarse polygons, then with *refined* ones.

A stage in which an endpoint's piece of free space lies wholly inside the window without the
other endpoint has found a whole component: later stages of its resolution are skipped (and
at the refined resolution the answer "no path" is final), so a disc shut in a small pocket is
answered quickly.  Infeasible queries never triangulate the whole space.

Coarse polygons are 16-gons (overshoot 1.96 %).  Refined ones keep that resolution only where
a circle is farther than ``0.08 * 2r`` from every other circle and wall (there the overshoot
cannot close a passage) and use 64 segments per quarter circle elsewhere (vertex radius
``2r / cos(pi / 256)``, overshoot ``7.6e-5 * 2r``, less than the region graph's inflation of
``1.5e-4``).  Only refined stages may answer "no path".

Start and goal may touch obstacles (discs exactly ``2r`` apart) or walls: every polygon that
could contain the start or goal gets a tangent edge exactly in their direction, so the point
lies outside it (or on its edge), and points are located in the triangulation with a small
tolerance.  An endpoint in a cusp (a disc touching another disc that touches a wall, say),
which every containing polygon shuts, leaves it by a short segment checked exactly.  Every
returned polyline is checked exactly once more before it is returned.

Passages of zero width (the single point two discs exactly ``4r`` apart leave, a chain of
touching discs) are usually lost, as in the region graph, which counts them as closed; where
rounding leaves one open, the path through it is exactly valid (it touches).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
import shapely.errors
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rearrange.instance import Instance, RectangleWorkspace

Point = tuple[float, float]

#: Fine resolution: tangent directions per quarter circle (the region graph uses the same).
QUARTER_SEGMENTS = 64
#: Number of fine tangent directions around a circle.
FINE = 4 * QUARTER_SEGMENTS
#: Coarse polygons keep every ``COARSE_STEP``-th fine direction (16-gons, overshoot 1.96 %).
COARSE_STEP = 16
#: A circle is refined where it comes within ``NEAR * 2r`` of another circle or a wall.
NEAR = 0.08
#: Corridors tried, with a guide polyline, before the whole free space: (round which line,
#: half-width in units of ``2r``, refined polygons?).  A guide from the region graph's walk
#: has the walk's covered faces within ``2r * (1 + 1.5e-4)`` of it, so refined polygons in
#: its first corridor leave a path there; coarse ones usually do too, and cost less.
GUIDED = (("guide", 1.01, False), ("guide", 1.01, True), ("guide", 3.0, False))
#: The same without a guide: round the straight segment from start to goal.
STRAIGHT = (("straight", 1.1, False), ("straight", 3.0, False))
#: Then the whole free space: coarse polygons (often enough), then refined (the last word).
FULL = (False, True)
#: Relative tolerance (times the instance size) of point location and exact self-checks.
_REL_EPS = 1e-11


def find_path(
    instance: Instance,
    start_xy: Sequence[float],
    goal_xy: Sequence[float],
    obstacles: np.ndarray | Sequence[Sequence[float]],
    guide: Sequence[Sequence[float]] | np.ndarray | None = None,
) -> list[Point] | None:
    """A collision-free polyline for a disc's centre from ``start_xy`` to ``goal_xy``.

    Parameters
    ----------
    instance
        The instance (its free space and radius).
    start_xy, goal_xy
        The moving disc's current and new centre.
    obstacles
        ``(k, 2)`` centres of the other discs, which stay where they are during the move.
    guide
        Optional polyline the route probably follows (e.g. points of the region graph's face
        walk); it only decides which corridor is tried first, never validity.

    Returns
    -------
    list of (x, y) or None
        The polyline (first point exactly ``start_xy``, last exactly ``goal_xy``; at least two
        points), whose every segment keeps distance ``>= 2r`` from every obstacle centre and
        stays in the free space; ``None`` when the goal is not reachable (or the start or
        goal collides).

    Examples
    --------
    >>> from rearrange.instance import Instance
    >>> inst = Instance.model_validate({"workspace": {"width": 10, "height": 4},
    ...     "radius": 1, "starts": [[1, 1]], "goals": [[9, 1]]})
    >>> find_path(inst, (1, 1), (9, 1), [[5, 2.5]]) is None  # the other disc blocks the room
    True
    >>> find_path(inst, (1, 1), (9, 1), [])  # nothing in the way
    [(1.0, 1.0), (9.0, 1.0)]
    """
    ctx = _Context(instance, start_xy, goal_xy, obstacles)
    return ctx.solve(guide)


class _Context:
    """The data of one path query and the stages that answer it."""

    def __init__(
        self,
        instance: Instance,
        start_xy: Sequence[float],
        goal_xy: Sequence[float],
        obstacles: np.ndarray | Sequence[Sequence[float]],
    ) -> None:
        self.instance = instance
        self.r = float(instance.radius)
        self.R = 2.0 * self.r
        self.s = _as_point(start_xy, "start_xy")
        self.g = _as_point(goal_xy, "goal_xy")
        obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(obs)):
            raise ValueError("obstacles must be finite (x, y) centres")
        self.obstacles = obs
        self.eps = _REL_EPS * max(instance.size, self.R)
        self.free_space = instance.free_space
        self.rectangle = isinstance(instance.workspace, RectangleWorkspace)
        # endpoints this close to a piece of the space are joined to it by a checked segment
        self.snap = max(1e-3 * self.r, 10 * self.eps)
        self._escape_cache: dict[Point, np.ndarray] = {}

    # ------------------------------------------------------------------ driver
    def solve(self, guide: Sequence[Sequence[float]] | np.ndarray | None) -> list[Point] | None:
        s, g = self.s, self.g
        slack = self._endpoint_slack()
        if slack is None:
            return None
        self.slack = slack
        if math.dist(s, g) <= self.eps:
            return [s, g]
        if self._segments_clear(np.array([s, g])):
            return [s, g]
        straight = np.array([s, g])
        lines = {"straight": straight}
        lines["guide"] = straight if guide is None else _guide_line(s, g, guide)
        reach = self.R / math.cos(math.pi / (FINE / COARSE_STEP))  # largest vertex radius
        obs = self.obstacles
        near: dict[str, np.ndarray] = {}
        # A stage is "closed" when an endpoint's piece of its space lies inside the window
        # and lacks the other endpoint: that piece is then a whole component of the free space
        # at that resolution, so no later stage of the same resolution can succeed, and at
        # the refined resolution the answer is final.
        coarse_closed = False
        done = set()
        for kind, width, refined in GUIDED if guide is not None else STRAIGHT:
            if (coarse_closed and not refined) or (kind, width, refined) in done:
                continue
            line = lines[kind]
            if kind not in near:
                near[kind] = (
                    _point_segment_distances(obs, line[:-1], line[1:]).min(axis=0)
                    if len(obs)
                    else np.empty(0)
                )
            half = width * self.R
            corridor = _corridor(line, half)
            sel = np.flatnonzero(near[kind] < half * _CORRIDOR_GROWTH + reach)
            path, closed = self._stage(corridor, sel, refined=refined)
            done.add((kind, width, refined))
            if path is not None:
                return path
            if closed and not refined:  # shut at the coarse resolution: is it really?
                coarse_closed = True
                path, closed = self._stage(corridor, sel, refined=True)
                done.add((kind, width, True))
                if path is not None:
                    return path
            if closed:
                return None
        everything = np.arange(len(obs))
        for refined in FULL:
            if coarse_closed and not refined:
                continue
            path, closed = self._stage(None, everything, refined=refined)
            if path is not None or refined:
                return path
        return None
        everything = np.arange(len(obs))
        for refined in FULL:
            path, closed = self._stage(None, everything, refined=refined)
            if path is not None or refined:
                return path
        return None

    def _endpoint_slack(self) -> float | None:
        """How far start and goal already fall short of exact clearance (``None``: collide).

        Instances are validated with a tolerance, so an endpoint may sit a hair closer than
        ``2r`` to an obstacle; the path may be that close too, but no closer.
        """
        tol = self.instance.tolerance
        pts = np.array([self.s, self.g])
        short = 0.0
        if len(self.obstacles):
            d = np.sqrt(((pts[:, None, :] - self.obstacles[None]) ** 2).sum(axis=2)).min()
            short = max(short, self.R - float(d))
        wall = self._wall_distance(pts)
        short = max(short, self.r - float(wall.min()))
        if short > tol:
            return None
        return max(short, 0.0) + self.eps

    # ------------------------------------------------------------------ exact tests
    def _wall_distance(self, pts: np.ndarray) -> np.ndarray:
        """Signed distance of points to the workspace boundary (negative outside)."""
        ws = self.instance.workspace_polygon
        if self.rectangle:
            x0, y0, x1, y1 = ws.bounds
            return np.minimum.reduce(
                [pts[:, 0] - x0, x1 - pts[:, 0], pts[:, 1] - y0, y1 - pts[:, 1]]
            )
        geoms = shapely.points(pts)
        d = shapely.distance(ws.boundary, geoms)
        return np.where(shapely.contains_xy(ws, pts[:, 0], pts[:, 1]), d, -d)

    def _segments_clear(self, pts: np.ndarray) -> bool:
        """Exact test of the polyline ``pts``: clearance ``>= 2r`` and ``>= r`` from walls."""
        limit = self.R - self.slack
        if len(self.obstacles):
            d = _point_segment_distances(self.obstacles, pts[:-1], pts[1:])
            if float(d.min()) < limit:
                return False
        ws = self.instance.workspace_polygon
        if self.rectangle:  # convex: the vertices decide
            return bool(self._wall_distance(pts).min() >= self.r - self.slack)
        segs = shapely.linestrings(np.stack([pts[:-1], pts[1:]], axis=1))
        if float(shapely.distance(ws.boundary, segs).min()) < self.r - self.slack:
            return False
        return bool(np.all(shapely.contains_xy(ws, pts[:, 0], pts[:, 1])))

    # ------------------------------------------------------------------ one stage
    def _stage(
        self, window: shapely.Geometry | None, sel: np.ndarray, refined: bool
    ) -> tuple[list[Point] | None, bool]:
        """Route inside ``window`` (the whole free space if ``None``) around obstacles ``sel``.

        Returns the path (or ``None``) and whether the answer is *closed*: an endpoint's piece
        of this stage's space does not reach the window's edge and lacks the other endpoint,
        so a larger window at the same resolution cannot help.
        """
        try:
            return self._stage_geometry(window, sel, refined)
        except shapely.errors.GEOSException:  # a degenerate overlay: this stage gives up
            return None, False

    def _stage_geometry(
        self, window: shapely.Geometry | None, sel: np.ndarray, refined: bool
    ) -> tuple[list[Point] | None, bool]:
        fs = self.free_space
        if fs.is_empty or fs.area <= 0:
            return None, True
        space = fs if window is None else shapely.intersection(fs, window)
        centres = self.obstacles[sel]
        if len(centres) and not space.is_empty:
            space = shapely.difference(space, shapely.union_all(self._polygons(centres, refined)))
        parts = shapely.get_parts(space)
        parts = parts[shapely.area(parts) > 0]
        entry_s = self._entries(parts, self.s)
        entry_g = self._entries(parts, self.g)
        common = [k for k in entry_s if k in entry_g]
        if not common:
            if window is None:
                return None, True
            edge = shapely.boundary(window)
            closed = False
            for p, entry in ((self.s, entry_s), (self.g, entry_g)):
                mine = parts[list(entry)]
                # (a piece cut by the window shares its edge only up to rounding: measure)
                touches = np.any(shapely.distance(mine, edge) <= 100 * self.eps)
                if shapely.contains_xy(window, *p) and not touches:
                    closed = True
            return None, closed
        for k in common:  # usually one piece; more only when an endpoint touches several
            path = self._route_in(parts[k], entry_s[k], entry_g[k])
            if path is not None:
                return path, False
        return None, False

    def _route_in(
        self, part: shapely.Geometry, via_s: Point | None, via_g: Point | None
    ) -> list[Point] | None:
        """The path through one piece, entering and leaving by the given escape points."""
        mesh = _Mesh.build(part)
        if mesh is None:
            return None
        a = self.s if via_s is None else via_s
        b = self.g if via_g is None else via_g
        core = mesh.route(a, b, self.eps * 10, part)
        if core is None:
            return None
        path = (
            ([self.s] if via_s is not None else []) + core + ([self.g] if via_g is not None else [])
        )
        if not self._segments_clear(np.asarray(path)):  # numerical safety net
            return None
        path[0], path[-1] = self.s, self.g
        return path

    def _entries(self, parts: np.ndarray, p: Point) -> dict[int, Point | None]:
        """The pieces an endpoint can enter: directly (``None``) or via an escape point.

        An endpoint within the snapping distance of a piece joins it directly.  One that is
        not (wedged in a cusp between a touching disc and a wall, say, where every containing
        polygon closes the space) leaves by a short segment that is checked exactly.
        """
        if len(parts) == 0:
            return {}
        d = shapely.distance(parts, shapely.Point(p))
        near = np.flatnonzero(d <= self.snap)
        if len(near):
            return {int(k): None for k in near[np.argsort(d[near])]}
        out: dict[int, Point | None] = {}
        cands = self._escapes(p)
        if len(cands) == 0:
            return out
        dist = shapely.distance(parts[:, None], shapely.points(cands)[None, :])
        for c in range(len(cands)):
            for k in np.flatnonzero(dist[:, c] <= 10 * self.eps):
                out.setdefault(int(k), (float(cands[c, 0]), float(cands[c, 1])))
        return out

    def _escapes(self, p: Point) -> np.ndarray:
        """Points ``q`` near ``p`` such that the segment ``p -> q`` is exactly clear.

        Directions: 64 around, plus the tangents of every obstacle circle and wall that ``p``
        touches (in a cusp only those work); lengths from ``0.01`` to ``0.4`` times ``2r``.
        Sorted by length, shortest first.
        """
        cached = self._escape_cache.get(p)
        if cached is not None:
            return cached
        R = self.R
        pv = np.asarray(p)
        dirs = [np.linspace(0.0, 2 * math.pi, 64, endpoint=False)]
        obs = self.obstacles
        if len(obs):
            dist = np.hypot(*(obs - pv).T)
            for c in obs[dist < R * (1 + 1e-6)]:
                a = math.atan2(p[1] - c[1], p[0] - c[0])
                dirs.append(np.array([a + math.pi / 2, a - math.pi / 2]))
        ws = self.instance.workspace_polygon
        b = shapely.get_coordinates(shapely.shortest_line(ws.boundary, shapely.Point(p)))[0]
        if math.dist(b, p) < self.r * (1 + 1e-6):
            a = math.atan2(p[1] - b[1], p[0] - b[0])
            dirs.append(np.array([a + math.pi / 2, a - math.pi / 2]))
        ang = np.concatenate(dirs)
        lengths = R * np.array([0.01, 0.03, 0.1, 0.2, 0.4])
        q = pv + (lengths[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)[None])
        q = q.reshape(-1, 2)
        ok = np.ones(len(q), dtype=bool)
        limit = R - self.slack
        if len(obs):
            close = obs[np.hypot(*(obs - pv).T) < 2.5 * R]
            if len(close):
                a = np.broadcast_to(pv, q.shape)
                ok &= _point_segment_distances(close, a, q).min(axis=1) >= limit
        segs = shapely.linestrings(np.stack([np.broadcast_to(pv, q.shape), q], axis=1))
        ok &= shapely.distance(ws.boundary, segs) >= self.r - self.slack
        ok &= shapely.contains_xy(ws, q[:, 0], q[:, 1])
        out = q[ok]
        self._escape_cache[p] = out
        return out

    # ------------------------------------------------------------------ polygons
    def _polygons(self, centres: np.ndarray, refined: bool) -> np.ndarray:
        """Containing polygons of the ``2r``-discs around ``centres``.

        Coarse: every ``COARSE_STEP``-th fine tangent direction.  Refined: plus every fine
        direction near another circle or a wall.  Always: a tangent exactly towards the start
        and goal for every polygon that could contain them.
        """
        k = len(centres)
        R = self.R
        keep = np.zeros((k, FINE), dtype=bool)
        keep[:, ::COARSE_STEP] = True
        if refined:
            keep |= self._refine_mask(centres)
        rows, cols = np.nonzero(keep)
        step = 2.0 * math.pi / FINE
        angles = cols * step
        # tangents towards the endpoints
        reach = R / math.cos(math.pi / (FINE / COARSE_STEP))
        extra_rows, extra_angles = [], []
        for p in (self.s, self.g):
            d = np.hypot(centres[:, 0] - p[0], centres[:, 1] - p[1])
            for i in np.flatnonzero(d < reach * (1 + 1e-9)):
                extra_rows.append(i)
                extra_angles.append(
                    math.atan2(p[1] - centres[i, 1], p[0] - centres[i, 0]) % (2 * math.pi)
                )
        if extra_rows:
            rows = np.concatenate([rows, np.asarray(extra_rows)])
            angles = np.concatenate([angles, np.asarray(extra_angles)])
            order = np.lexsort((angles, rows))
            rows, angles = rows[order], angles[order]
        return self._polygons_from(centres, rows, angles)

    def _polygons_from(
        self, centres: np.ndarray, rows: np.ndarray, angles: np.ndarray
    ) -> np.ndarray:
        """Polygons from tangent angles sorted by (row, angle): one vertex between neighbours."""
        n = len(rows)
        first = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
        last = np.r_[first[1:], n] - 1
        nxt = np.arange(1, n + 1)
        nxt[last] = first
        gap = angles[nxt] - angles
        gap[last] += 2 * math.pi
        dup = gap <= 1e-12  # a tangent given twice (an endpoint on a grid direction)
        if dup.any():
            return self._polygons_from(centres, rows[~dup], angles[~dup])
        mid = angles + gap / 2
        rad = self.R / np.cos(gap / 2)
        xy = centres[rows] + rad[:, None] * np.stack([np.cos(mid), np.sin(mid)], axis=1)
        return shapely.polygons(shapely.linearrings(xy, indices=rows))

    def _refine_mask(self, centres: np.ndarray) -> np.ndarray:
        """Fine directions of each circle that come within ``NEAR * 2r`` of something else."""
        k = len(centres)
        R = self.R
        delta = NEAR * R
        band_dirs: list[np.ndarray] = []  # direction phi of the other thing, per band
        band_lo: list[np.ndarray] = []  # cos(psi) range of the band
        band_hi: list[np.ndarray] = []
        band_row: list[np.ndarray] = []
        # circle-circle bands: points of circle i within delta of disc j, not deep inside it
        # (j ranges over every obstacle, also those outside this stage's window)
        diff = self.obstacles[None, :, :] - centres[:, None, :]
        dist = np.hypot(diff[..., 0], diff[..., 1])
        ii, jj = np.nonzero((dist < 2 * R + delta) & (dist > 0))
        if len(ii):
            d = dist[ii, jj]
            band_row.append(ii)
            band_dirs.append(np.arctan2(diff[ii, jj, 1], diff[ii, jj, 0]))
            band_lo.append((R * R + d * d - (R + delta) ** 2) / (2 * R * d))
            band_hi.append(d / (2 * R))  # beyond this, the point is covered by disc j
        # wall bands
        if self.rectangle:
            x0, y0, x1, y1 = self.free_space.bounds
            for h, phi in (
                (centres[:, 0] - x0, math.pi),
                (x1 - centres[:, 0], 0.0),
                (centres[:, 1] - y0, -math.pi / 2),
                (y1 - centres[:, 1], math.pi / 2),
            ):
                rows = np.flatnonzero(h < R + delta)
                if len(rows):
                    band_row.append(rows)
                    band_dirs.append(np.full(len(rows), phi))
                    band_lo.append((h[rows] - delta) / R)
                    band_hi.append(h[rows] / R + 1e-9)
        mask = np.zeros((k, FINE), dtype=bool)
        if not self.rectangle:
            # general free space: refine every circle that comes near its boundary entirely
            near = shapely.distance(self.free_space.boundary, shapely.points(centres))
            mask[near < R + delta] = True
        if not band_row:
            return mask
        row = np.concatenate(band_row)
        phi = np.concatenate(band_dirs)
        lo = np.clip(np.concatenate(band_lo), -1.0, 1.0)
        hi = np.clip(np.concatenate(band_hi), -1.0, 1.0)
        good = lo < hi
        row, phi, lo, hi = row[good], phi[good], lo[good], hi[good]
        psi_near = np.arccos(hi)  # small angle: closest to phi
        psi_far = np.arccos(lo)
        step = 2.0 * math.pi / FINE
        margin = 1.5 * step
        # two intervals per band: phi + [psi_near, psi_far] and phi - [psi_far, psi_near]
        starts = np.concatenate([phi + psi_near - margin, phi - psi_far - margin])
        ends = np.concatenate([phi + psi_far + margin, phi - psi_near + margin])
        rows2 = np.concatenate([row, row])
        i0 = np.floor(starts / step).astype(np.int64)
        i1 = np.ceil(ends / step).astype(np.int64)
        length = np.minimum(i1 - i0 + 1, FINE)
        i0 %= FINE
        acc = np.zeros((k, 2 * FINE + 1), dtype=np.int32)
        np.add.at(acc, (rows2, i0), 1)
        np.add.at(acc, (rows2, i0 + length), -1)
        cover = np.cumsum(acc, axis=1)
        mask |= (cover[:, :FINE] + cover[:, FINE : 2 * FINE]) > 0
        return mask


class _Mesh:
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
    def build(cls, space: shapely.Geometry) -> _Mesh | None:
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
            s2 = _nearest_on(space, s)
            head = [s]
            s = s2
            ts, ds = self.locate(s)
            if ds < -tol:
                return None
        tg, dg = self.locate(g)
        if dg < -tol:
            g2 = _nearest_on(space, g)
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
        core = _funnel(portals)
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


def _funnel(portals: list[tuple[Point, Point]]) -> list[Point]:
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


def _nearest_on(space: shapely.Geometry, p: Point) -> Point:
    """The point of ``space`` nearest to ``p``."""
    q = shapely.shortest_line(space, shapely.Point(p))
    x, y = shapely.get_coordinates(q)[0]
    return (float(x), float(y))


def _point_segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances ``(segments, points)`` from every point to every segment ``a[s] -> b[s]``."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    rel = points[None, :, :] - a[:, None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("skj,sj->sk", rel, d) / dd[:, None]
    t = np.where(dd[:, None] > 0, np.clip(t, 0.0, 1.0), 0.0)
    closest = a[:, None, :] + t[..., None] * d[:, None, :]
    return np.hypot(points[None, :, 0] - closest[..., 0], points[None, :, 1] - closest[..., 1])


#: How far a corridor's polygon reaches beyond its nominal half-width (see :func:`_corridor`).
_CORRIDOR_GROWTH = 1.0 / math.cos(math.pi / 8)


def _corridor(line: np.ndarray, half: float) -> shapely.Geometry:
    """A polygon holding every point within ``half`` of the polyline ``line``.

    GEOS approximates round joins and caps by inscribed chords (two per quarter circle), so
    the width is enlarged by ``1 / cos(pi / 8)`` to contain the true round buffer.  (Mitre
    joins would lose the tip of a polyline that turns back on itself.)
    """
    return shapely.buffer(shapely.linestrings(line), half * _CORRIDOR_GROWTH, quad_segs=2)


def _guide_line(s: Point, g: Point, guide: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """The guide polyline, starting at ``s`` and ending at ``g``."""
    pts = np.vstack([[s], np.asarray(guide, dtype=float).reshape(-1, 2), [g]])
    keep = np.r_[True, np.any(pts[1:] != pts[:-1], axis=1)]  # no zero-length segments
    return pts[keep] if keep.sum() >= 2 else np.array([s, g])


def _as_point(p: Sequence[float], name: str) -> Point:
    arr = np.asarray(p, dtype=float).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite (x, y) pair, got {p!r}")
    return (float(arr[0]), float(arr[1]))


__all__ = ["find_path"]
