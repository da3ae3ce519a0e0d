"""The samplers' neighbour indexes answer exactly as brute-force comparisons."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.generation import generate_instance, neighbours
from rearrange.generation.neighbours import CentreGrid, OverlapCounter, SizedPlacements


@pytest.mark.parametrize(
    ("max_cells", "mode"), [(4_000_000, "array"), (0, "dict"), (None, "direct")]
)
def test_centre_grid_agrees_with_brute_force(
    max_cells: int | None, mode: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    if max_cells is not None:
        monkeypatch.setattr(neighbours, "MAX_GRID_CELLS", max_cells)
    rng = np.random.default_rng(0)
    lo, hi, r = np.array([1.0, 1.0]), np.array([99.0, 49.0]), 1.5
    grid = CentreGrid(lo, hi, r, 300 if mode != "direct" else 150)
    assert (grid.index is not None) == (mode == "array")
    assert (grid.cells is not None) == (mode == "dict")
    for _ in range(200):
        cand = rng.uniform(lo, hi, size=(64, 2))
        if rng.random() < 0.2 and grid.count:  # exactly 2r from a centre: clear (>= test)
            cand[0] = grid.points[0] + np.array([2 * r, 0.0])
        placed = grid.points[: grid.count]
        d2 = ((cand[:, None, :] - placed[None, :, :]) ** 2).sum(axis=2)
        brute = (d2 >= (2 * r) ** 2).all(axis=1)
        np.testing.assert_array_equal(grid.free(cand), brute)
        ok = np.flatnonzero(brute)
        assert grid.first_free(cand) == (int(ok[0]) if len(ok) else None)
        if len(ok) and grid.count < len(grid.points):
            grid.add(cand[ok[0]])
    assert grid.count > 100


def test_the_dictionary_grid_draws_the_same_instances(monkeypatch: pytest.MonkeyPatch) -> None:
    expected = [generate_instance(300, d, seed=s).dumps() for d in (0.1, 0.4) for s in (0, 1)]
    monkeypatch.setattr(neighbours, "MAX_GRID_CELLS", 0)
    got = [generate_instance(300, d, seed=s).dumps() for d in (0.1, 0.4) for s in (0, 1)]
    assert got == expected


@pytest.mark.parametrize("far", [0.0, 1e6])
def test_overlap_counts_agree_with_brute_force(far: float) -> None:
    rng = np.random.default_rng(1)
    pts = far + rng.uniform(0, 100, size=(40, 2))
    min_d2 = rng.uniform(1, 100, size=40)
    counter = OverlapCounter(pts, min_d2)
    for step in range(150):  # past several rebuilds of the tree
        cand = far + rng.uniform(0, 100, size=(32, 2))
        cand[0] = pts[0] + np.array([np.sqrt(min_d2[0]), 0.0])  # on the limit: no overlap
        d2 = ((cand[:, None, :] - counter.points.pts[None, :, :]) ** 2).sum(axis=2)
        brute = (d2 < counter.min_d2[None, :]).sum(axis=1)
        np.testing.assert_array_equal(counter.counts(cand), brute)
        counter.add(cand[step % 32], float(rng.uniform(1, 100)))
    assert counter.points.settled > 40


def test_sized_placements_agree_with_brute_force() -> None:
    rng = np.random.default_rng(2)
    placed = SizedPlacements()
    radii = np.sort(rng.uniform(0.5, 5, size=200))[::-1]  # the sampler's order: largest first
    for r in radii:
        cand = rng.uniform(0, 200, size=(16, 2))
        if len(placed.radii):
            d2 = ((cand[:, None, :] - placed.points.pts[None, :, :]) ** 2).sum(axis=2)
            brute = (d2 >= (r + placed.radii[None, :]) ** 2).all(axis=1)
        else:
            brute = np.ones(16, dtype=bool)
        np.testing.assert_array_equal(placed.clear(cand, float(r)), brute)
        ok = np.flatnonzero(brute)
        if len(ok):
            placed.add(cand[ok[0]], float(r))
    assert len(placed.radii) > 100
