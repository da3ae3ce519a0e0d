"""The typed intermediate records the construction stages pass to each other.

Each stage of :func:`~rearrange.geometry.region_graph.build.build_subdivision` reads some of
these records and returns a new one; nothing is shared through mutable state.  All
coordinates are in the construction frame (rotated by ``ROTATION``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon

from rearrange.deadline import Deadline
from rearrange.geometry.region_graph.constants import ROTATION


@dataclass(frozen=True)
class Frame:
    """The input in the construction frame: free space, pose centres, radii, deadline.

    Pose ``p``'s circle has radius ``radii[p] = contact[p] (1 + INFLATION)``, where
    ``contact[p] = r + r_p`` is the distance at which the moving disc (radius ``r``) touches
    the disc of radius ``r_p`` standing at ``p``.  ``R`` is the smallest circle radius, the
    scale of every tolerance that is not about one circle (snapping, ray shooting).  With
    every ``r_p == r`` (``uniform``) all of this is today's ``2r(1 + INFLATION)``.
    """

    free: Polygon
    poses: np.ndarray  # (P, 2)
    r: float  # radius of the moving disc
    R: float  # smallest circle radius (2r(1 + INFLATION) when uniform)
    deadline: Deadline
    radii: np.ndarray  # (P,) circle radius of every pose, inflated
    contact: np.ndarray  # (P,) r + r_p: the true obstacle radius of every pose
    uniform: bool  # every pose radius equals r: the construction is today's, bit for bit
    #: the exact map from the caller's frame: x_frame = rotate((x - origin) / scale)
    origin: tuple[float, float] = (0.0, 0.0)
    scale: float = 1.0


@dataclass(frozen=True)
class Circles:
    """One circle per group of (nearly) coincident poses."""

    centers: np.ndarray  # (C, 2)
    radii: np.ndarray  # (C,) the largest circle radius of its poses
    circle_of_pose: np.ndarray  # (P,) circle index of every pose
    circle_mask: list[int]  # per circle, the bit mask of its poses
    #: the radius every circle has when uniform (``None`` otherwise): a scalar is cheaper
    #: than gathering ``radii`` per candidate, and the same numbers
    common: float | None = None

    def radius_of(self, which: np.ndarray) -> np.ndarray | float:
        """The radii of the circles ``which`` (the common scalar when uniform)."""
        return self.common if self.common is not None else self.radii[which]


@dataclass(frozen=True)
class Walls:
    """The free space's boundary segments, free space on their left."""

    seg_a: np.ndarray  # (S, 2) start of segment s (= ring vertex s)
    seg_b: np.ndarray  # (S, 2) end of segment s
    seg_next_vertex: np.ndarray  # (S,) ring vertex at which segment s ends


@dataclass(frozen=True)
class Vertices:
    """Snapped vertices: ring corners, circle/circle and circle/wall intersections."""

    vx: np.ndarray
    vy: np.ndarray
    ring_vid: np.ndarray  # vertex of every ring corner
    cc_vid: np.ndarray  # vertex of every circle/circle point
    cc_circ: np.ndarray  # (m, 2) the two circles of every circle/circle point
    cs_vid: np.ndarray  # vertex of every circle/wall point
    cs_circle: np.ndarray  # its circle
    cs_seg: np.ndarray  # its wall segment
    cs_t: np.ndarray  # its parameter along the segment, in [0, 1]


@dataclass(frozen=True)
class Edges:
    """Arcs (between consecutive vertices of a circle, inside the free space) and wall pieces.

    ``vx, vy`` extend the snapped vertices by one artificial vertex per circle that meets
    nothing.
    """

    vx: np.ndarray
    vy: np.ndarray
    e_u: np.ndarray
    e_v: np.ndarray
    e_circle: np.ndarray  # -1 for wall pieces
    e_t0: np.ndarray  # arc angles, counter-clockwise from t0 to t1 (0 for walls)
    e_t1: np.ndarray


@dataclass(frozen=True)
class HalfEdges:
    """Half-edges ``2e`` (u -> v) and ``2e + 1`` (v -> u) in angular order at every vertex."""

    org: np.ndarray  # origin vertex of every half-edge
    ang: np.ndarray  # its direction at the origin
    next: np.ndarray  # the next half-edge of the face on its left
    sorted: np.ndarray  # half-edges sorted by (origin, angle, curvature)
    vertex_first: np.ndarray  # per vertex, its first position in ``sorted`` (-1: none)
    vertex_count: np.ndarray  # per vertex, how many half-edges leave it


@dataclass(frozen=True)
class Faces:
    """Faces of the free space: cycles of ``next``, nested, outside faces dropped."""

    he_cycle: np.ndarray  # cycle of every half-edge
    he_final: np.ndarray  # final face of every half-edge (-1 outside the free space)
    n_faces: int
    cycles: list[list[int]]  # per face, the first half-edge of each of its cycles
    #: (V, E, F, K) for Euler's formula V - E + F = 1 + K
    euler: tuple[int, int, int, int]


@dataclass
class Subdivision:
    """The raw planar structure (half-edges, cycles) kept for drawing and diagnostics."""

    vx: np.ndarray
    vy: np.ndarray
    centers: np.ndarray
    R: float  # the smallest circle radius (the scale of the tolerances)
    radii: np.ndarray  # (C,) radius of every circle
    e_u: np.ndarray
    e_v: np.ndarray
    e_circle: np.ndarray  # -1 for wall segments
    e_t0: np.ndarray
    e_t1: np.ndarray
    he_face: np.ndarray  # final face id per half-edge (-1 outside the free space)
    he_next: np.ndarray
    face_cycles: list[list[int]] = field(default_factory=list)  # first half-edge per cycle
    rotation: float = ROTATION  # the arrays live in a frame rotated by this angle
    #: counts for Euler's formula V - E + F = 1 + K (F counts the unbounded face and the
    #: faces outside the free space; K is the number of connected components)
    euler: tuple[int, int, int, int] = (0, 0, 0, 0)
    #: drawn points are rotated back, then mapped by ``x * scale + origin``
    origin: tuple[float, float] = (0.0, 0.0)
    scale: float = 1.0

    @classmethod
    def of(
        cls,
        circles: Circles,
        edges: Edges,
        half: HalfEdges,
        faces: Faces,
        R: float,
        rotation: float,
        origin: tuple[float, float] = (0.0, 0.0),
        scale: float = 1.0,
    ) -> Subdivision:
        """The structure of the records; drawn, it is rotated back by ``rotation`` and
        mapped by ``x * scale + origin`` (the identity for the construction's own frame)."""
        return cls(
            edges.vx,
            edges.vy,
            circles.centers,
            R,
            circles.radii,
            edges.e_u,
            edges.e_v,
            edges.e_circle,
            edges.e_t0,
            edges.e_t1,
            faces.he_final,
            half.next,
            faces.cycles,
            rotation=rotation,
            euler=faces.euler,
            origin=origin,
            scale=scale,
        )
