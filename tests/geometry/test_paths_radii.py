"""find_path for discs of different sizes: ``r_i + r_j`` from each standing disc ``j``, the
workspace eroded by the moving disc's ``r_i``; every path verified exactly."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rearrange.check import check_moves
from rearrange.generation import generate_instance
from rearrange.geometry.paths import find_path
from rearrange.instance import Instance, parse_instance
from rearrange.plan import PlanMove


def mixed(radii, starts, goals, width=20.0, height=10.0) -> Instance:
    return parse_instance(
        {
            "format": "rearrangement-instance/2",
            "workspace": {"width": width, "height": height},
            "radii": radii,
            "starts": starts,
            "goals": goals,
        }
    )


def assert_clear(inst: Instance, path, r: float, obstacles, obstacle_radii) -> None:
    """Every segment keeps ``r + r_j`` from obstacle ``j`` and ``r`` from the walls."""
    pts = np.asarray(path, dtype=float)
    w, h = inst.workspace.width, inst.workspace.height
    assert np.all(pts >= r - 1e-9) and np.all(pts[:, 0] <= w - r + 1e-9)
    assert np.all(pts[:, 1] <= h - r + 1e-9)
    for c, rj in zip(np.asarray(obstacles, float), obstacle_radii, strict=True):
        for a, b in itertools.pairwise(pts):
            d = b - a
            t = 0.0 if not d @ d else float(np.clip((c - a) @ d / (d @ d), 0, 1))
            assert np.hypot(*(a + t * d - c)) >= r + rj - 1e-9


# two standing discs of radius 1 at (10, 2) and (10, 8): a gap of 4 between their circles
GAP = mixed(
    [0.5, 1.0, 1.0, 2.5],
    [[2, 5], [10, 2], [10, 8], [15, 7.4]],
    [[18, 5], [10, 2], [10, 8], [15, 2.6]],
)


def test_a_small_disc_takes_the_gap_a_big_one_cannot() -> None:
    obstacles = [[10, 2], [10, 8]]
    small = find_path(GAP, (2, 5), (18, 5), obstacles, radius=0.5, obstacle_radii=[1.0, 1.0])
    assert small is not None
    assert_clear(GAP, small, 0.5, obstacles, [1.0, 1.0])
    # a disc of radius 2.5 keeps 3.5 from each standing centre: they are only 6 apart
    big = find_path(GAP, (2, 5), (18, 5), obstacles, radius=2.5, obstacle_radii=[1.0, 1.0])
    assert big is None


def test_the_big_disc_is_blocked_by_its_own_radius_against_the_walls() -> None:
    # no obstacle at all: the radius-2.5 disc still fits between the walls (10 high)
    path = find_path(GAP, (2.5, 5), (17.5, 5), [], radius=2.5, obstacle_radii=[])
    assert path is not None and np.min(np.asarray(path)[:, 1]) >= 2.5 - 1e-9


def test_obstacle_radii_are_needed_when_the_discs_differ() -> None:
    with pytest.raises(ValueError, match="give the moving disc's radius"):
        find_path(GAP, (2, 5), (18, 5), [])
    with pytest.raises(ValueError, match="give the obstacles' radii"):
        find_path(GAP, (2, 5), (18, 5), [], radius=0.5)
    with pytest.raises(ValueError, match="1 obstacle radii for 2 obstacles"):
        find_path(GAP, (2, 5), (18, 5), [[10, 2], [10, 8]], radius=0.5, obstacle_radii=[1.0])


def test_equal_radii_given_are_the_uniform_query() -> None:
    inst = generate_instance(8, 0.2, seed=1)
    r = inst.radius
    obs = np.asarray(inst.starts[1:])
    plain = find_path(inst, inst.starts[0], inst.goals[0], obs)
    sized = find_path(
        inst, inst.starts[0], inst.goals[0], obs, radius=r, obstacle_radii=[r] * len(obs)
    )
    assert plain == sized


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("spread", [(0.5, 1.5), (0.3, 1.0)])
def test_random_mixed_moves_pass_the_exact_checker(seed: int, spread) -> None:
    inst = generate_instance(10, 0.2, seed=seed, radii_spread=spread)
    radii = np.asarray(inst.radii)
    centres = np.asarray(inst.starts, dtype=float)
    found = 0
    for i in range(inst.n):
        others = np.delete(centres, i, axis=0)
        path = find_path(
            inst, centres[i], inst.goals[i], others,
            radius=radii[i], obstacle_radii=np.delete(radii, i),
        )  # fmt: skip
        if path is None:
            continue
        found += 1
        assert_clear(inst, path, radii[i], others, np.delete(radii, i))
        report = check_moves(inst, [PlanMove(object=i, path=path)], require_goals=False)
        assert report.valid, report.summary()
    assert found >= 1
