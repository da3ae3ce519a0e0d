"""Point location: which face holds a point, a pose centre, or the end of an escape step."""

from __future__ import annotations

from dataclasses import dataclass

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

    def locate(self, pts: np.ndarray) -> list[int]:
        """Faces holding the points ``pts`` (construction frame), each within ``R`` of a pose.

        The first hit of a leftward ray from such a point lies within ``R`` (its own circle,
        or the wall before it): only arcs of circles within ``2.2 R`` and nearby wall
        pieces are tested.
        """
        R = self.frame.R
        centers = self.circles.centers
        ed = self.edges
        tree = cKDTree(centers)
        near_c = tree.query_ball_point(pts, 2.2 * R)
        arc_ids = np.flatnonzero(ed.e_circle >= 0)
        by_circle = arc_ids[np.argsort(ed.e_circle[arc_ids], kind="stable")]
        counts = np.bincount(ed.e_circle[arc_ids], minlength=len(centers))
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        lens = np.fromiter((len(cs) for cs in near_c), np.int64, len(near_c))
        pc_o = np.repeat(np.arange(len(pts)), lens)
        pc_c = np.fromiter((c for cs in near_c for c in cs), np.int64, int(lens.sum()))
        # only circles that the leftward ray can meet: |dy| < R and reaching left of x0
        cc = centers[pc_c]
        live = (np.abs(cc[:, 1] - pts[pc_o, 1]) < R) & (cc[:, 0] - R < pts[pc_o, 0])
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
                & (wx1[None, :] >= pts[:, 0:1] - 1.1 * R)
            )
            ko, kw = np.nonzero(m)
            po.append(ko)
            pe.append(walls[kw])
        if not po:
            return [-1] * len(pts)
        pair_o = np.concatenate(po)
        pair_e = np.concatenate(pe)
        he = shoot_left(R, centers, ed, self.half, pts[:, 0], pts[:, 1], pair_o, pair_e)
        he_final = self.faces.he_final
        face = np.where(he >= 0, he_final[np.maximum(he, 0)], -1)
        return face.tolist()

    def locate_poses(self) -> list[int]:
        """Face of every pose centre (centres on the wall are nudged inwards first)."""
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
        return self.locate(pts)

    def escape_candidates(self, p: int, hit: int) -> list[int]:
        """Faces reached from pose ``p`` by a short straight step that leaves, exactly, every
        disc in ``hit`` (all touching ``p``): sampled directions and step lengths."""
        frame = self.frame
        poses = frame.poses
        c = poses[p]
        qs = poses[[q for q in range(len(poses)) if hit >> q & 1]]
        ang = np.linspace(0.0, TWO_PI, 48, endpoint=False)
        away = (c - qs) / np.hypot(*(c - qs).T)[:, None]
        mean = away.sum(axis=0)
        # sampled directions, straight away from each touched disc, and along each touched
        # disc (between two discs touching from opposite sides only that way is open)
        perp = np.stack([-away[:, 1], away[:, 0]], axis=1)
        dirs = np.vstack([np.stack([np.cos(ang), np.sin(ang)], axis=1), away, perp, -perp])
        if np.hypot(*mean) > 1e-9:
            dirs = np.vstack([mean / np.hypot(*mean), dirs])
        margin = frame.R - 2 * frame.r
        steps = np.array([3 * margin, 0.03 * 2 * frame.r, 0.1 * 2 * frame.r])
        pts = (c[None, None, :] + steps[None, :, None] * dirs[:, None, :]).reshape(-1, 2)
        # outside every touched (inflated) circle, and the step keeps >= 2r from each disc
        d_end = np.hypot(pts[:, None, 0] - qs[None, :, 0], pts[:, None, 1] - qs[None, :, 1])
        ok = np.all(d_end > frame.R * (1 + 1e-9), axis=1)
        seg = pts - c
        rel = qs[None, :, :] - c  # (1, Q, 2)
        t = (rel * seg[:, None, :]).sum(axis=2) / (seg * seg).sum(axis=1)[:, None]
        closest = c + np.clip(t, 0.0, 1.0)[:, :, None] * seg[:, None, :]
        d_seg = np.hypot(*(closest - qs[None, :, :]).transpose(2, 0, 1))
        ok &= np.all(d_seg >= 2 * frame.r * (1 - 1e-9), axis=1)
        ok &= shapely.contains_xy(frame.free, pts[:, 0], pts[:, 1])
        pts = pts[ok]
        if len(pts) == 0:
            return []
        faces = self.locate(pts)
        seen: list[int] = []
        for f in faces:
            if f >= 0 and f not in seen:
                seen.append(f)
        return seen
