"""Hand-made instances with discs of different sizes (issue 13's "must hold" cases).

Each is a corridor 4 high with alcoves above it, so which disc fits where is easy to read:

* :func:`gap`: disc 0 crosses the corridor past disc 1, which stands against the floor; the
  gap above disc 1 lets a disc of radius at most 1 through.  Disc 1 must move a little
  (goal 0.2 to the right), so for a big disc 0 it first parks in the alcove, the only place
  off the corridor (non-monotone), while a small disc 0 passes it (monotone).
* :func:`big_first`: the small disc leaves the alcove for the corridor's middle, where it
  blocks the big disc: only the order big, then small works.
* :func:`two_alcoves`: the big disc 1 blocks the corridor and must park; of the two
  candidate buffers only the wide alcove's holds it (the narrow one, 2.4 wide, holds discs of
  radius up to 1.2, like disc 0).
"""

from __future__ import annotations

from rearrange.instance import Instance, parse_instance

#: A corridor [0, 20] x [0, 4] with an alcove [8, 12] x [4, 7] above its middle.
ALCOVE = [[0, 0], [20, 0], [20, 4], [12, 4], [12, 7], [8, 7], [8, 4], [0, 4]]
#: A corridor [0, 24] x [0, 4], a narrow alcove [5, 7.4] x [4, 7], a wide one [14, 18] x [4, 7].
TWO_ALCOVES = [
    [0, 0], [24, 0], [24, 4], [18, 4], [18, 7], [14, 7], [14, 4],
    [7.4, 4], [7.4, 7], [5, 7], [5, 4], [0, 4],
]  # fmt: skip
#: Pose index of the narrow and the wide alcove's buffer in :func:`two_alcoves`.
NARROW, WIDE = 4, 5


def mixed_instance(polygon: list, radii: list, starts: list, goals: list, buffers=()) -> Instance:
    return parse_instance(
        {
            "format": "rearrangement-instance/2",
            "workspace": {"polygon": polygon},
            "radii": radii,
            "starts": starts,
            "goals": goals,
            "buffers": list(buffers),
        }
    )


def gap(r_mover: float) -> Instance:
    """Disc 0 (radius ``r_mover``) crosses past disc 1 (radius 1); a buffer in the alcove."""
    return mixed_instance(
        ALCOVE, [r_mover, 1.0], [[2, 2], [10, 1]], [[18, 2], [10.2, 1]], buffers=[[10, 5.5]]
    )


def big_first() -> Instance:
    """Small disc 0 from the alcove to the corridor's middle; big disc 1 along the corridor."""
    return mixed_instance(ALCOVE, [0.6, 1.4], [[10, 6], [2, 2]], [[10, 1.5], [18, 2]])


def two_alcoves(wide: bool = True) -> Instance:
    """Disc 1 (radius 1.4) blocks disc 0 (radius 1); buffers in the narrow (and wide) alcove."""
    buffers = [[6.2, 5.5]] + ([[16, 5.5]] if wide else [])
    return mixed_instance(
        TWO_ALCOVES, [1.0, 1.4], [[2, 2], [11, 1.4]], [[22, 2], [11.3, 1.4]], buffers=buffers
    )
