"""Polygons that contain the ``2r``-discs around obstacle centres, coarse or refined.

With discs of different sizes each obstacle circle has its own radius ``r + r_j`` (the moving
disc's radius plus the standing disc's, :attr:`DiscPolygons.obstacle_R`); every rule below then
holds per circle, in units of that circle's radius.

Coarse polygons are 16-gons (overshoot 1.96 %).  Refined ones keep that resolution only where
a circle is farther than ``NEAR * 2r`` from every other circle and wall (there the overshoot
cannot close a passage) and use 64 segments per quarter circle elsewhere (vertex radius
``2r / cos(pi / 256)``, overshoot ``7.6e-5 * 2r``, less than the region graph's inflation of
``1.5e-4``).  Every polygon that could contain the start or goal gets a tangent edge exactly
in their direction, so the point lies outside it (or on its edge).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

Point = tuple[float, float]

#: Fine resolution: tangent directions per quarter circle (the region graph uses the same).
QUARTER_SEGMENTS = 64
#: Number of fine tangent directions around a circle.
FINE = 4 * QUARTER_SEGMENTS
#: Coarse polygons keep every ``COARSE_STEP``-th fine direction (16-gons, overshoot 1.96 %).
COARSE_STEP = 16
#: A circle is refined where it comes within ``NEAR * 2r`` of another circle or a wall.
NEAR = 0.08


@dataclass(frozen=True)
class DiscPolygons:
    """The containing polygons of one path query's obstacles."""

    R: float  # obstacle disc radius 2r (the largest, with discs of different sizes)
    s: Point  # start and goal of the move: they get exact tangents
    g: Point
    obstacles: np.ndarray  # every obstacle centre (refinement looks at all of them)
    free_space: shapely.Geometry
    rectangle: bool  # the free space is an axis-aligned rectangle
    #: each obstacle's circle radius ``r + r_j`` (``None``: ``R`` for every obstacle)
    obstacle_R: np.ndarray | None = None

    def radii_of(self, sel: np.ndarray) -> np.ndarray:
        """The circle radii of the obstacles ``sel`` (indices into :attr:`obstacles`)."""
        if self.obstacle_R is None:
            return np.full(len(sel), self.R)
        return self.obstacle_R[sel]

    def polygons(self, sel: np.ndarray, refined: bool) -> np.ndarray:
        """Containing polygons of the discs around the obstacles ``sel`` (indices).

        Coarse: every ``COARSE_STEP``-th fine tangent direction.  Refined: plus every fine
        direction near another circle or a wall.  Always: a tangent exactly towards the start
        and goal for every polygon that could contain them.
        """
        centres = self.obstacles[sel]
        radii = self.radii_of(sel)
        k = len(centres)
        keep = np.zeros((k, FINE), dtype=bool)
        keep[:, ::COARSE_STEP] = True
        if refined:
            keep |= self.refine_mask(centres, radii)
        rows, cols = np.nonzero(keep)
        step = 2.0 * math.pi / FINE
        angles = cols * step
        # tangents towards the endpoints
        reach = radii / math.cos(math.pi / (FINE / COARSE_STEP))
        extra_rows, extra_angles = [], []
        for p in (self.s, self.g):
            d = np.hypot(centres[:, 0] - p[0], centres[:, 1] - p[1])
            for i in np.flatnonzero(d < reach * (1 + 1e-9)):
                extra_rows.append(i)
                extra_angles.append(
                    math.atan2(p[1] - centres[i, 1], p[0] - centres[i, 0]) % (2 * math.pi)
                )
        if extra_rows:
            rows = np.concatenate([rows, np.asarray(extra_rows)])
            angles = np.concatenate([angles, np.asarray(extra_angles)])
            order = np.lexsort((angles, rows))
            rows, angles = rows[order], angles[order]
        return self._polygons_from(centres, radii, rows, angles)

    def _polygons_from(
        self, centres: np.ndarray, radii: np.ndarray, rows: np.ndarray, angles: np.ndarray
    ) -> np.ndarray:
        """Polygons from tangent angles sorted by (row, angle): one vertex between neighbours."""
        n = len(rows)
        first = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
        last = np.r_[first[1:], n] - 1
        nxt = np.arange(1, n + 1)
        nxt[last] = first
        gap = angles[nxt] - angles
        gap[last] += 2 * math.pi
        dup = gap <= 1e-12  # a tangent given twice (an endpoint on a grid direction)
        if dup.any():
            return self._polygons_from(centres, radii, rows[~dup], angles[~dup])
        mid = angles + gap / 2
        rad = radii[rows] / np.cos(gap / 2)
        xy = centres[rows] + rad[:, None] * np.stack([np.cos(mid), np.sin(mid)], axis=1)
        return shapely.polygons(shapely.linearrings(xy, indices=rows))

    def refine_mask(self, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Fine directions of each circle that come within ``NEAR`` times its radius of
        something else (``radii``: the circles' radii)."""
        k = len(centres)
        R = radii  # per circle
        delta = NEAR * R
        R_all = self.radii_of(np.arange(len(self.obstacles)))
        band_dirs: list[np.ndarray] = []  # direction phi of the other thing, per band
        band_lo: list[np.ndarray] = []  # cos(psi) range of the band
        band_hi: list[np.ndarray] = []
        band_row: list[np.ndarray] = []
        # circle-circle bands: points of circle i within delta of disc j, not deep inside it
        # (j ranges over every obstacle, also those outside this stage's window)
        diff = self.obstacles[None, :, :] - centres[:, None, :]
        dist = np.hypot(diff[..., 0], diff[..., 1])
        reach = R[:, None] + R_all[None, :] + delta[:, None]
        ii, jj = np.nonzero((dist < reach) & (dist > 0))
        if len(ii):
            d = dist[ii, jj]
            Ri, Rj, di = R[ii], R_all[jj], delta[ii]
            band_row.append(ii)
            band_dirs.append(np.arctan2(diff[ii, jj, 1], diff[ii, jj, 0]))
            band_lo.append((Ri * Ri + d * d - (Rj + di) ** 2) / (2 * Ri * d))
            # beyond this, the point is covered by disc j
            if self.obstacle_R is None:
                band_hi.append(d / (2 * Ri))
            else:
                band_hi.append((Ri * Ri + d * d - Rj * Rj) / (2 * Ri * d))
        # wall bands
        if self.rectangle:
            x0, y0, x1, y1 = self.free_space.bounds
            for h, phi in (
                (centres[:, 0] - x0, math.pi),
                (x1 - centres[:, 0], 0.0),
                (centres[:, 1] - y0, -math.pi / 2),
                (y1 - centres[:, 1], math.pi / 2),
            ):
                rows = np.flatnonzero(h < R + delta)
                if len(rows):
                    band_row.append(rows)
                    band_dirs.append(np.full(len(rows), phi))
                    band_lo.append((h[rows] - delta[rows]) / R[rows])
                    band_hi.append(h[rows] / R[rows] + 1e-9)
        mask = np.zeros((k, FINE), dtype=bool)
        if not self.rectangle:
            # general free space: refine every circle that comes near its boundary entirely
            near = shapely.distance(self.free_space.boundary, shapely.points(centres))
            mask[near < R + delta] = True
        if not band_row:
            return mask
        row = np.concatenate(band_row)
        phi = np.concatenate(band_dirs)
        lo = np.clip(np.concatenate(band_lo), -1.0, 1.0)
        hi = np.clip(np.concatenate(band_hi), -1.0, 1.0)
        good = lo < hi
        row, phi, lo, hi = row[good], phi[good], lo[good], hi[good]
        psi_near = np.arccos(hi)  # small angle: closest to phi
        psi_far = np.arccos(lo)
        step = 2.0 * math.pi / FINE
        margin = 1.5 * step
        # two intervals per band: phi + [psi_near, psi_far] and phi - [psi_far, psi_near]
        starts = np.concatenate([phi + psi_near - margin, phi - psi_far - margin])
        ends = np.concatenate([phi + psi_far + margin, phi - psi_near + margin])
        rows2 = np.concatenate([row, row])
        i0 = np.floor(starts / step).astype(np.int64)
        i1 = np.ceil(ends / step).astype(np.int64)
        length = np.minimum(i1 - i0 + 1, FINE)
        i0 %= FINE
        acc = np.zeros((k, 2 * FINE + 1), dtype=np.int32)
        np.add.at(acc, (rows2, i0), 1)
        np.add.at(acc, (rows2, i0 + length), -1)
        cover = np.cumsum(acc, axis=1)
        mask |= (cover[:, :FINE] + cover[:, FINE : 2 * FINE]) > 0
        return mask
