"""The region graph: faces of the free space cut by the obstacle circles around every pose.

A disc of radius ``r`` moves; every pose ``p`` (start, goal, buffer) owns the disc ``D(p)``
of radius ``r + r_p``, where ``r_p`` is the radius of the disc standing at ``p`` (``2r`` when
every disc is the same): the moving disc's centre inside it collides with that disc.  The
circles bounding these discs cut the free space ``C`` (the workspace eroded by ``r``) into
faces; each face has a *label*, the set of poses whose disc covers it, and two faces are
adjacent when they share a boundary arc of positive length (then their labels differ by
exactly one circle).  A disc can slide from
pose ``a`` to pose ``b`` while the poses in ``S`` are occupied iff a walk joins the faces of
``a`` and ``b`` through faces whose labels avoid ``S``.

The subdivision of the free space is computed exactly with circular arcs (no polygonal
approximation of the circles), in floating point with explicit handling of the degenerate cases:

* circles are inflated by the factor ``1 + INFLATION``: every walk the graph allows keeps a
  margin of ``(r + r_p) * INFLATION`` from every disc (sound), and a gap between the discs
  of ``p`` and ``q`` is closed only if it is narrower than ``(2r + r_p + r_q) * INFLATION``
  (= 6e-4 r when uniform, tight);
* near-tangent circle/circle and circle/wall pairs are resolved towards *overlap* (a forced
  tiny lens), which can only close passages, never open one; so is a circle nested less
  than ``NEST_SLACK`` times its radius inside a larger one (internal near-tangency: the
  forced lens closes the hair-thin crescent between them, far narrower than the gaps
  ``INFLATION`` closes, and keeps point location away from it);
* poses closer than ``MERGE * R`` share one circle (the first one's), if their radii are
  that close too (centre distance plus radius difference; the shared circle takes the
  largest radius): the shared circle, inflated, still contains every merged pose's true
  disc, so this stays sound, and it avoids near-coincident circles, whose hair-thin
  crescents broke the labels between about ``1e-8 R`` and ``1e-6 R``; circles of clearly
  different radii never merge (concentric ones nest); vertices closer than ``1e-9 R`` are
  merged.  ``R`` is the smallest circle radius; what concerns one circle or one pair is
  relative to its own radii.

The construction is vectorised with numpy: intersections, arcs, the angular order of the
half-edges at every vertex and the face cycles (orbits of the ``next`` permutation).  Faces
of different connected components of the subdivision are nested by ray shooting, and labels
are propagated across arcs from exactly computed seeds.

When every ``r_p`` equals ``r`` the construction is today's uniform one, bit for bit (the
same faces, labels and plans); different radii run the same stages with per-circle radius
arrays (circle/circle points on the radical line).

The construction works in an exactly normalised frame (corner at the origin when far from
it, the moving radius ``r`` divided by the nearest power of two — every circle is at least
``r`` wide, so the tolerances stay resolvable — see
:func:`~rearrange.geometry.normalize.exact_frame`), so its tolerances mean the same far from
the origin and at any scale; face shapes are mapped back.

The build runs in stages, each a function from typed records (:mod:`.records`) to a new
one: circles and walls (:mod:`.circles`) -> vertices and edges (:mod:`.vertices`) ->
half-edges and faces (:mod:`.faces`, components nested by :mod:`.nesting`) -> pose faces
(:mod:`.location`) -> labels and adjacency (:mod:`.labels`); :mod:`.build` runs them and
:mod:`.graph` holds the graph and its queries.

Public API
----------
``RegionGraph.build(free_space, poses, radius, deadline=None, *, pose_radii=None)``
  ``radius`` = r of the moving disc, ``free_space`` = the workspace eroded by r,
  ``pose_radii[p]`` = radius of the disc standing at pose ``p`` (``None``: all r)
``g.radius, g.pose_radii`` (a tuple, one per pose: tells graphs apart)
``g.n_poses, g.n_faces, g.n_adjacencies, g.build_seconds``
``g.labels[f]``      int bit mask of the poses whose obstacle disc covers face ``f``
``g.touch[p]``       poses whose disc the moving disc at ``p`` merely touches
``g.neighbors[f]``   tuple of faces sharing a boundary arc of positive length with ``f``
``g.pose_face[p]``   the face holding pose ``p``'s centre (-1 if the centre is on no face)
``g.query(src_pose, dst_pose, occupied) -> Query``
``g.find_walk(src_pose, dst_pose, occupied) -> tuple[int, ...] | None``
``g.reachable_poses(src_pose, occupied) -> int``  (mask of poses whose centre face is reachable)
``g.face_point(f) -> (x, y)`` and ``g.face_polygon(f) -> shapely Polygon`` (for drawing/tests)
"""

from rearrange.geometry.region_graph.constants import INFLATION, MERGE
from rearrange.geometry.region_graph.graph import Query, RegionGraph

__all__ = ["INFLATION", "MERGE", "Query", "RegionGraph"]
