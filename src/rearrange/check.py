"""The exact plan checker: replay a plan against exact circles and the exact workspace.

The checker is the final judge of every plan, independent of the region graph and the path
finder (which approximate circles by polygons).  Replaying from the starts, each move must

1. begin at its disc's current centre (within the instance tolerance);
2. keep, along every segment, the disc inside the workspace: the segment stays at distance
   >= ``r_i - tol_i`` from every boundary ring (shapely's exact segment-to-ring distance), so
   it never crosses the boundary and, since every path starts at a centre inside the
   workspace, lies inside the polygon and outside its holes;
3. keep, along every segment, distance >= ``r_i + r_j - tol_ij`` from every other disc
   ``j``'s current centre (closed-form point-to-segment distance; touching discs are allowed).

``r_i`` is the moving disc's radius (``2r`` for a pair of uniform discs); tolerances follow the
radii (:func:`rearrange.instance.radii.tolerance_for`; a pair uses its smaller disc's).

A ``solved`` plan must finally leave every disc on its goal.  A plan with another status
(``infeasible``, ``timeout``, ``error``) claims no solution: its moves, if any, are still
replayed and must be collision-free, but the discs need not end on their goals; a non-solved
plan without moves is trivially valid ("nothing to replay") and never ``solved``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from rearrange.instance import Instance, distinct_digits
from rearrange.instance.radii import pair_tolerances, tolerance_for
from rearrange.plan import Plan, PlanMove

#: (Segment, other disc) pairs measured at once: bounds the checker's memory, whatever a
#: path's length, to a few tens of MB.
SEGMENT_CHUNK = 1 << 16


@dataclass(frozen=True)
class Violation:
    """The first thing wrong with a plan.

    ``move_index``/``object``/``segment`` locate it (``None`` where they do not apply, e.g.
    ``segment`` for a wrong start point, ``move_index`` for a disc not on its goal at the
    end); ``found`` is the distance measured and ``needed`` the distance required.
    """

    kind: str  # "object", "start", "workspace", "collision", "goal"
    move_index: int | None
    object: int | None
    segment: int | None
    found: float
    needed: float
    message: str


@dataclass(frozen=True)
class CheckReport:
    """What the checker found.

    ``valid``: every move replays without collision (and, if goals are required, every disc
    ends on its goal).  ``solved``: valid and every disc ends on its goal.  ``transfers`` is
    the number of moves, ``buffers_used`` the number of moves that do not end on the moving
    object's goal.
    """

    valid: bool
    solved: bool
    transfers: int
    buffers_used: int
    violation: Violation | None = None
    status: str | None = None

    def summary(self) -> str:
        """One line: the verdict and the counts, or the first violation."""
        if self.violation is not None:
            return f"invalid plan: {self.violation.message}"
        unsolved_status = self.status not in (None, "solved")
        if self.transfers == 0 and unsolved_status:
            return f"valid (status {self.status}): no moves, nothing to replay"
        counts = (
            f"{self.transfers} transfer{'s' * (self.transfers != 1)}, "
            f"{self.buffers_used} buffer move{'s' * (self.buffers_used != 1)}"
        )
        if self.solved and not unsolved_status:
            return f"valid plan: {counts}, every disc ends on its goal"
        if unsolved_status:
            return f"valid moves (status {self.status}, not a solution): {counts}"
        return f"valid moves: {counts}; not every disc ends on its goal"


def point_segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from every point ``(k, 2)`` to every segment ``a[s] -> b[s]``: ``(s, k)``."""
    d = b - a  # (s, 2)
    dd = np.einsum("ij,ij->i", d, d)  # (s,)
    rel = points[None, :, :] - a[:, None, :]  # (s, k, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("skj,sj->sk", rel, d) / dd[:, None]
    t = np.where(dd[:, None] > 0, np.clip(t, 0.0, 1.0), 0.0)
    closest = a[:, None, :] + t[..., None] * d[:, None, :]
    return np.linalg.norm(points[None, :, :] - closest, axis=2)


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.12g}, {p[1]:.12g})"


