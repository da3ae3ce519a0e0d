"""Exact neighbour tests for the samplers: which candidate centres are clear of placed discs.

The samplers take the *first* candidate that passes a test, so any index that answers exactly
as a brute-force comparison with every placed centre leaves their output unchanged; these
indexes only make large instances fast (``n`` up to :data:`MAX_OBJECTS` discs, tiny discs in a
large workspace, thousands of buffers).  Distances are always compared as
``(x - x') ** 2 + (y - y') ** 2`` against the same squared limits as the brute-force test,
so the answers agree bit for bit; the indexes only decide which pairs are compared.

References
----------
Bentley, J. L. (1975). Multidimensional binary search trees used for associative searching.
*Communications of the ACM* 18(9). (The k-d tree of ``scipy.spatial.cKDTree``.)
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
from scipy.spatial import cKDTree

#: Beyond this many cells (tiny discs in a large workspace) the grid keeps its cells in a
#: dictionary; below this many discs the direct test is faster (benchmarks/bench_io.py).
MAX_GRID_CELLS = 4_000_000
MIN_GRID_DISCS = 200


class CentreGrid:
    """Accepted centres in square cells of side ``sqrt(2) * r``, for the uniform sampler.

    Two centres in one cell would be closer than the cell's diagonal ``2r``, so a cell holds
    one index; a candidate only needs the 5 x 5 cells around its own.  The cells are an array
    while it stays below :data:`MAX_GRID_CELLS` (candidates tested in one vectorised step), a
    dictionary beyond (candidates tested one by one, in order, up to the first clear one).
    Below :data:`MIN_GRID_DISCS` discs every centre is compared directly.
    """

    _OFFSETS = np.array([(dx, dy) for dx in range(-2, 3) for dy in range(-2, 3)])

    def __init__(self, lo: np.ndarray, hi: np.ndarray, radius: float, capacity: int) -> None:
        self.lo = lo
        self.cell = math.sqrt(2.0) * radius
        shape = np.floor((hi - lo) / self.cell).astype(int) + 1
        self.index: np.ndarray | None = None
        self.cells: dict[tuple[int, int], list[int]] | None = None
        if capacity >= MIN_GRID_DISCS:
            if float(np.prod(shape + 4.0)) <= MAX_GRID_CELLS:
                self.index = np.full(tuple(shape + 4), -1, dtype=np.int64)  # 2 cells of padding
            else:
                self.cells = defaultdict(list)
        self.points = np.empty((capacity, 2))
        self.count = 0
        self.min_d2 = (2.0 * radius) ** 2

    def _cells(self, pts: np.ndarray) -> np.ndarray:
        return np.floor((pts - self.lo) / self.cell).astype(int) + 2

    def free(self, cand: np.ndarray) -> np.ndarray:
        """Which candidates keep ``2r`` from every accepted centre."""
        if self.cells is not None:
            return np.array([self._free_one(float(x), float(y)) for x, y in cand], dtype=bool)
        if self.index is None:
            d2 = ((cand[:, None, :] - self.points[None, : self.count, :]) ** 2).sum(axis=2)
            return (d2 >= self.min_d2).all(axis=1)
        near = self._cells(cand)[:, None, :] + self._OFFSETS[None, :, :]  # (B, 25, 2)
        idx = self.index[near[..., 0], near[..., 1]]  # (B, 25)
        pts = self.points[np.maximum(idx, 0)]
        d2 = ((pts - cand[:, None, :]) ** 2).sum(axis=2)
        return ((idx < 0) | (d2 >= self.min_d2)).all(axis=1)

    def first_free(self, cand: np.ndarray) -> int | None:
        """Index of the first candidate that keeps ``2r`` from every accepted centre, or None."""
        if self.cells is not None:  # one by one: at such low densities the first one is clear
            for k, (x, y) in enumerate(cand):
                if self._free_one(float(x), float(y)):
                    return k
            return None
        ok = np.flatnonzero(self.free(cand))
        return int(ok[0]) if len(ok) else None

    def _key(self, x: float, y: float) -> tuple[int, int]:
        return (math.floor((x - self.lo[0]) / self.cell), math.floor((y - self.lo[1]) / self.cell))

    def _free_one(self, x: float, y: float) -> bool:
        assert self.cells is not None
        cx, cy = self._key(x, y)
        pts = self.points
        for dx in range(-2, 3):
            for dy in range(-2, 3):
                for j in self.cells.get((cx + dx, cy + dy), ()):
                    if (pts[j, 0] - x) ** 2 + (pts[j, 1] - y) ** 2 < self.min_d2:
                        return False
        return True

    def add(self, p: np.ndarray) -> None:
        if self.index is not None:
            cx, cy = self._cells(p[None, :])[0]
            self.index[cx, cy] = self.count
        elif self.cells is not None:
            self.cells[self._key(float(p[0]), float(p[1]))].append(self.count)
        self.points[self.count] = p
        self.count += 1


class GrowingTree:
    """Points added one at a time, with the candidate pairs closer than a reach.

    The settled points sit in a k-d tree, rebuilt once :data:`REBUILD` new points have
    arrived; the newest are paired with every candidate.  The pairs are a superset (the reach
    is padded for the rounding of the tree's distances): callers test each pair exactly.
    """

    REBUILD = 64

    def __init__(self, pts: np.ndarray) -> None:
        self.pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        self._settle()

    def _settle(self) -> None:
        self.settled = len(self.pts)
        self.tree = cKDTree(self.pts) if self.settled else None
        self.scale = float(np.abs(self.pts).max()) if self.settled else 0.0

    def add(self, p: np.ndarray) -> None:
        self.pts = np.vstack([self.pts, p])
        if len(self.pts) - self.settled >= self.REBUILD:
            self._settle()

    def pairs(self, cand: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, cols)``: every candidate row and point col closer than ``reach``, and more."""
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []
        if self.tree is not None:
            padded = 1.001 * reach + 1e-9 * max(self.scale, float(np.abs(cand).max()))
            near = self.tree.query_ball_point(cand, padded)
            sizes = np.fromiter((len(v) for v in near), dtype=np.int64, count=len(cand))
            if sizes.sum():
                rows.append(np.repeat(np.arange(len(cand)), sizes))
                cols.append(np.concatenate([np.asarray(v, dtype=np.int64) for v in near if len(v)]))
        fresh = len(self.pts) - self.settled
        if fresh:
            rows.append(np.repeat(np.arange(len(cand)), fresh))
            cols.append(np.tile(np.arange(self.settled, len(self.pts)), len(cand)))
        if not rows:
            return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
        return np.concatenate(rows), np.concatenate(cols)

    def d2(self, cand: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Squared distances of the pairs, computed as the brute-force tests compute them."""
        return ((cand[rows] - self.pts[cols]) ** 2).sum(axis=1)


class OverlapCounter:
    """How many poses each candidate buffer overlaps, for :func:`sample_buffers`.

    Pose ``j`` overlaps a centre closer than ``sqrt(min_d2[j])``; poses are added one at a
    time (each sampled buffer joins the set).
    """

    def __init__(self, pts: np.ndarray, min_d2: np.ndarray) -> None:
        self.points = GrowingTree(pts)
        self.min_d2 = np.asarray(min_d2, dtype=float)

    def add(self, p: np.ndarray, min_d2: float) -> None:
        self.points.add(p)
        self.min_d2 = np.append(self.min_d2, min_d2)

    def counts(self, cand: np.ndarray) -> np.ndarray:
        """For each row of ``cand``, the number of poses it overlaps."""
        if not len(self.min_d2):
            return np.zeros(len(cand), dtype=np.int64)
        rows, cols = self.points.pairs(cand, math.sqrt(float(self.min_d2.max())))
        hit = self.points.d2(cand, rows, cols) < self.min_d2[cols]
        return np.bincount(rows[hit], minlength=len(cand))


class SizedPlacements:
    """Placed discs of different sizes, for the sized sampler: which candidates are clear.

    A candidate of radius ``r`` is clear when it keeps ``r + r_j`` from every placed disc
    ``j`` (the sampler places the largest first, so ``r`` is never above a placed radius).
    """

    def __init__(self) -> None:
        self.points = GrowingTree(np.empty((0, 2)))
        self.radii = np.empty(0)

    def add(self, p: np.ndarray, radius: float) -> None:
        self.points.add(p)
        self.radii = np.append(self.radii, radius)

    def clear(self, cand: np.ndarray, radius: float) -> np.ndarray:
        """Which rows of ``cand`` keep ``radius + r_j`` from every placed disc ``j``."""
        out = np.ones(len(cand), dtype=bool)
        if len(self.radii):
            rows, cols = self.points.pairs(cand, radius + float(self.radii.max()))
            d2 = self.points.d2(cand, rows, cols)
            out[rows[d2 < (radius + self.radii[cols]) ** 2]] = False
        return out
