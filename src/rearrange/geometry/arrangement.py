"""The region graph: faces of the free space cut by the 2r-circles around every pose.

(Implementation in progress; this module fixes the public API the planners use.)

Public API
----------
``RegionGraph.build(free_space, poses, radius, deadline=None) -> RegionGraph``
``g.n_poses, g.n_faces, g.n_adjacencies, g.build_seconds``
``g.labels[f]``      int bit mask of the poses whose 2r-disc covers face ``f``
``g.neighbors[f]``   tuple of faces sharing a boundary arc of positive length with ``f``
``g.pose_face[p]``   the face holding pose ``p``'s centre (-1 if the centre is on no face)
``g.query(src_pose, dst_pose, occupied) -> Query``
``g.find_walk(src_pose, dst_pose, occupied) -> tuple[int, ...] | None``
``g.reachable_poses(src_pose, occupied) -> int``  (mask of poses whose centre face is reachable)
``g.face_point(f) -> (x, y)`` and ``g.face_polygon(f) -> shapely Polygon`` (for drawing/tests)
"""
