"""lower_bound: moved + minimum feedback vertex set never exceeds any plan's transfers."""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import combinations

import numpy as np
import pytest
from optimum_cases import chain, make, open_swap, ring

from rearrange import LowerBound, lower_bound
from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.pipeline import solve_outcome
from rearrange.search.lower_bound import dependency_graph, feedback_vertex_set

#: A time cap no test machine reaches on these small graphs (the solver needs milliseconds):
#: where a test asserts ``exact``, a loaded machine must not make it fail.
GENEROUS = 30.0


def triangle(cx: float = 6, cy: float = 6) -> tuple[list, list]:
    """Three discs whose goals each overlap both other starts: optimum 5 (two must park).

    The dependency graph is complete, so two disjoint cycles cannot be packed (packing 1)
    while two discs must be removed: the exact solver decides it.
    """
    side, out = 2.2, 1.0
    angles = [math.pi / 2 + 2 * math.pi * k / 3 for k in range(3)]
    reach = side / (2 * math.sqrt(3)) + out
    starts = [(cx + side / math.sqrt(3) * math.cos(a), cy + side / math.sqrt(3) * math.sin(a))
              for a in angles]  # fmt: skip
    goals = [(cx - reach * math.cos(a), cy - reach * math.sin(a)) for a in angles]
    return starts, goals


