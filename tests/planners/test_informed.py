"""The informed search: optimal on the hand-made cases, checked plans, limits, determinism."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from nm_cases import chain, corridor_swap, ring, room_with_post, swap, two_swaps

from rearrange.check import check_moves
from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.generation import generate_instance, sample_buffers
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner
from rearrange.planners.base import Status
from rearrange.planners.informed import InformedOptions
from rearrange.problem import Problem
from rearrange.realize import realize_moves
from rearrange.search.informed import SuperNodeSearch
from rearrange.search.routed import RoutedSearch, add_visit, transfers_and_buffers
from rearrange.search.supernodes import dependency_cycles, greedy_execution, ranked_objects


@pytest.mark.parametrize(
    ("make", "transfers", "buffers"),
    [(swap, 3, 1), (ring, 7, 1), (two_swaps, 6, 2), (chain, 3, 0), (room_with_post, 3, 1)],
    ids=["swap", "ring", "two-swaps", "chain", "room-with-post"],
)
def test_hand_made_optima_pass_the_checker(make, transfers, buffers):
    out = solve_outcome(make(), planner="informed", time_limit=10, seed=0)
    assert out.plan.status == "solved"
    assert out.report is not None and out.report.valid and out.report.solved
    assert out.report.transfers == transfers
    assert out.report.buffers_used == buffers


def test_corridor_swap_is_never_claimed_solved():
    t0 = time.perf_counter()
    out = solve_outcome(corridor_swap(), planner="informed", time_limit=0.5, seed=0)
    assert out.plan.status in ("timeout", "infeasible")
    assert out.plan.moves == []
    assert time.perf_counter() - t0 < 0.5 + 0.2


def test_monotone_instance_is_solved_by_the_first_dfs_dp_call():
    inst = generate_instance(12, 0.1, seed=2)
    mono = solve_outcome(inst, planner="dfs_dp", time_limit=10, seed=0)
    assert mono.plan.status == "solved"
    out = solve_outcome(inst, planner="informed", time_limit=10, seed=0)
    assert out.plan.status == "solved" and out.report.valid
    assert out.report.transfers == inst.n and out.report.buffers_used == 0
    assert out.result.stats["searches"] == 1


@pytest.mark.parametrize(
    ("n", "density"), [(5, 0.225), (8, 0.225), (10, 0.225), (5, 0.3), (7, 0.3)]
)
def test_random_instances_give_checked_plans(n, density):
    solved = 0
    for seed in range(3):
        inst = generate_instance(n, density, seed=seed)
        out = solve_outcome(inst, planner="informed", time_limit=2, seed=seed)
        assert out.plan.status in ("solved", "timeout"), out.plan.stats.get("message")
        if out.plan.status == "solved":
            solved += 1
            assert out.report.valid and out.report.solved
            if out.plan.stats.get("handed_over"):  # clearing may park a disc twice
                assert out.report.transfers >= inst.n + out.report.buffers_used
            else:
                assert out.report.transfers == inst.n + out.report.buffers_used
    assert solved >= 1


def test_same_seed_same_plan():
    inst = generate_instance(10, 0.3, seed=5)
    a = solve_outcome(inst, planner="informed", params={"dive_after": 0}, time_limit=30, seed=7)
    b = solve_outcome(inst, planner="informed", params={"dive_after": 0}, time_limit=30, seed=7)
    assert a.plan.status == "solved"
    assert a.plan.status == b.plan.status
    assert [m.model_dump() for m in a.plan.moves] == [m.model_dump() for m in b.plan.moves]


def test_optimize_reports_improvements_and_never_worsens():
    # the dive finds a plan with many buffers at once, the level queue then improves it
    inst = generate_instance(8, 0.3, seed=8)
    params = {"optimize": True, "dive_after": 0}
    opt = solve_outcome(inst, planner="informed", params=params, time_limit=5, seed=0)
    assert opt.plan.status == "solved" and opt.report.valid
    imps = opt.result.stats["improvements"]
    assert len(imps) >= 2
    transfers = [i["transfers"] for i in imps]
    assert transfers == sorted(transfers, reverse=True) and len(set(transfers)) == len(transfers)
    assert transfers[-1] == opt.report.transfers
    plain = solve_outcome(inst, planner="informed", time_limit=5, seed=0)
    assert plain.plan.status == "solved"
    assert opt.report.transfers <= plain.report.transfers


def test_time_limit_holds_on_a_dense_instance():
    inst = generate_instance(30, 0.35, seed=4)
    t0 = time.perf_counter()
    out = solve_outcome(inst, planner="informed", time_limit=1.0, seed=0)
    assert time.perf_counter() - t0 < 1.0 + 0.2
    assert out.plan.status in ("solved", "timeout")
    if out.plan.status == "solved":
        assert out.report.valid


class CountingDeadline(Deadline):
    """A deadline that expires after ``limit`` polls: the same point on every machine."""

    def __init__(self, limit: int) -> None:
        super().__init__(math.inf)
        self.calls = 0
        self.limit = limit

    def check(self) -> None:
        self.calls += 1
        if self.calls > self.limit:
            raise DeadlineExceeded


@pytest.mark.slow
def test_timeout_keeps_the_best_plan_when_optimizing():
    inst = generate_instance(10, 0.3, seed=2)
    problem = Problem(inst, sample_buffers(inst, 4, np.random.default_rng(0)))
    planner = get_planner("informed")(optimize=True, dive_after=0)
    res = planner.plan(problem, CountingDeadline(20_000), np.random.default_rng(0))
    assert res.status == Status.TIMEOUT
    assert res.moves  # the best plan so far is attached
    imps = res.stats["improvements"]
    assert len(imps) >= 2 and imps[-1]["transfers"] == len(res.moves)
    report = check_moves(inst, realize_moves(problem, res.moves))
    assert report.valid and report.transfers == len(res.moves)


def test_timeout_through_the_pipeline_attaches_a_checked_plan():
    inst = generate_instance(10, 0.3, seed=2)
    params = {"optimize": True, "dive_after": 0}
    t0 = time.perf_counter()
    out = solve_outcome(inst, planner="informed", params=params, time_limit=2.0, seed=0)
    assert time.perf_counter() - t0 < 2.0 * 1.05 + 0.2
    assert out.plan.status in ("timeout", "solved")
    if out.plan.moves:
        assert out.report is not None and out.report.valid


def test_dependency_cycles_find_the_swap_and_the_ring():
    problem = Problem(ring())
    search = RoutedSearch(problem, problem.graph())
    mask, count = dependency_cycles(search.table, search.start)
    assert mask == (1 << 6) - 1 and count == 1
    problem = Problem(two_swaps())
    search = RoutedSearch(problem, problem.graph())
    mask, count = dependency_cycles(search.table, search.start)
    assert mask == 0b1111 and count == 2
    problem = Problem(chain())
    search = RoutedSearch(problem, problem.graph())
    assert dependency_cycles(search.table, search.start) == (0, 0)
    assert ranked_objects(search.table, search.start) == sorted(
        ranked_objects(search.table, search.start),
        key=lambda o: ranked_objects(search.table, search.start).index(o),
    )


def test_greedy_execution_follows_routes_and_add_visit_appends():
    inst = two_swaps()
    problem = Problem(inst)
    search = RoutedSearch(problem, problem.graph())
    routes = add_visit(add_visit((), 0, 8 + 0), 0, 8 + 1)
    assert routes == ((0, (8, 9)),)
    # without routes nothing can move (two cycles), with disc 0 parked nothing else needs to
    arr, moves = greedy_execution(search, search.start, {})
    assert arr == search.start and moves == []
    arr, moves = greedy_execution(search, search.start, {0: (5,)})  # disc 0 to disc 1's goal
    assert moves and moves[0].obj == 0


def test_level_grace_bounds_the_search_after_a_level_plan():
    # a 2-buffer instance: the first plan comes from the level queue; what follows can only
    # prove it optimal (here it does, given the work), so a short grace returns the same plan
    inst = generate_instance(10, 0.225, seed=11)
    short = solve_outcome(
        inst, planner="informed", params={"level_grace": 0.0}, time_limit=10, seed=0
    )
    long = solve_outcome(
        inst, planner="informed", params={"level_grace": 2.0}, time_limit=10, seed=0
    )
    for out in (short, long):
        assert out.plan.status == "solved" and out.report.valid
        assert out.report.buffers_used == 2
    assert short.result.stats["searches"] < long.result.stats["searches"]
    assert long.result.stats["exhausted"] and not short.result.stats["exhausted"]


def test_level_expansion_interleaves_super_nodes_by_rank_sum():
    # the level queue's tasks: after the root, level-1 super nodes are expanded side by side
    inst = generate_instance(18, 0.225, seed=10)
    problem = Problem(inst, sample_buffers(inst, 4, np.random.default_rng(0)))
    search = RoutedSearch(problem, problem.graph())
    engine = SuperNodeSearch(search, np.random.default_rng(0), InformedOptions(dive="off"))
    engine.run(Deadline.never())
    assert transfers_and_buffers(engine.best, search.n)[1] == 2
    # one node's every choice before the next node's first took thousands of local searches
    # here (the plan needs a clean buffer disc 8 cannot reach at the start)
    assert search.searches < 1000
    # more than one level-1 node had its choices listed before the plan was found
    assert engine.expansions > 3
    # every task key is (level key, tier, rank of the next choice, ...): ranks never fall
    # below the node's own rank
    for entry in engine.level_heap:
        assert entry[2] >= engine.node_rank[entry[-2]]


def test_routes_dive_shares_the_level_queues_steps():
    # dive = "routes" runs the same step() on its own queue (no rank keys there)
    inst = generate_instance(10, 0.225, seed=0)
    params = {"dive": "routes", "dive_after": 0}
    out = solve_outcome(inst, planner="informed", params=params, time_limit=10, seed=0)
    assert out.plan.status == "solved" and out.report.valid and out.report.solved
    assert out.report.buffers_used == 2


def test_dense_instances_are_handed_over_to_clearing_and_solved():
    """At density 0.3 the sampled buffers do not suffice; after its search budget the
    clearing planner takes over, and its plan goes through the checker like any other.
    The budget counts local searches, so the same seed gives the same plan."""
    inst = generate_instance(20, 0.3, seed=1)
    params = {"handover_after": 200}
    params["handover"] = "clearing"
    out = solve_outcome(inst, planner="informed", params=params, time_limit=40, seed=0)
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.plan.stats["handed_over"] == "clearing"
    assert out.plan.stats["searches"] == 200
    assert out.report.valid and out.report.solved
    again = solve_outcome(inst, planner="informed", params=params, time_limit=40, seed=0)
    assert [m.model_dump() for m in again.plan.moves] == [m.model_dump() for m in out.plan.moves]
    off = solve_outcome(
        inst, planner="informed", params={"handover_after": 0}, time_limit=2, seed=0
    )
    assert "handed_over" not in off.plan.stats


def test_dense_instances_are_handed_over_to_dense_at_once_when_three_must_park():
    """When the greedy lower bound proves three discs must park, the sampled buffers will not
    do: the dense planner takes over before any local search, and never says infeasible."""
    from rearrange.search.lower_bound import lower_bound

    inst = next(
        i
        for i in (generate_instance(16, 0.35, seed=s) for s in range(20))
        if lower_bound(i, time_limit=0).feedback >= 3
    )
    out = solve_outcome(inst, planner="informed", time_limit=40, seed=0)
    assert out.plan.stats["handed_over"] == "dense"
    assert "searches" not in out.plan.stats
    assert out.plan.status in ("solved", "timeout")
    if out.plan.status == "solved":
        assert out.report.valid and out.report.solved
