"""Passages exactly one disc wide: where the free space's polygon loses part of the truth.

The free space of a disc is a closed set: a passage exactly ``2r`` wide is a segment of it,
along which the disc slides touching both walls.  A polygon cannot hold a piece of zero
area, so :meth:`~rearrange.instance.Instance.free_space_for` drops it, and a search over the
region graph then sees two rooms where there is one.  Its ``infeasible`` would be no proof.
:func:`tight_passage` finds such passages by eroding by a hair less than the radius: if the
free space then falls into fewer pieces, a passage of width between ``2r (1 - SLACK)`` and
``2r`` joins them.  (Rectangles less than ``4r`` deep are decided before any search by
:mod:`rearrange.search.corridor`.)
"""

from __future__ import annotations

import shapely

from rearrange.erosion import erode_polygon
from rearrange.instance import Instance

#: Relative shrink of the radius that opens a passage exactly one disc wide.
SLACK = 1e-9


def _pieces(region: shapely.Geometry) -> int:
    if region.is_empty:
        return 0
    return sum(1 for g in getattr(region, "geoms", [region]) if g.area > 0)


def tight_passage(instance: Instance) -> float | None:
    """A disc radius for which the workspace has a passage exactly that disc wide, or None."""
    poses = instance.poses()
    for r in sorted(set(instance.radii)):
        exact = erode_polygon(instance.workspace_polygon, r, poses)
        loose = erode_polygon(instance.workspace_polygon, r * (1 - SLACK), poses)
        if _pieces(loose) < _pieces(exact) or (exact.is_empty and not loose.is_empty):
            return float(r)
    return None
