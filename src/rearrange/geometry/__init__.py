"""Geometry: the region graph (faces, labels, adjacency) and real paths for moves.

* :mod:`rearrange.geometry.region_graph`: the free space cut by the 2r-circles around every
  pose, built in stages, and the reachability queries on its faces;
* :mod:`rearrange.geometry.paths`: a collision-free polyline for one move (staged finder,
  containing polygons of the obstacle discs, triangulated mesh with Dijkstra and funnel).
"""

from rearrange.geometry.paths import find_path
from rearrange.geometry.region_graph import INFLATION, Query, RegionGraph

__all__ = ["INFLATION", "Query", "RegionGraph", "find_path"]
