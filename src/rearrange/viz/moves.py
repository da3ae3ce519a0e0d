"""Plan moves as geometry: polylines, lengths, buffer-or-goal, arrangements between moves."""

from __future__ import annotations

import math

import numpy as np

from rearrange.instance import Instance
from rearrange.viz.source import MoveLike, PlanLike


def path_points(move: MoveLike) -> np.ndarray:
    """The move's polyline as an ``(m, 2)`` array."""
    return np.asarray([tuple(p) for p in move.path], dtype=float).reshape(-1, 2)


def path_length(points: np.ndarray) -> float:
    """Euclidean length of a polyline."""
    if len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def point_along(points: np.ndarray, fraction: float) -> tuple[float, float]:
    """The point at ``fraction`` (0..1) of the polyline's arc length (constant speed)."""
    if len(points) == 1:
        return float(points[0, 0]), float(points[0, 1])
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = float(seg.sum())
    if total <= 0.0:
        return float(points[-1, 0]), float(points[-1, 1])
    target = min(max(fraction, 0.0), 1.0) * total
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    k = int(np.searchsorted(cum, target, side="right") - 1)
    k = min(max(k, 0), len(seg) - 1)
    t = 0.0 if seg[k] == 0 else (target - cum[k]) / seg[k]
    p = points[k] + t * (points[k + 1] - points[k])
    return float(p[0]), float(p[1])


def sub_path(points: np.ndarray, start: float, stop: float) -> np.ndarray:
    """The piece of the polyline between arc lengths ``start`` and ``stop`` (``0 <= start <=
    stop <= length``), with the polyline's own corners in between."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = float(seg.sum())
    if total <= 0:
        return points
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    first = np.asarray(point_along(points, start / total))
    last = np.asarray(point_along(points, stop / total))
    inner = points[(cum > start) & (cum < stop)]
    return np.vstack([first, inner, last])


def trim(points: np.ndarray, at_start: float, at_end: float) -> np.ndarray:
    """The polyline without ``at_start`` of arc length at its start and ``at_end`` at its end.

    On a short path the cuts shrink so that at least a third of it is left.
    """
    total = path_length(points)
    cut = max(at_start, 0.0) + max(at_end, 0.0)
    if total <= 0 or cut <= 0:
        return points
    scale = min(1.0, (2.0 / 3.0) * total / cut)
    return sub_path(points, max(at_start, 0.0) * scale, total - max(at_end, 0.0) * scale)


def ends_on_goal(instance: Instance, move: MoveLike) -> bool:
    """True when the move leaves its object on the object's goal (within the tolerance)."""
    end = path_points(move)[-1]
    gx, gy = instance.goals[move.object]
    return math.hypot(end[0] - gx, end[1] - gy) <= max(instance.tolerance, 1e-12)


def buffer_flags(plan: PlanLike) -> list[bool]:
    """For each move: does it park its object somewhere other than its goal (a buffer)?"""
    return [not ends_on_goal(plan.instance, m) for m in plan.moves]


def buffer_ends(plan: PlanLike) -> np.ndarray:
    """The distinct end centres of buffer moves, ``(k, 2)``."""
    ends = [
        tuple(path_points(m)[-1]) for m, b in zip(plan.moves, buffer_flags(plan), strict=True) if b
    ]
    unique = list(dict.fromkeys(ends))
    return np.asarray(unique, dtype=float).reshape(-1, 2)


def arrangements(plan: PlanLike) -> list[np.ndarray]:
    """Disc centres before each move and after the last: ``len(moves) + 1`` arrays ``(n, 2)``."""
    cur = np.asarray(plan.instance.starts, dtype=float).reshape(-1, 2).copy()
    out = [cur.copy()]
    for m in plan.moves:
        cur[m.object] = path_points(m)[-1]
        out.append(cur.copy())
    return out
