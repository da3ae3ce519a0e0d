"""The dense search on discs of different sizes: every part asks the mover's own graph.

Hand-made corridors (``tests/planners/mixed_cases.py`` and the two alcoves below) make the
answers easy to read: which disc passes a gap, which alcove holds which disc.  Every plan is
replayed exactly on the plan's problem (one region graph per radius, each spot with the
radius of the disc parked on it) and passes the exact checker.
"""

from __future__ import annotations

import numpy as np
import pytest
from mixed_cases import big_first, gap, mixed_instance

from rearrange.check import check_plan
from rearrange.deadline import Deadline
from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.plan import Plan
from rearrange.problem import Move
from rearrange.radius_graphs import RadiusGraphs
from rearrange.realize import realize_moves
from rearrange.search.clearing_radii import SpotsProblem, step_graphs
from rearrange.search.dense import DenseOptions, dense_plan
from rearrange.search.dense.attempt import Attempt
from rearrange.search.dense.bridge import bridge
from rearrange.search.dense.driver import default_spots
from rearrange.search.dense.order import walk_dependencies
from rearrange.search.dense.polish import polish_moves
from rearrange.search.dense.spots import SpotMaker
from rearrange.search.shorten import replay_ok

#: A corridor [0, 24] x [0, 4] with a narrow alcove [5, 7.4] x [4, 7] (discs up to radius 1.2).
NARROW_ONLY = [[0, 0], [24, 0], [24, 4], [7.4, 4], [7.4, 7], [5, 7], [5, 4], [0, 4]]
#: A corridor [5, 24] x [0, 4], a narrow alcove flush with its left end, a wide one [14, 18].
NARROW_AND_WIDE = [
    [5, 0], [24, 0], [24, 4], [18, 4], [18, 7], [14, 7], [14, 4], [7.4, 4], [7.4, 7], [5, 7],
]  # fmt: skip


def small_must_park() -> Instance:
    """The small disc 0 (radius 1) blocks the corridor the big disc 1 (radius 1.4) crosses;
    the only place off its way is the narrow alcove, which holds the small disc only."""
    return mixed_instance(NARROW_ONLY, [1.0, 1.4], [[11, 1], [22, 2]], [[11.3, 1], [2, 2]])


def big_must_park() -> Instance:
    """The big disc 1 (radius 1.4) blocks the corridor disc 0 (radius 1) crosses; it fits
    only in the wide alcove (the narrow one is 2.4 wide)."""
    starts, goals = [[6.2, 2], [11, 1.4]], [[22, 2], [11.3, 1.4]]
    return mixed_instance(NARROW_AND_WIDE, [1.0, 1.4], starts, goals)


def _plan(inst: Instance, seed: int = 0, **opts):
    found = dense_plan(inst, Deadline.never(), np.random.default_rng(seed), DenseOptions(**opts))
    assert found.moves is not None, found.message
    return found


def _assert_exact(inst: Instance, found) -> None:
    """The plan replays on its problem's radius graphs, and its paths pass the checker."""
    problem = found.problem
    graphs = problem.graph()
    assert isinstance(graphs, RadiusGraphs)
    assert replay_ok(graphs, problem.initial_arrangement(), found.moves, Deadline.never())
    moves = realize_moves(problem, found.moves)
    plan = Plan(instance=inst, planner="dense", status="solved", moves=moves)
    report = check_plan(plan)
    assert report.valid and report.solved, report.summary()


def _parks(found, obj: int) -> list[tuple[np.ndarray, float]]:
    """Where disc ``obj`` parks (off its start and goal), with that pose's obstacle radius."""
    problem, n = found.problem, found.problem.n
    return [
        (problem.poses[m.dst], float(problem.pose_radii[m.dst]))
        for m in found.moves
        if m.obj == obj and m.dst >= 2 * n
    ]


def test_walk_dependencies_use_both_radii() -> None:
    """A small disc's walk passes the disc standing below the gap, a big disc's enters it."""
    for r, blocked in ((0.8, set()), (1.4, {1})):
        inst = gap(r)
        starts = np.asarray(inst.starts, float)
        graphs = step_graphs(inst, starts, np.empty((0, 2)))
        deps = walk_dependencies(graphs, 2, [0, 1], Deadline.never())
        assert deps.starts_on_walk[0] == blocked
        assert deps.on_goal[1] == set()  # disc 1's goal overlaps only its own start


def test_spot_maker_keeps_each_pair_apart_by_both_radii() -> None:
    radii = np.array([0.5, 2.0])
    inst = generate_instance(2, 0.01, seed=0)  # only for a free space
    maker = SpotMaker(inst.free_space, 0.5, 8, radii, inst.free_space_for)
    centres = np.array([[0.0, 0.0], [10.0, 0.0]])
    assert maker.clear((1.2, 0.0), centres)  # far enough from the small disc
    assert maker.clear((7.0, 0.0), centres, 0.5)  # 3 > 0.5 + 2 from the big one
    # inside exactly one circle (the big disc's, 2.5 + 2.5) but not on it: allowed
    assert maker.clear((7.0, 0.0), centres, 2.5)
    assert not maker.clear((1.2, 0.0), np.array([[0.0, 0.0], [2.5, 0.0]]), 1.0)


