"""EDFS_DP: DFS_DP with routed discs, optimal for the chosen perturbations."""

from __future__ import annotations

import time

import numpy as np
import pytest
from nm_cases import chain, corridor_swap, make, ring, swap, two_swaps

from rearrange.deadline import Deadline
from rearrange.generation import generate_instance, sample_buffers
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner
from rearrange.planners.base import Status
from rearrange.problem import Problem
from rearrange.search.routed import (
    RoutedSearch,
    _combos_with_sum,
    fewest_routed,
    route_choices,
    single_choices,
    transfers_and_buffers,
)


def routed(inst) -> RoutedSearch:
    problem = Problem(inst)
    return RoutedSearch(problem, problem.graph())


@pytest.mark.parametrize(
    ("make", "transfers"), [(swap, 3), (ring, 7), (chain, 3)], ids=["swap", "ring", "chain"]
)
def test_edfs_dp_solves_with_at_most_one_buffer_and_the_checker_agrees(make, transfers):
    out = solve_outcome(make(), planner="edfs_dp", time_limit=10, seed=0)
    assert out.plan.status == "solved"
    assert out.report is not None and out.report.valid and out.report.solved
    assert out.report.transfers == transfers
    assert out.report.buffers_used == transfers - make().n


def test_two_swaps_need_two_routed_discs():
    assert solve_outcome(two_swaps(), planner="edfs_dp", time_limit=10).plan.status == "infeasible"
    out = solve_outcome(two_swaps(), planner="edfs_dp", params={"max_routed": 2}, time_limit=10)
    assert out.plan.status == "solved" and out.report.valid
    assert out.report.transfers == 6 and out.report.buffers_used == 2


def test_corridor_swap_is_never_solved():
    out = solve_outcome(corridor_swap(), planner="edfs_dp", params={"max_routed": 2}, time_limit=10)
    assert out.plan.status == "infeasible"
    assert out.plan.moves == []


def test_routed_search_sends_the_disc_through_its_buffer():
    inst = make({"width": 10, "height": 10}, 1.0, [(3, 5), (7, 5)], [(7, 5), (3, 5)], [(5, 8.5)])
    search = routed(inst)
    res = search.run(search.start, {0: (4,)}, Deadline.never())  # disc 0 via buffer pose 4
    assert res.solved
    assert [(m.obj, m.src, m.dst) for m in res.moves] == [(0, 0, 4), (1, 1, 3), (0, 4, 2)]
    # routed through disc 1's start instead, the two discs block each other: a proof
    assert search.run(search.start, {0: (1,)}, Deadline.never()).exhausted


def test_combos_with_sum_enumerates_each_combination_once():
    m, k = 7, 3
    seen = [c for total in range(3, 3 * m) for c in _combos_with_sum(m, k, total)]
    assert len(seen) == len(set(seen)) == 35  # C(7, 3)
    assert all(list(c) == sorted(set(c)) and sum(c) == t for t, c in ((sum(c), c) for c in seen))
    sums = [sum(c) for c in seen]
    assert sums == sorted(sums)


def test_route_choices_cover_pairs_of_distinct_discs_and_one_disc_twice():
    search = routed(two_swaps())
    start = search.start
    singles = single_choices(search.table, start, reachable_only=False)
    pairs = list(route_choices(search.table, start, 2))
    assert all(len(r) == 2 for r in pairs)
    n_distinct = sum(
        1
        for i in range(len(singles))
        for j in range(i + 1, len(singles))
        if singles[i][0] != singles[j][0]
    )
    assert len(pairs) == n_distinct
    with_same = list(route_choices(search.table, start, 2, same_disc=True))
    assert len(with_same) > len(pairs)
    assert any(len(r) == 1 and len(next(iter(r.values()))) == 2 for r in with_same)
    assert list(route_choices(search.table, start, 0)) == [{}]


@pytest.mark.parametrize("seed", range(6))
def test_fewest_routed_levels_agree_with_monotonicity(seed):
    inst = generate_instance(7, 0.25, seed=seed)
    search = routed(inst)
    mono = get_planner("dfs_dp")().plan(Problem(inst), Deadline.never(), np.random.default_rng(0))
    out = fewest_routed(search, 1, Deadline.never())
    if mono.status == Status.SOLVED:
        assert out.level == 0
    else:
        assert out.level in (1, None)
    if out.moves is not None:
        transfers, buffers = transfers_and_buffers(out.moves, inst.n)
        assert buffers == out.level and transfers == inst.n + out.level


def test_time_limit_holds():
    inst = generate_instance(30, 0.3, seed=1)
    t0 = time.perf_counter()
    out = solve_outcome(inst, planner="edfs_dp", params={"max_routed": 2}, time_limit=0.5, seed=0)
    assert time.perf_counter() - t0 < 0.5 + 0.2 + 0.5  # graph build of 64 poses included
    assert out.plan.status in ("timeout", "solved", "infeasible")
    if out.plan.status == "solved":
        assert out.report.valid


def test_routed_settings_change_no_answer_and_are_restored():
    # routed searches run backward from the start without the plain dive; plain ones do not
    inst = generate_instance(8, 0.225, seed=2)  # non-monotone; 15 of 60 choices work
    problem = Problem(inst, sample_buffers(inst, 4, np.random.default_rng(0)))
    graph = problem.graph()
    tuned = RoutedSearch(problem, graph)
    plain = RoutedSearch(problem, graph, routed_backward_after=None, routed_dive=True)
    core = tuned.core
    before = (core.backward_after, core.dive)
    seen = {"solved": 0, "exhausted": 0}
    for o, b in single_choices(tuned.table, tuned.start, reachable_only=False)[:60]:
        a = tuned.run(tuned.start, {o: (b,)}, Deadline.never())
        c = plain.run(plain.start, {o: (b,)}, Deadline.never())
        assert a.status == c.status
        seen[a.status] += 1
        assert (core.backward_after, core.dive) == before
    assert seen["exhausted"] > 0 and seen["solved"] > 0
    assert (
        tuned.run(tuned.start, None, Deadline.never()).status
        == plain.run(plain.start, None, Deadline.never()).status
    )