class _Walls:
    """The workspace's boundary rings (outline, then holes), prepared once per check."""

    def __init__(self, instance: Instance) -> None:
        ws = instance.workspace_polygon
        self.radii = np.asarray(instance.radii, dtype=float)
        self.tols = tolerance_for(instance, self.radii)
        self.rings = np.asarray([ws.exterior, *ws.interiors], dtype=object)
        self.names = ["the workspace boundary"] + [f"hole {h}" for h in range(len(ws.interiors))]

    def violation(self, k: int, obj: int, pts: np.ndarray) -> Violation | None:
        """The first segment of ``pts`` along which the disc pokes out of the workspace.

        A segment clear of every ring does not cross the boundary, so it stays on the side of
        its first point; by induction from the (validated) starts, that is the inside.
        """
        for lo in range(0, len(pts) - 1, SEGMENT_CHUNK):
            v = self._chunk_violation(k, obj, pts, lo, lo + SEGMENT_CHUNK)
            if v is not None:
                return v
        return None

    def _chunk_violation(
        self, k: int, obj: int, pts: np.ndarray, lo: int, hi: int
    ) -> Violation | None:
        """The first violation among segments ``lo .. hi - 1``."""
        hi = min(hi, len(pts) - 1)
        a, b = pts[lo:hi], pts[lo + 1 : hi + 1]
        segs = shapely.linestrings(np.stack([a, b], axis=1))
        # GEOS divides by the squared length: use points for (numerically) zero-length pieces
        tiny = np.hypot(*(b - a).T) < 1e-100 * max(1.0, float(np.abs(a).max()))
        segs[tiny] = shapely.points(a[tiny])
        dist = shapely.distance(self.rings[:, None], segs[None, :])  # (rings, segments)
        r = float(self.radii[obj])
        # fail safe: a distance that is not a number counts as too close
        bad = np.flatnonzero(~(dist >= r - self.tols[obj]).all(axis=0))
        if len(bad) == 0:
            return None
        ring = int(np.argmin(np.nan_to_num(dist[:, bad[0]], nan=-np.inf)))
        d = float(dist[ring, bad[0]])
        s = lo + int(bad[0])
        found, needed = distinct_digits(d, r)
        return Violation(
            "workspace",
            k,
            obj,
            s,
            d,
            r,
            f"move {k} (object {obj}), segment {s} {_fmt(pts[s])} -> {_fmt(pts[s + 1])}: "
            f"the disc's centre comes within {found} of {self.names[ring]}, at least "
            f"{needed} (the radius) is needed",
        )


