"""The staged path finder: cheap exact tests first, triangulated corridors, then everything.

See :mod:`rearrange.geometry.paths` for the stages and their guarantees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
import shapely.errors

from rearrange.geometry.normalize import Normalization
from rearrange.geometry.paths.discs import COARSE_STEP, FINE, DiscPolygons
from rearrange.geometry.paths.mesh import Mesh
from rearrange.instance import Instance, RectangleWorkspace

Point = tuple[float, float]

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
    *,
    radius: float | None = None,
    obstacle_radii: np.ndarray | Sequence[float] | None = None,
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
    radius, obstacle_radii
        Discs of different sizes: the moving disc's radius ``r_i`` and each obstacle's
        ``r_j``.  The path then keeps ``r_i + r_j`` from obstacle ``j`` and stays in the
        workspace eroded by ``r_i``.  Default: the instance's one radius for both (an
        instance whose discs differ needs ``radius``).

    Returns
    -------
    list of (x, y) or None
        The polyline (first point exactly ``start_xy``, last exactly ``goal_xy``; at least two
        points), whose every segment keeps distance ``>= 2r`` (``r_i + r_j``) from every
        obstacle centre and stays in the free space; ``None`` when the goal is not reachable
        (or the start or goal collides).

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
    r, obs_r = _radii(instance, radius, obstacle_radii, len(np.asarray(obstacles).reshape(-1, 2)))
    norm = _normalization(instance)
    if norm is None:
        return _Context(instance, start_xy, goal_xy, obstacles, r, obs_r).solve(guide)
    # far from the origin, tiny or huge: solve in the exactly normalised frame, map back
    s = _as_point(start_xy, "start_xy")
    g = _as_point(goal_xy, "goal_xy")
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(obs)):
        raise ValueError("obstacles must be finite (x, y) centres")
    fwd = norm.to_normalized
    line = None if guide is None else fwd(np.asarray(guide, dtype=float).reshape(-1, 2))
    ns, ng = fwd([s, g])
    nobs = (obs - np.asarray(norm.origin)) / norm.scale  # the same exact map, vectorised
    s_ = norm.scale  # a power of two: dividing the radii is exact
    path = _Context(
        norm.instance, ns, ng, nobs, r / s_, None if obs_r is None else obs_r / s_
    ).solve(line)
    if path is None:
        return None
    out = norm.to_original(path)
    out[0], out[-1] = s, g
    return out


def _radii(
    instance: Instance,
    radius: float | None,
    obstacle_radii: np.ndarray | Sequence[float] | None,
    k: int,
) -> tuple[float, np.ndarray | None]:
    """The moving disc's radius and the obstacles' (``None``: all the moving disc's)."""
    if radius is None:
        if instance.radius is None:
            raise ValueError("the discs differ in size: give the moving disc's radius")
        radius = instance.radius
    r = float(radius)
    if obstacle_radii is None:
        if instance.radius is None or r != instance.radius:
            raise ValueError("the discs differ in size: give the obstacles' radii")
        return r, None
    obs_r = np.asarray(obstacle_radii, dtype=float).reshape(-1)
    if len(obs_r) != k:
        raise ValueError(f"{len(obs_r)} obstacle radii for {k} obstacles")
    if instance.radius is not None and r == instance.radius and np.all(obs_r == r):
        return r, None  # one size after all: exactly the uniform query
    return r, obs_r


#: Free spaces of the discs of different sizes find_path saw last ((id, r) -> (inst, space)).
_FREE_SPACES: dict[tuple[int, float], tuple[Instance, shapely.Geometry]] = {}


def _free_space(instance: Instance, r: float) -> shapely.Geometry:
    """``instance.free_space_for(r)``, remembered for the last few (instance, radius) pairs."""
    if instance.radius is not None and r == instance.radius:
        return instance.free_space
    key = (id(instance), r)
    hit = _FREE_SPACES.get(key)
    if hit is not None and hit[0] is instance:
        return hit[1]
    space = instance.free_space_for(r)
    if len(_FREE_SPACES) >= 32:
        _FREE_SPACES.pop(next(iter(_FREE_SPACES)))
    _FREE_SPACES[key] = (instance, space)
    return space


#: Normalisations of the instances find_path saw last (id -> (instance, map or None)).
_NORMALIZED: dict[int, tuple[Instance, Normalization | None]] = {}


def _normalization(instance: Instance) -> Normalization | None:
    """The exact normalisation of ``instance``, or ``None`` when it is the identity."""
    hit = _NORMALIZED.get(id(instance))
    if hit is not None and hit[0] is instance:
        return hit[1]
    norm: Normalization | None = Normalization.of(instance)
    if norm is not None and norm.origin == (0.0, 0.0) and norm.scale == 1.0:
        norm = None
    if len(_NORMALIZED) >= 8:
        _NORMALIZED.pop(next(iter(_NORMALIZED)))
    _NORMALIZED[id(instance)] = (instance, norm)
    return norm


class _Context:
    """The data of one path query and the stages that answer it."""

    def __init__(
        self,
        instance: Instance,
        start_xy: Sequence[float],
        goal_xy: Sequence[float],
        obstacles: np.ndarray | Sequence[Sequence[float]],
        radius: float,
        obstacle_radii: np.ndarray | None = None,
    ) -> None:
        self.instance = instance
        self.r = float(radius)
        obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(obs)):
            raise ValueError("obstacles must be finite (x, y) centres")
        self.obstacles = obs
        #: each obstacle's circle radius (``2r``, or ``r_i + r_j`` for discs of other sizes)
        self.obstacle_R: np.ndarray | None = None
        self.R = 2.0 * self.r
        if obstacle_radii is not None:
            self.obstacle_R = self.r + np.asarray(obstacle_radii, dtype=float)
            if len(obs):
                self.R = float(self.obstacle_R.max())  # the scale of corridors and steps
        self.s = _as_point(start_xy, "start_xy")
        self.g = _as_point(goal_xy, "goal_xy")
        self.eps = _REL_EPS * max(instance.size, self.R)
        self.free_space = _free_space(instance, self.r)
        self.rectangle = isinstance(instance.workspace, RectangleWorkspace)
        # endpoints this close to a piece of the space are joined to it by a checked segment
        self.snap = max(1e-3 * self.r, 10 * self.eps)
        self._escape_cache: dict[Point, np.ndarray] = {}
        self.discs = DiscPolygons(
            self.R, self.s, self.g, obs, self.free_space, self.rectangle, self.obstacle_R
        )
        #: per obstacle, the clearance a path must keep (its circle's radius)
        self.clearance = self.discs.radii_of(np.arange(len(obs)))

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

    def _endpoint_slack(self) -> float | None:
        """How far start and goal already fall short of exact clearance (``None``: collide).

        Instances are validated with a tolerance, so an endpoint may sit a hair closer than
        ``2r`` to an obstacle; the path may be that close too, but no closer.
        """
        tol = self.instance.tolerance
        pts = np.array([self.s, self.g])
        short = 0.0
        if len(self.obstacles):
            d = np.sqrt(((pts[:, None, :] - self.obstacles[None]) ** 2).sum(axis=2))
            if self.obstacle_R is None:
                short = max(short, self.R - float(d.min()))
            else:
                short = max(short, float((self.obstacle_R[None, :] - d).max()))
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
        if len(self.obstacles):
            d = _point_segment_distances(self.obstacles, pts[:-1], pts[1:])
            if self.obstacle_R is None:
                if float(d.min()) < self.R - self.slack:
                    return False
            elif bool((d < self.obstacle_R[None, :] - self.slack).any()):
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
        if len(sel) and not space.is_empty:
            space = shapely.difference(space, shapely.union_all(self.discs.polygons(sel, refined)))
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
        mesh = Mesh.build(part)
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
        clearance = self.clearance
        if len(obs):
            dist = np.hypot(*(obs - pv).T)
            for c in obs[dist < clearance * (1 + 1e-6)]:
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
        if len(obs):
            near = np.hypot(*(obs - pv).T) < 2.5 * R
            close = obs[near]
            if len(close):
                a = np.broadcast_to(pv, q.shape)
                d = _point_segment_distances(close, a, q)
                if self.obstacle_R is None:
                    ok &= d.min(axis=1) >= R - self.slack
                else:
                    ok &= (d >= self.obstacle_R[near][None, :] - self.slack).all(axis=1)
        segs = shapely.linestrings(np.stack([np.broadcast_to(pv, q.shape), q], axis=1))
        ok &= shapely.distance(ws.boundary, segs) >= self.r - self.slack
        ok &= shapely.contains_xy(ws, q[:, 0], q[:, 1])
        out = q[ok]
        self._escape_cache[p] = out
        return out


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