def triangles(k: int, spacing: float = 12.0) -> Instance:
    """``k`` copies of :func:`triangle` far apart in a square grid: optimum ``5k``."""
    cols = math.ceil(math.sqrt(k))
    starts, goals = [], []
    for t in range(k):
        s, g = triangle(6 + spacing * (t % cols), 6 + spacing * (t // cols))
        starts += s
        goals += g
    return make(spacing * cols, spacing * math.ceil(k / cols), starts, goals)


def shifted_grid(k: int, seed: int = 0) -> Instance:
    """``k x k`` starts 2.2 apart, goals on the grid shifted by half a step, shuffled.

    Every goal overlaps up to four starts: a dense random dependency graph, hard for the
    exact solver.
    """
    rng = np.random.default_rng(seed)
    step = 2.2
    starts = [(2 + step * i, 2 + step * j) for i in range(k) for j in range(k)]
    goals = [(x + step / 2, y + step / 2) for x, y in starts]
    goals = [goals[p] for p in rng.permutation(len(goals))]
    return make(6 + step * k, 6 + step * k, starts, goals)


def is_feedback_set(instance: Instance, removed: tuple[int, ...]) -> bool:
    """Whether the dependency graph without ``removed`` has a topological order."""
    moved, edges = dependency_graph(instance)
    alive = set(moved) - set(removed)
    indeg = dict.fromkeys(alive, 0)
    for _, j in ((i, j) for i, j in edges if i in alive and j in alive):
        indeg[j] += 1
    ready = [v for v, d in indeg.items() if d == 0]
    seen = 0
    while ready:
        u = ready.pop()
        seen += 1
        for i, j in edges:
            if i == u and j in alive:
                indeg[j] -= 1
                if indeg[j] == 0:
                    ready.append(j)
    return seen == len(alive)


# -------------------------------------------------------------------------- hand cases
@pytest.mark.parametrize(
    ("instance", "optimum"),
    [
        (open_swap(), 3),
        (ring(6), 7),
        (chain(1), 1),
        (chain(4), 4),
        (triangles(1), 5),
    ],
    ids=["open-swap", "ring-6", "chain-1", "chain-4", "triangle"],
)
def test_hand_cases_equal_the_optimum(instance: Instance, optimum: int) -> None:
    lb = lower_bound(instance, time_limit=GENEROUS)
    assert lb.value == optimum and lb.exact
    assert lb.value == lb.moved + lb.feedback and lb.moved == instance.n
    assert len(lb.feedback_set) == lb.feedback and is_feedback_set(instance, lb.feedback_set)
    best = solve_outcome(instance, planner="brute_force", time_limit=20, seed=0)
    assert best.plan.status == "solved" and best.report.transfers == optimum


def test_a_disc_already_at_its_goal_counts_zero() -> None:
    swap = open_swap()
    parked = make(20, 10, [*swap.starts, (15, 5)], [*swap.goals, (15, 5)])
    lb = lower_bound(parked)
    assert (lb.value, lb.moved, lb.feedback) == (3, 2, 1)
    alone = make(10, 10, [(5, 5)], [(5, 5)])
    assert lower_bound(alone).value == 0


def test_dependency_edges_point_from_goal_to_overlapped_start() -> None:
    moved, edges = dependency_graph(chain(3))
    assert moved == [0, 1, 2] and edges == [(0, 1), (1, 2)]
    assert dependency_graph(open_swap())[1] == [(0, 1), (1, 0)]


def test_touching_is_not_overlapping() -> None:
    # goal 0 touches start 1 (centres exactly 2r apart): no dependency, so no buffer
    touching = make(20, 10, [(3, 5), (9, 5)], [(7, 5), (3, 5)])
    assert dependency_graph(touching)[1] == [(1, 0)]
    assert lower_bound(touching).value == 2
    closer = make(20, 10, [(3, 5), (8.99, 5)], [(7, 5), (3, 5)])
    assert lower_bound(closer).value == 3


def test_independent_components_add_up() -> None:
    lb = lower_bound(triangles(4), time_limit=GENEROUS)
    assert (lb.value, lb.feedback, lb.exact) == (20, 8, True)
    assert len(lb.feedback_set) == 8 and is_feedback_set(triangles(4), lb.feedback_set)


# ---------------------------------------------------------------- against the optimum
CASES = [(n, d, s) for n in (2, 3, 4, 5) for d in (0.15, 0.25) for s in range(4)]


@pytest.mark.parametrize(("n", "density", "seed"), CASES)
def test_never_exceeds_the_brute_force_optimum(n: int, density: float, seed: int) -> None:
    inst = generate_instance(n, density, seed=seed)
    lb = lower_bound(inst, time_limit=GENEROUS)
    assert lb.exact and is_feedback_set(inst, lb.feedback_set)
    best = solve_outcome(inst, planner="brute_force", time_limit=20, seed=seed)
    if best.plan.status == "solved":  # optimal with <= 2 buffer visits: >= the true optimum
        assert best.report.solved and lb.value <= best.report.transfers
    else:
        assert best.plan.status == "infeasible"


def test_the_random_cases_include_tight_cycles() -> None:
    """The comparison above is not vacuous: some cases need a buffer and the bound says so."""
    tight = 0
    for n, density, seed in CASES:
        inst = generate_instance(n, density, seed=seed)
        tight += lower_bound(inst).feedback > 0
    assert tight >= 8


# ------------------------------------------------------------------- time cap, solver
def test_without_solver_time_the_greedy_bound_is_reported_as_not_exact() -> None:
    inst = triangles(4)
    quick = lower_bound(inst, time_limit=0)
    assert not quick.exact and (quick.value, quick.feedback) == (16, 4)  # one cycle each
    assert len(quick.feedback_set) == 8 and is_feedback_set(inst, quick.feedback_set)
    plan = solve_outcome(inst, planner="clearing", time_limit=60, seed=0)
    assert plan.plan.status == "solved" and plan.report.solved
    assert quick.value <= lower_bound(inst, time_limit=GENEROUS).value <= plan.report.transfers


@pytest.mark.parametrize("cap", [0.0, 1e-3, 0.05])
def test_a_tiny_cap_on_a_dense_instance_still_gives_a_valid_bound(cap: float) -> None:
    dense = generate_instance(40, 0.45, seed=1)
    full = lower_bound(dense, time_limit=GENEROUS)
    capped = lower_bound(dense, time_limit=cap)
    assert capped.value <= full.value and capped.moved == full.moved
    assert capped.feedback <= len(capped.feedback_set)
    assert is_feedback_set(dense, capped.feedback_set)
    if capped.exact:
        assert capped.value == full.value
    assert lower_bound(dense, time_limit=0).exact is False  # the greedy bounds differ here


def test_a_hard_graph_under_a_cap_keeps_a_valid_set_and_bound() -> None:
    grid = shifted_grid(8)
    lb = lower_bound(grid, time_limit=0.2)
    assert lb.moved == 64 and lb.feedback <= len(lb.feedback_set)
    assert is_feedback_set(grid, lb.feedback_set)
    assert lb.exact == (lb.feedback == len(lb.feedback_set))


def test_deterministic() -> None:
    inst = generate_instance(40, 0.45, seed=1)
    a, b = lower_bound(inst, time_limit=GENEROUS), lower_bound(inst, time_limit=GENEROUS)
    assert a.exact and replace(a, seconds=0.0) == replace(b, seconds=0.0)


def test_result_is_a_frozen_record_with_a_json_view() -> None:
    lb = lower_bound(open_swap())
    assert isinstance(lb, LowerBound)
    with pytest.raises(AttributeError):
        lb.value = 0  # type: ignore[misc]
    d = lb.as_dict()
    assert d["value"] == 3 and len(d["feedback_set"]) == 1 and d["exact"] is True


@pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan, "2"])
def test_bad_time_limit_is_refused(bad) -> None:
    with pytest.raises(ValueError, match="time_limit"):
        lower_bound(open_swap(), time_limit=bad)


