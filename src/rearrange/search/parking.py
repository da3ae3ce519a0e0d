"""What the planners that park discs anywhere in free space share (``clearing``, ``dense``).

Both search on *concrete* arrangements: every disc has a centre, which is its start, its goal
or a *spot* (a parking place chosen during the search in a free face of the region graph of
the arrangement at hand).  A :data:`Place` names where a disc stands, a :class:`Step` is one
transfer between places, :func:`deep_point` picks a well-cleared point of a free face, and
:func:`steps_problem` / :func:`steps_to_moves` turn the steps into the pose-index moves of a
:class:`~rearrange.problem.Problem` whose extra buffers are the spots used, so that path
realization and the exact checker see them like any candidate buffer.

References
----------
* V. Mourão Garcia de Mello et al. (polylabel): the pole of inaccessibility, the point of a
  polygon farthest from its boundary (``shapely.ops.polylabel``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.ops import polylabel

from rearrange.problem import Move, Problem

if TYPE_CHECKING:
    from rearrange.instance import Instance

__all__ = ["Place", "Step", "deep_point", "reverse_steps", "steps_problem", "steps_to_moves"]

#: A disc's place: ``("s", i)`` start of disc i, ``("g", i)`` goal of disc i, ``("b", k)`` the
#: k-th parking spot (in the order the spots were made).
Place = tuple[str, int]


@dataclass(frozen=True)
class Step:
    """One transfer of a search: disc ``obj`` goes from place ``src`` to place ``dst``."""

    obj: int
    src: Place
    dst: Place


def deep_point(poly: shapely.Polygon, r: float) -> tuple[float, float] | None:
    """A point far inside ``poly`` (its pole of inaccessibility), or one on its surface."""
    try:
        p = polylabel(poly, tolerance=max(r * 0.02, 1e-6))
    except Exception:  # polylabel refuses some degenerate shapes
        p = poly.point_on_surface()
    if p.is_empty or not poly.contains(p):
        p = poly.point_on_surface()
    return None if p.is_empty else (float(p.x), float(p.y))


def steps_problem(instance: Instance, spots: list[tuple[float, float]]) -> Problem:
    """The problem whose extra buffers are the parking spots, in the order they were made."""
    extra = np.asarray(spots, dtype=float).reshape(-1, 2) if spots else None
    return Problem(instance, extra)


def steps_to_moves(instance: Instance, steps: list[Step]) -> list[Move]:
    """Pose-index moves on :func:`steps_problem`'s problem."""
    n = instance.n
    first_spot = 2 * n + len(instance.buffers or [])

    def pose(place: Place) -> int:
        kind, i = place
        return i if kind == "s" else n + i if kind == "g" else first_spot + i

    return [Move(s.obj, pose(s.src), pose(s.dst)) for s in steps]


def reverse_steps(steps: list[Step]) -> list[Step]:
    """The steps of a plan of the *swapped* instance (starts and goals exchanged), reversed
    into a plan of the original: moves are reversible, so playing them backwards from the
    swapped goals (the original starts) reaches the swapped starts (the original goals)."""
    swap = {"s": "g", "g": "s", "b": "b"}

    def back(p: Place) -> Place:
        return (swap[p[0]], p[1])

    return [Step(s.obj, back(s.dst), back(s.src)) for s in reversed(steps)]


@dataclass
class ParkedPlan:
    """What a parking search returns: moves on :attr:`problem` (``None``: no plan found)."""

    moves: list[Move] | None
    problem: Problem | None
    stats: dict
    message: str = ""
