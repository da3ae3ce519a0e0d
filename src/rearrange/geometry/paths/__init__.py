"""Collision-free polylines for one move: a disc's centre from a start to a goal.

The space a moving disc's centre may use is the instance's free space (the workspace eroded by
``r``) minus the discs of radius ``2r`` around every other disc's centre.  :func:`find_path`
approximates each such disc by a polygon that *contains* it (so any path outside the polygons
is truly clear), triangulates what is left (GEOS constrained Delaunay), searches the triangle
graph (Dijkstra in scipy) and pulls the string tight through the triangle channel (the funnel
algorithm), so the result is short and stays inside the channel, hence valid.

Speed comes from doing little work for the common case and more only when needed, in stages
that each can only *remove* freedom (so a path found at any stage is valid):

1. the straight segment, if an exact test shows it is clear;
2. corridors round the straight segment (or round a ``guide`` polyline derived from the
   region graph's face walk), with only the obstacles near them (see :data:`GUIDED` and
   :data:`STRAIGHT`);
3. the whole free space, first with coarse polygons, then with *refined* ones.

A stage in which an endpoint's piece of free space lies wholly inside the window without the
other endpoint has found a whole component: later stages of its resolution are skipped (and
at the refined resolution the answer "no path" is final), so a disc shut in a small pocket is
answered quickly.  Infeasible queries never triangulate the whole space.

Coarse polygons are 16-gons (overshoot 1.96 %).  Refined ones keep that resolution only where
a circle is farther than ``0.08 * 2r`` from every other circle and wall (there the overshoot
cannot close a passage) and use 64 segments per quarter circle elsewhere (vertex radius
``2r / cos(pi / 256)``, overshoot ``7.6e-5 * 2r``, less than the region graph's inflation of
``1.5e-4``).  Only refined stages may answer "no path".

Start and goal may touch obstacles (discs exactly ``2r`` apart) or walls: every polygon that
could contain the start or goal gets a tangent edge exactly in their direction, so the point
lies outside it (or on its edge), and points are located in the triangulation with a small
tolerance.  An endpoint in a cusp (a disc touching another disc that touches a wall, say),
which every containing polygon shuts, leaves it by a short segment checked exactly.  Every
returned polyline is checked exactly once more before it is returned.

Passages of zero width (the single point two discs exactly ``4r`` apart leave, a chain of
touching discs) are usually lost, as in the region graph, which counts them as closed; where
rounding leaves one open, the path through it is exactly valid (it touches).

An instance far from the origin, tiny or huge is solved in its exactly normalised frame
(:class:`~rearrange.geometry.normalize.Normalization`) and the polyline mapped back.
"""

from rearrange.geometry.paths.finder import find_path

__all__ = ["find_path"]
