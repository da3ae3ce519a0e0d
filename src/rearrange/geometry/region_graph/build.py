"""The construction, stage by stage: each stage a function from records to a new record.

circles and walls (:mod:`.circles`) -> vertices and edges (:mod:`.vertices`) -> half-edges
and faces (:mod:`.faces`, nesting by :mod:`.nesting`) -> pose faces (:mod:`.location`) ->
labels and adjacency (:mod:`.labels`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from rearrange.deadline import Deadline
from rearrange.geometry.region_graph.circles import (
    make_frame,
    merge_circles,
    touching_poses,
    wall_segments,
)
from rearrange.geometry.region_graph.constants import ROTATION
from rearrange.geometry.region_graph.faces import link_half_edges, trace_faces
from rearrange.geometry.region_graph.labels import labels_and_adjacency
from rearrange.geometry.region_graph.location import FaceLocator
from rearrange.geometry.region_graph.records import Subdivision
from rearrange.geometry.region_graph.vertices import find_vertices, split_edges


@dataclass(frozen=True)
class Built:
    """What the construction hands to :class:`RegionGraph`."""

    labels: list[int]
    neighbors: list[tuple[int, ...]]
    pose_face: list[int]
    touch: list[int]
    subdivision: Subdivision | None  # drawing frame (rotated back); None if nothing built
    locator: FaceLocator | None


def build_subdivision(
    free: Polygon,
    poses: np.ndarray,
    r: float,
    deadline: Deadline,
    pose_radii: np.ndarray | None = None,
) -> Built:
    """Run every stage on ``poses`` (``(P, 2)``) in ``free``; see the package docstring.

    ``pose_radii`` (``None``: all ``r``) are the radii of the discs standing at the poses.
    """
    frame = make_frame(free, poses, r, deadline, pose_radii)
    n_poses = len(frame.poses)
    touch = touching_poses(frame)
    if frame.free.is_empty or frame.free.area <= 0 or n_poses == 0:
        return Built([], [], [-1] * n_poses, touch, None, None)
    circles = merge_circles(frame)
    walls = wall_segments(frame)
    deadline.check()
    verts = find_vertices(frame, circles, walls)
    deadline.check()
    edges = split_edges(frame, circles, walls, verts)
    deadline.check()
    half = link_half_edges(edges)
    deadline.check()
    faces = trace_faces(frame, circles, edges, half)
    deadline.check()
    locator = FaceLocator(frame, circles, edges, half, faces)
    pose_face = locator.locate_poses()
    own_frame = Subdivision.of(circles, edges, half, faces, frame.R, rotation=0.0)
    labels, neighbors = labels_and_adjacency(frame, circles, own_frame, faces.n_faces, pose_face)
    drawn = Subdivision.of(
        circles, edges, half, faces, frame.R, ROTATION, frame.origin, frame.scale
    )
    return Built(labels, neighbors, pose_face, touch, drawn, locator)
