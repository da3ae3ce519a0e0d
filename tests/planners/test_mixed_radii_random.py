"""Discs of different sizes on random instances (seeded, several spreads of radii).

``dfs_dp`` and ``mrs`` are both complete over the region graphs, so they must agree on
whether a monotone plan exists; and every plan of every planner that takes discs of
different sizes passes the exact checker (``rearrange.check``).
"""

from __future__ import annotations

import pytest

from rearrange.check import check_plan
from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner, planner_names

SPREADS = [(0.5, 1.5), (0.8, 1.2), (0.3, 1.0)]
MIXED_PLANNERS = [n for n in planner_names() if get_planner(n).capabilities.mixed_radii]


def cases(n: int, densities: tuple[float, ...], seeds: range):
    return [
        pytest.param(n, d, spread, seed, id=f"n{n}-d{d}-{spread[0]}:{spread[1]}-s{seed}")
        for d in densities
        for spread in SPREADS
        for seed in seeds
    ]


@pytest.mark.parametrize(
    ("n", "density", "spread", "seed"),
    [*cases(6, (0.15, 0.25), range(4)), *cases(8, (0.15,), range(3))],
)
def test_dfs_dp_and_mrs_agree(n: int, density: float, spread, seed: int) -> None:
    inst = generate_instance(n, density, seed=seed, radii_spread=spread)
    assert inst.radius is None
    results = {}
    for name, params in (("dfs_dp", {}), ("dfs_dp", {"pruning": False}), ("mrs", {})):
        out = solve_outcome(inst, name, params=params, time_limit=60, seed=0)
        assert out.plan.status in ("solved", "infeasible"), out.plan.stats.get("message")
        if out.plan.status == "solved":
            assert out.report is not None and out.report.solved
            assert len(out.plan.moves) == n  # monotone: one move per disc
        results[name, bool(params)] = out.plan.status
    assert len(set(results.values())) == 1, results


@pytest.mark.parametrize("name", MIXED_PLANNERS)
@pytest.mark.parametrize("spread", SPREADS, ids=lambda s: f"{s[0]}:{s[1]}")
def test_every_plan_on_mixed_radii_passes_the_checker(name: str, spread) -> None:
    for n, density, seed in ((5, 0.2, 0), (5, 0.2, 1), (7, 0.25, 2)):
        inst = generate_instance(n, density, seed=seed, radii_spread=spread)
        out = solve_outcome(inst, name, time_limit=4, seed=seed)
        assert out.plan.status in ("solved", "infeasible", "timeout"), out.plan.stats
        if out.plan.moves:
            assert check_plan(out.plan).valid
        if out.plan.status == "solved":
            assert out.report is not None and out.report.solved


def test_masks_hold_more_than_64_poses() -> None:
    inst = generate_instance(30, 0.2, seed=1, radii_spread=(0.5, 1.5))  # needs buffers
    out = solve_outcome(inst, "informed", time_limit=30, seed=1)  # 60 poses + sampled buffers
    assert out.plan.stats["n_buffers"] > 4
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report is not None and out.report.solved
