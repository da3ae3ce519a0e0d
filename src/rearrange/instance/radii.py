"""Discs of different sizes: per-disc radii, their tolerances and the pairwise overlap test.

Format ``rearrangement-instance/2`` gives ``radii`` (one per disc, in the order of ``starts``)
instead of one ``radius``.  Two discs ``i`` and ``j`` overlap when their centres are closer than
``r_i + r_j``; a disc of radius ``r`` must lie in the workspace eroded by ``r``.  The helpers
here hold that arithmetic in one place for the instance validation, the checker, the generator
and the pictures; :class:`~rearrange.instance.Instance` exposes ``radii`` for every instance.

Tolerances follow the discs: :func:`tolerance_for` gives the tolerance of one disc, and a pair
of discs uses the tolerance of the smaller one (:func:`pair_tolerances`), so a small disc is
never judged with the slack of a big one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from rearrange.instance.values import (
    MIN_RADIUS,
    RELATIVE_TOLERANCE,
    ULP_TOLERANCE,
    InstanceError,
    _positive_number,
    distinct_digits,
)

if TYPE_CHECKING:
    from rearrange.instance.model import Instance


class MixedRadiiError(InstanceError):
    """Discs of different sizes given to code that handles one radius only (one line why)."""


def positive_radii(value: Any, where: str = "radii") -> tuple[float, ...]:
    """``value`` as a tuple of finite positive floats, or ``ValueError`` naming the entry."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple):
        raise ValueError(f"{where} must be a list of numbers (one radius per disc), got {value!r}")
    if not value:
        raise ValueError(f"{where} is empty: give one radius per disc")
    out = []
    for i, v in enumerate(value):
        r = _positive_number(v.item() if isinstance(v, np.number) else v, f"{where}[{i}]")
        if r < MIN_RADIUS:
            raise ValueError(
                f"{where}[{i}] is {r:.6g}: radii below {MIN_RADIUS:g} are not supported"
            )
        out.append(r)
    return tuple(out)


def all_equal(radii: Sequence[float]) -> bool:
    """Whether every radius is exactly the same number (then the instance is uniform)."""
    return len(set(radii)) <= 1


def resolve(
    radius: float | None,
    radii: tuple[float, ...] | None,
    n_discs: int,
    *,
    both_given: bool,
    one_radius_format: bool,
) -> tuple[float | None, tuple[float, ...]]:
    """``(radius, radii)`` of an instance from its fields: ``radius`` is ``None`` if they differ.

    Exactly one of ``radius`` and ``radii`` must be given (``both_given``: the file had both);
    ``radii`` needs format ``/2`` (``one_radius_format``: the file said ``/1``) and one entry
    per disc.  Raises ``ValueError`` with the instance's one-line message.  Applying it to its
    own output gives the same output (a validated instance may be validated again).
    """
    if radius is None and radii is None:
        raise ValueError(
            "missing field 'radius' (or 'radii', one radius per disc, in format "
            "'rearrangement-instance/2')"
        )
    if both_given:
        raise ValueError("give either radius (every disc) or radii (one per disc), not both")
    if radii is None:
        return radius, (float(radius),) * n_discs  # type: ignore[arg-type]
    if radius is None and one_radius_format:
        raise ValueError(
            "radii (one radius per disc) needs format 'rearrangement-instance/2'; "
            "format 'rearrangement-instance/1' has one radius"
        )
    if len(radii) != n_discs:
        raise ValueError(
            f"radii has {len(radii)} radii but starts has {n_discs} discs; "
            "disc i has radius radii[i]"
        )
    return (radii[0] if all_equal(radii) else None), tuple(radii)


def tolerance_for(instance: Instance, radius: float | np.ndarray) -> np.ndarray:
    """The geometric tolerance for a disc of ``radius`` (an array: one per radius).

    ``RELATIVE_TOLERANCE`` times the radius, but at least ``ULP_TOLERANCE`` units in the last
    place of the workspace's largest coordinate (as :attr:`Instance.tolerance`).  Every disc
    (and every pair, at its smaller radius) is measured with the tolerance of its own size; a
    uniform instance gets exactly ``instance.tolerance``.
    """
    floor = ULP_TOLERANCE * math.ulp(instance.magnitude)
    return np.maximum(RELATIVE_TOLERANCE * np.asarray(radius, dtype=float), floor)


def pair_tolerances(instance: Instance, r_i: float, r_j: np.ndarray) -> np.ndarray:
    """Tolerance of the pairs (disc of radius ``r_i``, disc of radius ``r_j[k]``): the smaller."""
    return tolerance_for(instance, np.minimum(r_i, np.asarray(r_j, dtype=float)))


@dataclass(frozen=True)
class Overlap:
    """Two discs closer than the sum of their radii: indices, centre distance, distance needed."""

    i: int
    j: int
    distance: float
    needed: float

    def message(self, name: str) -> str:
        """One line naming both discs of ``name`` (``starts``, ``goals``) and the distances."""
        found, needed = distinct_digits(self.distance, self.needed)
        return (
            f"{name}[{self.i}] and {name}[{self.j}] overlap: their centres are {found} apart, "
            f"at least {needed} (radii[{self.i}] + radii[{self.j}]) is needed"
        )


def first_overlap(
    instance: Instance, points: np.ndarray, radii: Sequence[float] | np.ndarray
) -> Overlap | None:
    """The first pair ``i < j`` (lexicographic) of discs closer than ``r_i + r_j - tol``.

    ``tol`` is the pair's tolerance (that of the smaller disc).  Candidates come from a k-d
    tree query at ``2 max(r)``, so the test is near-linear; touching discs do not overlap.
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    r = np.asarray(radii, dtype=float)
    if len(pts) < 2:
        return None
    pairs = cKDTree(pts).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    if len(pairs) == 0:
        return None
    a, b = pairs[:, 0], pairs[:, 1]
    d = np.linalg.norm(pts[a] - pts[b], axis=1)
    needed = r[a] + r[b]
    tol = tolerance_for(instance, np.minimum(r[a], r[b]))
    bad = np.flatnonzero(d < needed - tol)
    if len(bad) == 0:
        return None
    k = bad[np.lexsort((b[bad], a[bad]))[0]]
    return Overlap(int(a[k]), int(b[k]), float(d[k]), float(needed[k]))


def radius_spread(instance: Instance) -> tuple[float, float]:
    """The smallest and largest disc radius (equal for a uniform instance)."""
    return min(instance.radii), max(instance.radii)