def test_default_spots_use_the_covered_area() -> None:
    dense = generate_instance(20, 0.35, seed=0, radii_spread=(0.5, 1.5))
    sparse = generate_instance(20, 0.2, seed=0, radii_spread=(0.5, 1.5))
    assert default_spots(dense) == 60 and default_spots(sparse) == 24


def test_big_disc_parks_only_in_the_wide_alcove() -> None:
    found = _plan(big_must_park())
    parks = _parks(found, 1)
    assert parks and all(14 < x < 18 and y > 4 for (x, y), _ in parks)
    assert all(rho == 1.4 for _, rho in parks)  # the spot counts with the big disc's radius
    _assert_exact(big_must_park(), found)


def test_small_disc_parks_in_the_narrow_alcove_only_it_fits() -> None:
    found = _plan(small_must_park())
    parks = _parks(found, 0)
    assert parks and all(5 < x < 7.4 and y > 4 for (x, y), _ in parks)
    assert all(rho == 1.0 for _, rho in parks)
    assert not _parks(found, 1)  # the big disc goes straight home
    _assert_exact(small_must_park(), found)


@pytest.mark.parametrize(("r", "moves"), [(0.8, 2), (1.4, 3)])
def test_a_small_disc_passes_the_gap_a_big_one_parks_for(r: float, moves: int) -> None:
    found = _plan(gap(r))
    assert len(found.moves) == moves  # monotone for the small disc, one park for the big
    _assert_exact(gap(r), found)


def test_only_big_first_works() -> None:
    found = _plan(big_first())
    assert [m.obj for m in found.moves] == [1, 0]
    _assert_exact(big_first(), found)


@pytest.mark.parametrize("backward", [False, True])
def test_both_directions_give_exact_plans(backward: bool) -> None:
    inst = generate_instance(8, 0.3, seed=2, radii_spread=(0.5, 1.5))
    found = _plan(inst, backward=backward, attempts=0)
    _assert_exact(inst, found)


def test_an_attempt_records_one_spot_per_parked_disc() -> None:
    inst = generate_instance(10, 0.3, seed=1, radii_spread=(0.5, 1.5))
    n = inst.n
    starts = np.asarray(inst.starts, float)
    graphs = step_graphs(inst, starts, np.empty((0, 2)))
    deps = walk_dependencies(graphs, n, list(range(n)), Deadline.never())
    attempt = Attempt(inst, deps, graphs, np.random.default_rng(0), Deadline.after(60), 24)
    res = attempt.run(list(range(n)))
    assert res is not None and len(res.owners) == len(res.spots)
    for s in res.steps:  # every disc parked on a spot is that spot's owner
        if s.dst[0] == "b":
            assert res.owners[s.dst[1]] == s.obj
    problem = SpotsProblem(inst, res.spots, res.owners)
    first = 2 * n
    rho = problem.pose_radii[first : first + len(res.spots)]
    assert np.array_equal(rho, problem.disc_radii[res.owners])


def test_the_bridge_asks_each_movers_graph() -> None:
    """Big disc 0 must get past disc 1: the bridge parks disc 1 in the alcove spot."""
    inst = gap(1.4)
    spot = np.array([[10.0, 5.2]])
    graphs = step_graphs(inst, np.asarray(inst.starts, float), spot)
    moves = bridge(graphs, (0, 1), (2, 3), 1 << 4, np.random.default_rng(0), Deadline.never())
    assert moves is not None
    at = [0, 1]
    for d, src, dst in moves:
        occupied = sum(1 << p for j, p in enumerate(at) if j != d)
        assert at[d] == src and graphs.query(src, dst, occupied, d).ok
        at[d] = dst
    assert at == [2, 3] and any(d == 1 and dst == 4 for d, _, dst in moves)


def test_polish_collapses_a_detour_in_the_movers_graph() -> None:
    """A plan of the big gap case with a needless extra park: polishing drops it."""
    found = _plan(gap(1.4))
    problem = found.problem
    graphs = problem.graph()
    # disc 1 first goes to its goal and back, then the found plan
    detour = [Move(1, 1, 3), Move(1, 3, 1), *found.moves]
    start = problem.initial_arrangement()
    assert replay_ok(graphs, list(start), detour, Deadline.never())
    polished = polish_moves(graphs, start, detour, Deadline.never())
    assert len(polished) == 3 and any(m.obj == 1 and m.dst >= 4 for m in polished)
    assert replay_ok(graphs, list(start), polished, Deadline.never())


def test_same_seed_same_plan() -> None:
    inst = generate_instance(10, 0.25, seed=4, radii_spread=(0.5, 1.5))
    a, b = _plan(inst, seed=7), _plan(inst, seed=7)
    assert a.moves == b.moves
    assert np.array_equal(a.problem.poses, b.problem.poses)
