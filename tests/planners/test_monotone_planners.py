"""The monotone planners on hand-made and random instances: every solved plan checks."""

from __future__ import annotations

import pytest

from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.pipeline import solve_outcome

MONOTONE = ["dfs_dp", "mrs", "fmrs", "ip"]
COMPLETE = ["dfs_dp", "mrs"]


def make(width: float, height: float, r: float, starts, goals) -> Instance:
    return Instance.model_validate(
        {
            "workspace": {"width": width, "height": height},
            "radius": r,
            "starts": [list(p) for p in starts],
            "goals": [list(p) for p in goals],
        }
    )


def chain(n: int = 5) -> Instance:
    """Discs in a row; each one's goal is the start of the next: only n-1, ..., 0 works."""
    starts = [(3.0 + 2.5 * i, 10.0) for i in range(n)]
    goals = [(5.5 + 2.5 * i, 10.0) for i in range(n)]
    return make(8.0 + 2.5 * n, 20.0, 1.0, starts, goals)


def open_swap() -> Instance:
    return make(20.0, 20.0, 1.0, [(5, 10), (15, 10)], [(15, 10), (5, 10)])


def corridor_swap() -> Instance:
    """A corridor one disc wide: the two discs can never pass each other."""
    return make(20.0, 2.5, 1.0, [(3, 1.25), (8, 1.25)], [(8, 1.25), (3, 1.25)])


@pytest.mark.parametrize("planner", MONOTONE)
def test_chain_is_solved_in_the_only_order(planner: str) -> None:
    out = solve_outcome(chain(), planner=planner, time_limit=10)
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report is not None and out.report.solved
    assert [m.object for m in out.plan.moves] == [4, 3, 2, 1, 0]


@pytest.mark.parametrize("planner", COMPLETE)
def test_open_swap_is_not_monotone(planner: str) -> None:
    out = solve_outcome(open_swap(), planner=planner, time_limit=10)
    assert out.plan.status == "infeasible"
    assert out.plan.moves == []


@pytest.mark.parametrize("planner", MONOTONE)
def test_corridor_swap_is_never_claimed_solved(planner: str) -> None:
    out = solve_outcome(corridor_swap(), planner=planner, time_limit=10)
    assert out.plan.status != "solved"


def test_disc_already_on_its_goal_is_not_moved() -> None:
    inst = make(20.0, 20.0, 1.0, [(5, 10), (10, 15)], [(15, 10), (10, 15)])
    for planner in MONOTONE:
        out = solve_outcome(inst, planner=planner, time_limit=10)
        assert out.plan.status == "solved"
        assert [m.object for m in out.plan.moves] == [0]


CASES = [
    (n, d, seed)
    for seed, (n, d) in enumerate([(n, d) for n in (5, 8, 11, 15) for d in (0.1, 0.2, 0.3)])
]


@pytest.mark.parametrize(("n", "density", "seed"), CASES)
def test_random_instances_check_and_complete_planners_agree(
    n: int, density: float, seed: int
) -> None:
    inst = generate_instance(n, density, seed=seed)
    status = {}
    for planner in ["dfs_dp", "mrs", "fmrs", *(["ip"] if n <= 8 else [])]:
        limit = 1.0 if planner == "mrs" else 5.0
        out = solve_outcome(inst, planner=planner, time_limit=limit, seed=seed)
        status[planner] = out.plan.status
        assert out.plan.status != "error", out.plan.stats.get("message")
        if out.plan.status == "solved":
            assert out.report is not None and out.report.solved
            assert out.plan.stats["transfers"] == len(out.plan.moves) <= n
    decided = {s for p, s in status.items() if p in COMPLETE and s != "timeout"}
    assert len(decided) <= 1, status  # dfs_dp and mrs agree wherever both finish
    if status["dfs_dp"] == "infeasible":
        assert "solved" not in status.values(), status  # a proof: nobody finds a plan


@pytest.mark.parametrize("seed", range(12))
def test_pruned_and_plain_dfs_dp_agree(seed: int) -> None:
    inst = generate_instance(6 + seed, 0.1 + 0.02 * seed, seed=100 + seed)
    a = solve_outcome(inst, planner="dfs_dp", time_limit=5)
    b = solve_outcome(inst, planner="dfs_dp", params={"pruning": False}, time_limit=5)
    if "timeout" not in (a.plan.status, b.plan.status):
        assert a.plan.status == b.plan.status


@pytest.mark.parametrize("seed", range(30))
def test_dfs_dp_plans_pass_the_exact_checker(seed: int) -> None:
    n, density = 5 + seed % 11, (0.1, 0.15, 0.2, 0.25, 0.3)[seed % 5]
    out = solve_outcome(
        generate_instance(n, density, seed=500 + seed), planner="dfs_dp", time_limit=5
    )
    assert out.plan.status in {"solved", "infeasible"}, out.plan.stats
    if out.plan.status == "solved":
        assert out.report is not None and out.report.solved
        assert len(out.plan.moves) == n


def test_non_monotone_instance_decided_by_the_suffix_layers() -> None:
    # n = 50, D = 0.2, seed 18 of the monotone benchmark: a plain forward DFS_DP needed
    # minutes; the sets of discs that can make the last moves (rule 7) prove it at once
    inst = generate_instance(50, 0.2, seed=18)
    out = solve_outcome(inst, planner="dfs_dp", time_limit=30)
    assert out.plan.status == "infeasible", out.plan.stats.get("message")
    # rule 7 prunes in one direction or the other (prefix layers filter the backward search)
    assert out.plan.stats["suffix_pruned"] + out.plan.stats["prefix_pruned"] > 0


@pytest.mark.parametrize(("n", "density", "seed"), [(30, 0.2, 4), (40, 0.2, 13), (20, 0.3, 7)])
def test_pruned_and_plain_dfs_dp_agree_on_denser_instances(
    n: int, density: float, seed: int
) -> None:
    inst = generate_instance(n, density, seed=seed)
    a = solve_outcome(inst, planner="dfs_dp", time_limit=10)
    b = solve_outcome(inst, planner="dfs_dp", params={"pruning": False}, time_limit=10)
    assert "timeout" not in (a.plan.status, b.plan.status)
    assert a.plan.status == b.plan.status