def _collision(
    k: int, i: int, pts: np.ndarray, cur: np.ndarray, instance: Instance, radii: np.ndarray
) -> Violation | None:
    """The first segment of object ``i``'s path closer than ``r_i + r_j - tol`` to a disc j."""
    others = np.delete(np.arange(len(cur)), i)
    if len(others) == 0:
        return None
    needs = radii[i] + radii[others]  # (others,)
    limit = needs - pair_tolerances(instance, radii[i], radii[others])
    step = max(1, SEGMENT_CHUNK // len(others))
    for lo in range(0, len(pts) - 1, step):
        hi = min(lo + step, len(pts) - 1)
        dist = point_segment_distances(cur[others], pts[lo:hi], pts[lo + 1 : hi + 1])
        bad = np.flatnonzero(~(dist >= limit).all(axis=1))  # NaN counts as too close
        if len(bad):
            break
    else:
        return None
    j_local = int(np.argmin(np.nan_to_num(dist[bad[0]] - limit, nan=-np.inf)))
    j = int(others[j_local])
    d = float(dist[bad[0], j_local])
    s = lo + int(bad[0])
    needed = float(needs[j_local])
    found, shown_needed = distinct_digits(d, needed)
    what = "2 x radius" if radii[i] == radii[j] else f"radius {i} + radius {j}"
    return Violation(
        "collision",
        k,
        i,
        s,
        d,
        needed,
        f"move {k} (object {i}), segment {s} {_fmt(pts[s])} -> {_fmt(pts[s + 1])} passes "
        f"{found} from object {j} at {_fmt(cur[j])}; at least {shown_needed} ({what}) is needed",
    )


def check_moves(
    instance: Instance,
    moves: Sequence[PlanMove],
    require_goals: bool = True,
    status: str | None = None,
) -> CheckReport:
    """Replay ``moves`` from the instance's starts against the exact geometry.

    Parameters
    ----------
    instance
        The (validated) instance the moves belong to.
    moves
        The transfers, in order.
    require_goals
        Whether every disc must end on its goal (``True`` for a claimed solution).
    status
        The plan's status, if any; only used in the report's summary.

    Returns
    -------
    CheckReport
        ``valid`` with the counts, or the first :class:`Violation`.
    """
    n = instance.n
    radii = np.asarray(instance.radii, dtype=float)
    tols = tolerance_for(instance, radii)  # each disc's own
    goals = np.asarray(instance.goals, dtype=float)
    cur = np.asarray(instance.starts, dtype=float).copy()
    walls = _Walls(instance)
    buffers_used = 0

    def report(v: Violation | None, solved: bool = False) -> CheckReport:
        return CheckReport(
            valid=v is None,
            solved=solved,
            transfers=len(moves),
            buffers_used=buffers_used,
            violation=v,
            status=status,
        )

    for k, move in enumerate(moves):
        i = move.object
        if not 0 <= i < n:
            return report(
                Violation(
                    "object",
                    k,
                    i,
                    None,
                    float(i),
                    float(n - 1),
                    f"move {k} moves object {i}, but the instance has {n} objects (0..{n - 1})",
                )
            )
        pts = move.points()
        gap = float(np.hypot(*(pts[0] - cur[i])))
        tol = float(tols[i])
        if gap > tol:
            return report(
                Violation(
                    "start",
                    k,
                    i,
                    None,
                    gap,
                    0.0,
                    f"move {k} (object {i}) starts at {_fmt(pts[0])}, but the disc is at "
                    f"{_fmt(cur[i])}: {gap:.9g} away (tolerance {tol:.3g})",
                )
            )
        pts[0] = cur[i]  # replay from the disc's exact centre
        v = walls.violation(k, i, pts)
        c = _collision(k, i, pts, cur, instance, radii)
        if c is not None and (v is None or c.segment < v.segment):  # type: ignore[operator]
            v = c
        if v is not None:
            return report(v)
        cur[i] = pts[-1]
        if float(np.hypot(*(cur[i] - goals[i]))) > tol:
            buffers_used += 1

    off = np.hypot(*(cur - goals).T)
    on_goals = bool(np.all(off <= tols))
    if require_goals and not on_goals:
        i = int(np.flatnonzero(off > tols)[0])
        d, tol = float(off[i]), float(tols[i])
        return report(
            Violation(
                "goal",
                None,
                i,
                None,
                d,
                0.0,
                f"after all {len(moves)} moves object {i} is at {_fmt(cur[i])}, "
                f"{d:.9g} from its goal {_fmt(goals[i])} (tolerance {tol:.3g})",
            )
        )
    return report(None, solved=on_goals)


def check_plan(plan: Plan) -> CheckReport:
    """Replay a plan: a ``solved`` plan must end with every disc on its goal.

    Plans with another status are checked for collision-free moves only (see the module
    docstring); their report is never ``solved``.
    """
    solved = plan.status == "solved"
    rep = check_moves(plan.instance, plan.moves, require_goals=solved, status=plan.status)
    if not solved and rep.solved:  # moves reaching the goals do not make a timeout a solution
        return CheckReport(
            valid=rep.valid,
            solved=False,
            transfers=rep.transfers,
            buffers_used=rep.buffers_used,
            violation=rep.violation,
            status=plan.status,
        )
    return rep


def instance_difference(claimed: Instance, original: Instance) -> str | None:
    """The first difference between a plan's copy of its instance and the original, or ``None``.

    Everything that decides validity is compared exactly (workspace, radius, starts, goals)
    and so are the candidate buffers; only the free-form ``metadata`` may differ.  Checking a
    plan against the instance a user posed, rather than the copy the plan carries, is what
    makes an edited copy fail.
    """
    mine, theirs = claimed.to_json_dict(), original.to_json_dict()
    for field in sorted(set(mine) | set(theirs)):
        if field == "metadata":
            continue
        a, b = mine.get(field), theirs.get(field)
        if a == b:
            continue
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                return f"the plan's copy has {len(a)} {field}, the instance {len(b)}"
            k = next(k for k, (x, y) in enumerate(zip(a, b, strict=True)) if x != y)
            return f"{field}[{k}] is {a[k]} in the plan's copy, {b[k]} in the instance"
        return f"{field} is {a} in the plan's copy, {b} in the instance"
    return None