# ------------------------------------------------------- the feedback vertex set alone
def acyclic_without(nodes: list[int], edges: list[tuple[int, int]], removed) -> bool:
    alive = set(nodes) - set(removed)
    kept = [(i, j) for i, j in edges if i in alive and j in alive]
    indeg = {v: sum(j == v for _, j in kept) for v in alive}
    ready = [v for v, d in indeg.items() if d == 0]
    seen = 0
    while ready:
        u = ready.pop()
        seen += 1
        for i, j in kept:
            if i == u:
                indeg[j] -= 1
                if indeg[j] == 0:
                    ready.append(j)
    return seen == len(alive)


def brute_force_fvs(nodes: list[int], edges: list[tuple[int, int]]) -> int:
    for size in range(len(nodes) + 1):
        if any(acyclic_without(nodes, edges, s) for s in combinations(nodes, size)):
            return size
    raise AssertionError("removing every vertex leaves no cycle")


def random_digraphs(count: int = 120) -> list[tuple[list[int], list[tuple[int, int]]]]:
    rng = np.random.default_rng(12)
    graphs = []
    for _ in range(count):
        n = int(rng.integers(1, 10))
        p = float(rng.choice([0.15, 0.3, 0.5, 0.7]))
        nodes = sorted(int(v) for v in rng.choice(40, size=n, replace=False))  # not 0..n-1
        edges = [(i, j) for i in nodes for j in nodes if rng.random() < (p / 4 if i == j else p)]
        graphs.append((nodes, edges))
    return graphs


def test_feedback_vertex_set_is_the_minimum_on_random_digraphs() -> None:
    solver_needed = 0
    for nodes, edges in random_digraphs():
        optimum = brute_force_fvs(nodes, edges)
        lower, found = feedback_vertex_set(nodes, edges, time_limit=GENEROUS)
        assert (lower, len(found)) == (optimum, optimum), (nodes, edges)
        assert acyclic_without(nodes, edges, found)
        quick_lower, quick = feedback_vertex_set(nodes, edges, time_limit=0)
        assert quick_lower <= optimum <= len(quick) and acyclic_without(nodes, edges, quick)
        solver_needed += quick_lower < len(quick)
    assert solver_needed >= 10  # the greedy bounds alone do not settle these: CP-SAT does
