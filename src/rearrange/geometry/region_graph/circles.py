"""First stage: the input in the construction frame, the circles and the walls."""

from __future__ import annotations

import math

import numpy as np
import shapely
import shapely.affinity
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from rearrange.deadline import Deadline
from rearrange.geometry.normalize import exact_frame, power_of_two_near
from rearrange.geometry.region_graph.constants import INFLATION, MERGE, ROTATION
from rearrange.geometry.region_graph.records import Circles, Frame, Walls


def make_frame(
    free: Polygon,
    poses: np.ndarray,
    r: float,
    deadline: Deadline,
    pose_radii: np.ndarray | None = None,
) -> Frame:
    """Map free space and poses exactly to the normalised frame (corner at the origin when
    far from it, the moving radius ``r`` near 1:
    :func:`~rearrange.geometry.normalize.exact_frame`), then rotate them by ``ROTATION``
    (generic rays, see ``constants``).

    ``pose_radii`` (``None``: every pose ``r``) are the radii of the discs standing at the
    poses; pose ``p``'s circle has radius ``(r + r_p)(1 + INFLATION)``.  The scale comes from
    ``r``: every circle is at least ``r`` wide, so the tolerances, relative to the smallest
    circle, stay within doubles' reach.
    """
    if free.is_empty:
        origin, scale = (0.0, 0.0), power_of_two_near(r)
    else:
        x0, y0, _, _ = free.bounds
        coords = np.vstack([shapely.get_coordinates(free), poses])
        origin, scale = exact_frame(coords, (x0, y0), r)
    shift = np.asarray(origin)
    uniform = pose_radii is None or bool(np.all(pose_radii == r))
    if origin != (0.0, 0.0) or scale != 1.0:
        free = shapely.transform(free, lambda xy: (xy - shift) / scale)
        poses = (poses - shift) / scale
        r = r / scale
        if not uniform:
            pose_radii = pose_radii / scale  # type: ignore[operator]
    n = len(poses)
    if uniform:  # today's circles, bit for bit
        R = 2.0 * r * (1.0 + INFLATION)
        radii, contact = np.full(n, R), np.full(n, 2.0 * r)
    else:
        contact = r + np.asarray(pose_radii, dtype=float)
        radii = contact * (1.0 + INFLATION)
        R = float(radii.min()) if n else 2.0 * r * (1.0 + INFLATION)
    ca, sa = math.cos(ROTATION), math.sin(ROTATION)
    return Frame(
        free=shapely.affinity.rotate(free, ROTATION, origin=(0, 0), use_radians=True),
        poses=poses @ np.array([[ca, sa], [-sa, ca]]),
        r=r,
        R=R,
        deadline=deadline,
        radii=radii,
        contact=contact,
        uniform=uniform,
        origin=origin,
        scale=scale,
    )


def merge_circles(frame: Frame) -> Circles:
    """Group poses closer than ``MERGE * R`` into one circle (see the package docstring).

    With discs of different sizes, two poses merge only when their circles are that close
    everywhere (centre distance plus radius difference at most ``MERGE * R``); the shared
    circle, at the first pose, takes the group's largest radius, so it still holds every
    merged pose's obstacle disc (sound).  Circles of clearly different radii never merge.
    """
    tol = MERGE * frame.R
    tree = cKDTree(frame.poses)
    pairs = tree.query_pairs(tol, output_type="ndarray")
    if len(pairs) and not frame.uniform:
        gap = np.hypot(*(frame.poses[pairs[:, 0]] - frame.poses[pairs[:, 1]]).T)
        gap += np.abs(frame.radii[pairs[:, 0]] - frame.radii[pairs[:, 1]])
        pairs = pairs[gap <= tol]
    n = len(frame.poses)
    if len(pairs):
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, group = connected_components(g, directed=False)
    else:
        group = np.arange(n)
    uniq, first, inverse = np.unique(group, return_index=True, return_inverse=True)
    masks = [0] * len(uniq)
    for p, c in enumerate(inverse.tolist()):
        masks[c] |= 1 << p
    radii = np.full(len(uniq), -np.inf)
    np.maximum.at(radii, inverse, frame.radii)
    return Circles(
        centers=frame.poses[first],
        radii=radii,
        circle_of_pose=inverse,
        circle_mask=masks,
        common=frame.R if frame.uniform else None,
    )


def wall_segments(frame: Frame) -> Walls:
    """The boundary segments of the free space, oriented with the free space on the left."""
    geom = shapely.orient_polygons(frame.free)
    polys = list(geom.geoms) if hasattr(geom, "geoms") else [geom]
    a_list, b_list = [], []
    for poly in polys:
        if poly.is_empty:
            continue
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords, dtype=float)[:-1]
            keep = np.ones(len(xy), bool)
            keep[1:] = np.any(np.abs(np.diff(xy, axis=0)) > 0, axis=1)
            xy = xy[keep]
            if len(xy) < 3:
                continue
            a_list.append(xy)
            b_list.append(np.roll(xy, -1, axis=0))
    # ring vertex ids: segment s starts at ring vertex s and ends at ring vertex next(s)
    ends = []
    start = 0
    for xy in a_list:
        k = len(xy)
        ends.append((np.arange(k) + 1) % k + start)
        start += k
    return Walls(
        seg_a=np.vstack(a_list) if a_list else np.empty((0, 2)),
        seg_b=np.vstack(b_list) if b_list else np.empty((0, 2)),
        seg_next_vertex=np.concatenate(ends) if ends else np.empty(0, int),
    )


def touching_poses(frame: Frame) -> list[int]:
    """Per pose ``p``, the poses ``q`` whose obstacle disc the moving disc standing at ``p``
    merely touches: ``|pq|`` between ``(r + r_q)(1 - 1e-7)`` and the inflated circle radius
    (``2r`` to ``2r(1+eps)`` when uniform; symmetric then, not in general)."""
    poses = frame.poses
    n = len(poses)
    out = [0] * n
    if n < 2:
        return out
    reach = frame.R if frame.uniform else float(frame.radii.max())
    pairs = cKDTree(poses).query_pairs(reach * (1 + 1e-9), output_type="ndarray")
    if len(pairs) == 0:
        return out
    d = np.hypot(*(poses[pairs[:, 0]] - poses[pairs[:, 1]]).T)
    if frame.uniform:
        band = d >= 2 * frame.r * (1 - 1e-7)
        for i, j in pairs[band].tolist():
            out[i] |= 1 << j
            out[j] |= 1 << i
        return out
    for a, b in ((0, 1), (1, 0)):  # b touches the moving disc at a
        q = pairs[:, b]
        band = (d >= frame.contact[q] * (1 - 1e-7)) & (d <= frame.radii[q] * (1 + 1e-9))
        for i, j in pairs[band][:, [a, b]].tolist():
            out[i] |= 1 << j
    return out
