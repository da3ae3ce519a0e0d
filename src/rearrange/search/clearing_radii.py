"""Discs of different sizes in the ``clearing`` search: its step graphs and its plan's problem.

Why
---
The clearing search (:mod:`rearrange.search.clearing`) builds, at every step, the region
graph of the arrangement at hand: poses ``0..n-1`` are the discs' current centres, ``n..2n-1``
their goals, then the parking spots.  With discs of different sizes a move of disc ``i`` is
decided in the graph of radius ``r_i`` (free space: the workspace eroded by ``r_i``; a disc
``j`` standing at pose ``p`` is the obstacle circle ``r_i + r_j`` around ``p``), as everywhere
else (:mod:`rearrange.radius_graphs`).

What
----
* :func:`step_graphs`: the :class:`~rearrange.radius_graphs.RadiusGraphs` of one step (one
  graph per radius, built when a disc of that radius is asked about).  A current centre and a
  goal count with their own disc's radius (exact: who stands there is known); a spot, which
  no disc holds within the step, with the largest radius (a sound upper bound: it only sizes
  the circles the search's blockage estimate counts, a disc parked there is a current centre
  with its own radius from the next step on).
* :data:`SPOT_RADII`: spots are sampled in the graphs of the largest radius (a spot there
  holds any disc) and of the smallest (more spots, for the small discs); whether the disc
  that parks fits is decided exactly by its own graph (the query fails where the spot lies
  on no face of it or inside another disc's circle).
* :func:`spots_problem`: the problem of the plan, whose extra buffers are the spots used.
  Each spot is made for the one disc parked on it (the search makes a new spot for every
  parking move), so its obstacle radius is that disc's radius, exactly what the search saw:
  path realization and :func:`~rearrange.search.shorten.shorten_moves` then accept every move
  the search made.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from rearrange.problem import Problem
from rearrange.radius_graphs import RadiusGraphs

if TYPE_CHECKING:
    from rearrange.instance import Instance

__all__ = ["SPOT_RADII", "SpotsProblem", "StepProblem", "spots_problem", "step_graphs"]

#: Which disc radii the parking spots are sampled for, in order: the largest, the smallest.
SPOT_RADII = ("largest", "smallest")


class StepProblem(Problem):
    """A problem over given poses with given obstacle radii (one step of the clearing search).

    Poses ``0..n-1`` and ``n..2n-1`` are where disc ``i`` stands now and its goal; the rest
    are spots.  It has no copies of starts and goals (the search makes spots instead).
    """

    def __init__(self, instance: Instance, poses: np.ndarray, pose_radii: np.ndarray) -> None:
        super().__init__(instance)
        self.poses = np.asarray(poses, dtype=float).reshape(-1, 2)
        self.copy_of = {}
        self._step_radii = np.asarray(pose_radii, dtype=float)

    @cached_property
    def pose_radii(self) -> np.ndarray:  # type: ignore[override]
        """The radii given: each disc's own at its centre and goal, the largest at a spot."""
        return self._step_radii


def step_graphs(instance: Instance, centres: np.ndarray, spots: np.ndarray) -> RadiusGraphs:
    """The region graphs of one step: ``centres`` (each disc's now), the goals, ``spots``."""
    radii = np.asarray(instance.radii, dtype=float)
    goals = np.asarray(instance.goals, dtype=float)
    spots = np.asarray(spots, dtype=float).reshape(-1, 2)
    poses = np.vstack([centres, goals, spots])
    rho = np.concatenate([radii, radii, np.full(len(spots), float(radii.max()))])
    return RadiusGraphs(StepProblem(instance, poses, rho))


class SpotsProblem(Problem):
    """:class:`~rearrange.problem.Problem` with spots as extra buffers, each with the radius of
    the disc parked on it (``owners[k]``: the disc of the ``k``-th spot)."""

    def __init__(
        self, instance: Instance, spots: Sequence[tuple[float, float]], owners: Sequence[int]
    ) -> None:
        if len(spots) != len(owners):
            raise ValueError(f"{len(spots)} spots but {len(owners)} owners")
        extra = np.asarray(spots, dtype=float).reshape(-1, 2) if len(spots) else None
        super().__init__(instance, extra)
        self.owners = tuple(int(o) for o in owners)

    @cached_property
    def pose_radii(self) -> np.ndarray:  # type: ignore[override]
        """:attr:`Problem.pose_radii`, a spot counting with the radius of its disc."""
        rho = np.array(Problem.pose_radii.func(self), dtype=float)  # type: ignore[attr-defined]
        first = 2 * self.n + len(self.instance.buffers or [])
        if self.owners:
            rho[first : first + len(self.owners)] = self.disc_radii[list(self.owners)]
        return rho


def spots_problem(
    instance: Instance, spots: Sequence[tuple[float, float]], owners: Sequence[int]
) -> Problem:
    """The plan's problem (see the module docstring); needs discs of different sizes."""
    return SpotsProblem(instance, spots, owners)
