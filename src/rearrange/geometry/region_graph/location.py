"""Point location: which face holds a point, a pose centre, or the end of an escape step."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np
import shapely
import shapely.ops
from scipy.spatial import cKDTree

from rearrange.geometry.region_graph.constants import TWO_PI
from rearrange.geometry.region_graph.nesting import shoot_left
from rearrange.geometry.region_graph.records import Circles, Edges, Faces, Frame, HalfEdges


@dataclass(frozen=True)
class FaceLocator:
    """The built subdivision, kept to answer "which face holds this point?"."""

    frame: Frame
    circles: Circles
    edges: Edges
    half: HalfEdges
    faces: Faces

    def locate(self, pts: np.ndarray, reach: np.ndarray | None = None) -> list[int]:
        """Faces holding the points ``pts`` (construction frame).

        ``reach[k]`` bounds how far the leftward ray from point ``k`` runs before its first
        hit: a point at distance ``s`` from the centre of a circle of radius ``R_c`` holding
        it meets that circle (or a wall before it) within ``s + R_c``.  Only arcs of circles
        whose centre lies within ``1.1 (reach + R_max)`` and nearby wall pieces are tested.
        Default: every point is a pose centre (``reach`` = the largest circle radius).
        """
        R = self.frame.R
        circles = self.circles
        centers = circles.centers
        ed = self.edges
        r_max = float(circles.radii.max())
        if reach is None:
            reach = np.full(len(pts), r_max)
        tree = cKDTree(centers)
        if self.frame.uniform and np.all(reach == R):
            near_c = tree.query_ball_point(pts, 2.2 * R)
        else:
            near_c = tree.query_ball_point(pts, 1.1 * (reach + r_max))
        arc_ids = np.flatnonzero(ed.e_circle >= 0)
        by_circle = arc_ids[np.argsort(ed.e_circle[arc_ids], kind="stable")]
        counts = np.bincount(ed.e_circle[arc_ids], minlength=len(centers))
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        lens = np.fromiter(map(len, near_c), np.int64, len(near_c))
        pc_o = np.repeat(np.arange(len(pts)), lens)
        pc_c = np.fromiter(chain.from_iterable(near_c), np.int64, int(lens.sum()))
        # only circles that the leftward ray can meet: |dy| < R_c and reaching left of x0
        cc = centers[pc_c]
        rc = circles.radius_of(pc_c)
        live = (np.abs(cc[:, 1] - pts[pc_o, 1]) < rc) & (cc[:, 0] - rc < pts[pc_o, 0])
        pc_o, pc_c = pc_o[live], pc_c[live]
        n_arcs = counts[pc_c]
        total = int(n_arcs.sum())
        offs = np.repeat(np.cumsum(n_arcs) - n_arcs, n_arcs)
        within = np.arange(total) - offs
        po = [np.repeat(pc_o, n_arcs)]
        pe = [by_circle[np.repeat(starts[pc_c], n_arcs) + within]]
        walls = np.flatnonzero(ed.e_circle < 0)
        if len(walls):
            wx0 = np.minimum(ed.vx[ed.e_u[walls]], ed.vx[ed.e_v[walls]])
            wx1 = np.maximum(ed.vx[ed.e_u[walls]], ed.vx[ed.e_v[walls]])
            wy0 = np.minimum(ed.vy[ed.e_u[walls]], ed.vy[ed.e_v[walls]])
            wy1 = np.maximum(ed.vy[ed.e_u[walls]], ed.vy[ed.e_v[walls]])
            m = (
                (wy0[None, :] <= pts[:, 1:2])
                & (wy1[None, :] >= pts[:, 1:2])
                & (wx0[None, :] <= pts[:, 0:1])
                & (wx1[None, :] >= pts[:, 0:1] - 1.1 * reach[:, None])
            )
            ko, kw = np.nonzero(m)
            po.append(ko)
            pe.append(walls[kw])
        if not po:
            return [-1] * len(pts)
        pair_o = np.concatenate(po)
        pair_e = np.concatenate(pe)
        he = shoot_left(R, circles, ed, self.half, pts[:, 0], pts[:, 1], pair_o, pair_e)
        he_final = self.faces.he_final
        face = np.where(he >= 0, he_final[np.maximum(he, 0)], -1)
        return face.tolist()

    def locate_poses(self) -> list[int]:
        """Face of every pose centre (centres on the wall are nudged inwards first).

        A centre outside the free space (a smaller disc's pose by a wall, where the moving
        disc does not fit) is on no face (-1): it must not seed the labels either.
        """
        frame = self.frame
        pts = frame.poses.copy()
        nudge = 1e-7 * frame.r
        bd = shapely.distance(frame.free.boundary, shapely.points(pts))
        near = np.flatnonzero(bd < nudge)
        if len(near):
            shrunk = frame.free.buffer(-2 * nudge)
            for i in near.tolist():
                q = shapely.ops.nearest_points(shrunk, shapely.Point(*pts[i]))[0]
                pts[i] = (q.x, q.y)
        frame.deadline.check()
        own = self.circles.radii[self.circles.circle_of_pose]
        faces = self.locate(pts, own if not frame.uniform else np.full(len(pts), frame.R))
        outside = (bd >= nudge) & ~shapely.contains_xy(frame.free, pts[:, 0], pts[:, 1])
        for i in np.flatnonzero(outside).tolist():
            faces[i] = -1
        return faces

    def escape_candidates(self, p: int, hit: int) -> list[int]:
        """Faces reached from pose ``p`` by a short straight step that leaves, exactly, every
        disc in ``hit`` (all touching ``p``): sampled directions and step lengths."""
        frame = self.frame
        poses = frame.poses
        c = poses[p]
        touched = [q for q in range(len(poses)) if hit >> q & 1]
        qs = poses[touched]
        # each touched pose's circle (inflated) and obstacle disc (its true radius r + r_q)
        circle_r = self.circles.radii[self.circles.circle_of_pose[touched]]
        contact = frame.contact[touched]
        ang = np.linspace(0.0, TWO_PI, 48, endpoint=False)
        away = (c - qs) / np.hypot(*(c - qs).T)[:, None]
        mean = away.sum(axis=0)
        # sampled directions, straight away from each touched disc, and along each touched
        # disc (between two discs touching from opposite sides only that way is open)
        perp = np.stack([-away[:, 1], away[:, 0]], axis=1)
        dirs = np.vstack([np.stack([np.cos(ang), np.sin(ang)], axis=1), away, perp, -perp])
        if np.hypot(*mean) > 1e-9:
            dirs = np.vstack([mean / np.hypot(*mean), dirs])
        margin = float(np.max(circle_r - contact))
        steps = np.array([3 * margin, 0.03 * 2 * frame.r, 0.1 * 2 * frame.r])
        pts = (c[None, None, :] + steps[None, :, None] * dirs[:, None, :]).reshape(-1, 2)
        # outside every touched (inflated) circle, and the step keeps r + r_q from each disc
        d_end = np.hypot(pts[:, None, 0] - qs[None, :, 0], pts[:, None, 1] - qs[None, :, 1])
        ok = np.all(d_end > circle_r * (1 + 1e-9), axis=1)
        seg = pts - c
        rel = qs[None, :, :] - c  # (1, Q, 2)
        t = (rel * seg[:, None, :]).sum(axis=2) / (seg * seg).sum(axis=1)[:, None]
        closest = c + np.clip(t, 0.0, 1.0)[:, :, None] * seg[:, None, :]
        d_seg = np.hypot(*(closest - qs[None, :, :]).transpose(2, 0, 1))
        ok &= np.all(d_seg >= contact * (1 - 1e-9), axis=1)
        ok &= shapely.contains_xy(frame.free, pts[:, 0], pts[:, 1])
        pts = pts[ok]
        if len(pts) == 0:
            return []
        own = self.circles.radii[self.circles.circle_of_pose[p]]
        faces = self.locate(pts, np.full(len(pts), own + float(steps.max())))
        seen: list[int] = []
        for f in faces:
            if f >= 0 and f not in seen:
                seen.append(f)
        return seen
