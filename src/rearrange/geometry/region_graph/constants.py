"""Tolerances of the region-graph construction (see the package docstring for their roles).

Lengths are relative to a circle's radius: the circle's own for what concerns one circle or
one pair, the smallest circle's (``Frame.R``) for snapping and ray shooting.
"""

from __future__ import annotations

import math

#: Relative inflation of the 2r-circles: the margin that makes the graph sound.
INFLATION = 1.5e-4
#: Vertices closer than this (times the circle radius) are one vertex.
SNAP = 1e-9
#: poses closer than ``MERGE * R`` share one circle (well below ``INFLATION``, so sound)
MERGE = 1e-5
#: Near-tangent pairs get a lens of at least this half-width (times the circle radius).
MIN_HALF_CHORD = 1e-6
#: Pairs this close to tangency (relative) are treated as overlapping.
TANGENT_SLACK = 1e-9
#: A circle nested inside a larger one less than this (times the smaller radius) from it
#: is treated as crossing it (internal near-tangency resolved towards overlap, like
#: ``TANGENT_SLACK`` outside; above the ray-shooting tolerance ``10 * SNAP``).
NEST_SLACK = 1e-7
TWO_PI = 2.0 * math.pi
#: The construction works in a frame rotated by this generic angle, so that the horizontal
#: rays used for point location never run along the walls or through the symmetric
#: vertices of hand-made instances (axis-aligned rooms, discs in rows).
ROTATION = 0.5772156649015329
