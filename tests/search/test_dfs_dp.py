"""Tests of the DFS_DP core on abstract graphs (exact oracles) and on real instances."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pytest

from rearrange.deadline import Deadline
from rearrange.search.dfs_dp import MonotoneSearch


@dataclass
class FakeQuery:
    ok: bool
    walk: tuple[int, ...] | None
    touched: int
    blockers: int


class OptionGraph:
    """A stand-in region graph: each (src, dst) pair has a few walks given by their masks.

    ``cover[p]`` is the set of poses whose disc covers pose ``p``'s centre (one face per pose);
    every walk from ``a`` to ``b`` touches ``cover[a] | cover[b]`` plus its own extra poses.
    Walks are undirected, as in the region graph (the backward search relies on it).
    """

    def __init__(self, cover: list[int], options: dict[tuple[int, int], list[int]]) -> None:
        self.n_poses = len(cover)
        self.labels = list(cover)
        self.pose_face = list(range(len(cover)))
        self.options = options
        self.calls = 0

    def query(self, a: int, b: int, occupied: int) -> FakeQuery:
        assert not (occupied >> a) & 1, "occupied must not contain the moving disc"
        self.calls += 1
        base = self.labels[a] | self.labels[b]
        union = 0
        for extra in self.options.get((min(a, b), max(a, b)), []):  # walks are undirected
            t = base | extra
            union |= t
            if not t & occupied:
                return FakeQuery(True, (a, b), t, 0)
        return FakeQuery(False, None, 0, union & occupied)


def random_graph(rng: np.random.Generator, n: int, n_buffers: int = 0) -> OptionGraph:
    n_poses = 2 * n + n_buffers
    cover = [1 << p for p in range(n_poses)]

    def link(p: int, q: int) -> None:
        cover[p] |= 1 << q
        cover[q] |= 1 << p

    for i in range(n):
        for j in range(n):
            if i != j and rng.random() < 0.12:
                link(i, n + j)  # start i overlaps goal j
    for b in range(2 * n, n_poses):
        for p in range(n_poses):
            if p != b and rng.random() < 0.1:
                link(b, p)
    options: dict[tuple[int, int], list[int]] = {}
    for a in range(n_poses):
        for b in range(a + 1, n_poses):
            if rng.random() < 0.05:
                continue
            opts = []
            for _ in range(int(rng.integers(1, 4))):
                extra = 0
                for p in range(n_poses):
                    if rng.random() < 0.12:
                        extra |= 1 << p
                opts.append(extra & ~(1 << a) & ~(1 << b))
            options[(a, b)] = opts
    return OptionGraph(cover, options)


def oracle(graph: OptionGraph, cur: list[int], routes: dict[int, tuple[int, ...]], goals) -> bool:
    """Breadth-first search over every phase vector: is there a route-respecting plan?"""
    n = len(cur)
    rt = []
    for o in range(n):
        r = [cur[o]]
        for p in (*routes.get(o, ()), goals[o]):
            if p != r[-1]:
                r.append(p)
        rt.append(r)
    start = tuple(0 for _ in range(n))
    goal = tuple(len(r) - 1 for r in rt)
    seen = {start}
    frontier = [start]
    while frontier:
        nxt = []
        for ph in frontier:
            if ph == goal:
                return True
            occ = 0
            for o in range(n):
                occ |= 1 << rt[o][ph[o]]
            for o in range(n):
                if ph[o] == len(rt[o]) - 1:
                    continue
                a, b = rt[o][ph[o]], rt[o][ph[o] + 1]
                if graph.query(a, b, occ & ~(1 << a)).ok:
                    child = (*ph[:o], ph[o] + 1, *ph[o + 1 :])
                    if child not in seen:
                        seen.add(child)
                        nxt.append(child)
        frontier = nxt
    return False


def replay_ok(graph: OptionGraph, cur, routes, goals, moves) -> bool:
    """Moves follow the routes, every query succeeds, and everyone ends at the goal."""
    n = len(cur)
    pos = list(cur)
    todo = {o: [*routes.get(o, ()), goals[o]] for o in range(n)}
    for o in range(n):
        while todo[o] and todo[o][0] == pos[o]:
            todo[o].pop(0)
    for m in moves:
        if m.src != pos[m.obj] or not todo[m.obj] or todo[m.obj][0] != m.dst:
            return False
        occ = 0
        for o in range(n):
            if o != m.obj:
                occ |= 1 << pos[o]
        if not graph.query(m.src, m.dst, occ).ok:
            return False
        pos[m.obj] = m.dst
        todo[m.obj].pop(0)
        while todo[m.obj] and todo[m.obj][0] == pos[m.obj]:
            todo[m.obj].pop(0)
    return all(not t for t in todo.values()) and pos == list(goals)


@pytest.mark.parametrize("seed", range(60))
def test_pruned_and_plain_match_the_oracle(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 8))
    graph = random_graph(rng, n)
    goals = list(range(n, 2 * n))
    truth = oracle(graph, list(range(n)), {}, goals)
    for pruning, bidir in ((True, True), (True, False), (False, False), (False, True)):
        search = MonotoneSearch(graph, goals, pruning=pruning, bidirectional=bidir)
        search.dive = seed % 2 == 0  # half with the plain dive first, half the rules at once
        search.max_pair_cached = 1 + seed % 4  # the pairwise-test cache never changes an answer
        search.waiting_first = seed % 3 == 0  # nor does the move order
        res = search.search()
        assert res.status == ("solved" if truth else "exhausted"), (pruning, res.reason)
        if truth:
            assert replay_ok(graph, list(range(n)), {}, goals, res.moves)
            assert len(res.moves) == n


@pytest.mark.parametrize("seed", range(60))
def test_routes_and_arbitrary_arrangements_match_the_oracle(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(2, 7))
    n_buf = 3
    graph = random_graph(rng, n, n_buf)
    goals = list(range(n, 2 * n))
    # current arrangement: each object at its start, its goal, or a distinct buffer
    pool = list(range(2 * n, 2 * n + n_buf))
    cur = []
    for o in range(n):
        choice = rng.integers(0, 3)
        if choice == 2 and pool:
            cur.append(pool.pop())
        elif choice == 1:
            cur.append(goals[o])
        else:
            cur.append(o)
    free = [p for p in range(2 * n + n_buf) if p not in cur]
    k = int(rng.integers(0, 3))
    objs = rng.choice(n, size=min(k, n), replace=False)
    routes = {int(o): (int(rng.choice(free)),) for o in objs}
    truth = oracle(graph, cur, routes, goals)
    for pruning, bidir in ((True, True), (True, False), (False, False), (False, True)):
        search = MonotoneSearch(graph, goals, pruning=pruning, bidirectional=bidir)
        search.dive = seed % 2 == 0
        res = search.search(cur, routes)
        assert res.status == ("solved" if truth else "exhausted"), (pruning, res.reason)
        if truth:
            assert replay_ok(graph, cur, routes, goals, res.moves)


def test_reached_arrangements_come_with_valid_moves() -> None:
    rng = np.random.default_rng(7)
    graph = random_graph(rng, 6)
    goals = list(range(6, 12))
    res = MonotoneSearch(graph, goals, pruning=False).search()
    assert len(res) >= 1
    for arrangement, moves in res.reached():
        pos = list(range(6))
        for m in moves:
            occ = sum(1 << p for o, p in enumerate(pos) if o != m.obj)
            assert m.src == pos[m.obj] and m.dst == goals[m.obj]
            assert graph.query(m.src, m.dst, occ).ok
            pos[m.obj] = m.dst
        assert tuple(pos) == arrangement


def test_caches_answer_repeated_searches_without_new_queries() -> None:
    rng = np.random.default_rng(3)
    graph = random_graph(rng, 6)
    search = MonotoneSearch(graph, list(range(6, 12)))
    first = search.search()
    calls = graph.calls
    second = search.search()
    assert first.status == second.status
    assert graph.calls == calls  # every query answered from the path / blocker caches


def test_pairwise_test_cache_keeps_several_walks() -> None:
    # two walks from pose 0 to pose 1: one over pose 3, one over pose 4
    graph = OptionGraph([1 << p for p in range(5)], {(0, 1): [1 << 3, 1 << 4]})
    search = MonotoneSearch(graph, [1, 2])
    search.max_cached = 0  # only the pairwise cache may answer
    search.max_pair_cached = 2
    assert search.clear_pair(0, 1, 0, 2)[0] >> 3 & 1  # first walk, over pose 3
    assert search.clear_pair(0, 1, 1 << 3, 2)[0] >> 4 & 1  # pose 3 taken: the other walk
    calls = graph.calls
    assert search.clear_pair(0, 1, 1 << 4, 2)[0] >> 3 & 1  # both kept: no new query
    assert search.clear_pair(0, 1, 1 << 3, 2)[0] >> 4 & 1
    assert graph.calls == calls
    search.max_pair_cached = 1
    search.clear_pair(0, 1, 1 << 4, 3)
    search.clear_pair(0, 1, 1 << 3, 3)  # replaces the only slot of (0, 1, 3)
    calls = graph.calls
    search.clear_pair(0, 1, 1 << 4, 3)
    assert graph.calls == calls + 1


def test_precedence_cycle_is_a_proof_without_search() -> None:
    # goal of 0 covers start of 1 and goal of 1 covers start of 0: each must move first
    cover = [0b0001, 0b0010, 0b0100, 0b1000]
    cover[0] |= 1 << 3
    cover[3] |= 1 << 0
    cover[1] |= 1 << 2
    cover[2] |= 1 << 1
    graph = OptionGraph(cover, {(0, 2): [0], (1, 3): [0]})
    search = MonotoneSearch(graph, [2, 3])
    search.dive = False  # the plain dive would exhaust this tiny space first
    res = search.search()
    assert res.status == "exhausted"
    assert "precedence" in res.reason or "overlapping" in res.reason
    assert res.nodes == 0
    assert MonotoneSearch(graph, [2, 3], pruning=False).search().status == "exhausted"


def test_chain_order_is_found() -> None:
    # object i's goal is object i+1's start: the only order is n-1, ..., 1, 0
    n = 6
    cover = [1 << p for p in range(2 * n)]
    for i in range(n - 1):
        cover[n + i] |= 1 << (i + 1)
        cover[i + 1] |= 1 << (n + i)
    options = {(i, n + i): [0] for i in range(n)}
    graph = OptionGraph(cover, options)
    for pruning in (True, False):
        res = MonotoneSearch(graph, list(range(n, 2 * n)), pruning=pruning).search()
        assert res.status == "solved"
        assert [m.obj for m in res.moves] == list(range(n - 1, -1, -1))


def test_budget_and_timeout_are_reported() -> None:
    rng = np.random.default_rng(11)
    graph = random_graph(rng, 7)
    search = MonotoneSearch(graph, list(range(7, 14)), pruning=False)
    res = search.search(max_nodes=1)
    assert res.status in {"budget", "solved", "exhausted"}
    expired = Deadline(at=0.0)
    res = MonotoneSearch(graph, list(range(7, 14)), pruning=False).search(deadline=expired)
    assert res.status in {"timeout", "solved"}


def test_bad_arguments_are_refused() -> None:
    graph = OptionGraph([1, 2, 4, 8], {})
    search = MonotoneSearch(graph, [2, 3])
    with pytest.raises(ValueError, match="poses"):
        search.search([0])
    with pytest.raises(ValueError, match="share"):
        search.search([0, 0])
    with pytest.raises(ValueError, match="unknown object"):
        search.search(routes={5: (1,)})


def test_every_order_agrees_on_a_tiny_exhaustive_family() -> None:
    # all 2-object instances over a fixed option family: the three answers always agree
    for bits in itertools.product([0, 1], repeat=4):
        cover = [1 << p for p in range(4)]
        if bits[0]:
            cover[2] |= 1 << 1
            cover[1] |= 1 << 2
        if bits[1]:
            cover[3] |= 1 << 0
            cover[0] |= 1 << 3
        options = {(0, 2): [0 if not bits[2] else 1 << 3], (1, 3): [0 if not bits[3] else 1 << 2]}
        graph = OptionGraph(cover, options)
        truth = oracle(graph, [0, 1], {}, [2, 3])
        for pruning in (True, False):
            res = MonotoneSearch(graph, [2, 3], pruning=pruning).search()
            assert res.solved == truth


def test_backward_search_and_meeting_in_the_middle_are_sound() -> None:
    directions = set()
    for seed in range(150):
        rng = np.random.default_rng(7000 + seed)
        n = int(rng.integers(3, 9))
        graph = random_graph(rng, n)
        goals = list(range(n, 2 * n))
        truth = oracle(graph, list(range(n)), {}, goals)
        search = MonotoneSearch(graph, goals)
        search.dive = False
        search.backward_after = int(rng.integers(0, 3))  # start the backward side early
        res = search.search()
        assert res.status == ("solved" if truth else "exhausted")
        directions.add((res.status, res.stats["direction"]))
        if truth:
            assert replay_ok(graph, list(range(n)), {}, goals, res.moves)
    assert {("solved", "both"), ("exhausted", "backward")} <= directions


def sparse_graph(rng: np.random.Generator, n: int) -> OptionGraph:
    """Few forced precedences and many blocked walks: infeasibility shows late in the plan."""
    n_poses = 2 * n
    cover = [1 << p for p in range(n_poses)]
    for i in range(n):
        for j in range(n):
            if i != j and rng.random() < 0.02:
                cover[i] |= 1 << (n + j)
                cover[n + j] |= 1 << i
    options: dict[tuple[int, int], list[int]] = {}
    for a in range(n_poses):
        for b in range(a + 1, n_poses):
            opts = []
            for _ in range(int(rng.integers(1, 3))):
                extra = sum(1 << p for p in range(n_poses) if rng.random() < 0.1)
                opts.append(extra & ~(1 << a) & ~(1 << b))
            options[(a, b)] = opts
    return OptionGraph(cover, options)


@pytest.mark.parametrize("backward", [False, True])
def test_suffix_layers_only_prune_dead_states(backward: bool) -> None:
    # rule 7 on its own: every reachable state it calls dead has no plan (exact oracle);
    # backward: the prefix layers filtering the search from the goals to the starts
    pruned = 0
    for seed in range(40):
        rng = np.random.default_rng(3000 + seed)
        n = int(rng.integers(5, 9))
        graph = sparse_graph(rng, n)
        starts, goals = list(range(n)), list(range(n, 2 * n))
        if backward:
            starts, goals = goals, starts
        search = MonotoneSearch(graph, goals)
        search.max_layer = int(rng.integers(1, 60))  # stop deepening at various depths
        layers = search.layers(starts, goals, Deadline.never(), (1 << n) - 1)
        decided = None
        while layers.running and decided is None:
            decided = layers.step()
        truth = oracle(graph, starts, {}, goals)
        if decided is not None:  # the bounded search was the whole search the other way
            assert decided.status == ("solved" if truth else "exhausted")
            continue
        reached = MonotoneSearch(graph, goals, pruning=False).search(starts)
        for state in reached.states():
            if layers.dead(state):
                pruned += 1
                arrangement = [goals[o] if (state >> o) & 1 else starts[o] for o in range(n)]
                assert not oracle(graph, arrangement, {}, goals), (seed, state)
    assert pruned > 0  # the rule was exercised


def test_suffix_layers_keep_the_search_exact() -> None:
    fired = 0
    for seed in range(120):
        rng = np.random.default_rng(5000 + seed)
        n = int(rng.integers(6, 11))
        graph = sparse_graph(rng, n)
        goals = list(range(n, 2 * n))
        truth = oracle(graph, list(range(n)), {}, goals)
        search = MonotoneSearch(graph, goals)
        search.dive = False
        search.backward_after = 0  # start the bounded backward searches at once
        search.layer_slowdown = 1  # and at the pace of the searches they filter
        search.max_layer = int(rng.integers(1, 200))
        res = search.search()
        assert res.status == ("solved" if truth else "exhausted"), res.reason
        if truth:
            assert replay_ok(graph, list(range(n)), {}, goals, res.moves)
        fired += res.stats.get("suffix_pruned", 0) > 0
        plain = MonotoneSearch(graph, goals, pruning=False).search()
        assert plain.status == res.status
    assert fired > 0


def test_suffix_layers_leave_routed_and_budgeted_searches_alone() -> None:
    rng = np.random.default_rng(5)
    graph = random_graph(rng, 5, 2)
    search = MonotoneSearch(graph, list(range(5, 10)))
    search.dive = False
    routed = search.search(routes={0: (10,)})
    budgeted = search.search(max_nodes=10**6)
    assert "suffix_depth" not in routed.stats
    assert "suffix_depth" not in budgeted.stats


@pytest.mark.parametrize(("n", "density", "seed"), [(30, 0.2, 4), (40, 0.2, 13)])
def test_suffix_layers_agree_with_plain_dfs_dp_on_generated_instances(
    n: int, density: float, seed: int
) -> None:
    from rearrange.generation import generate_instance
    from rearrange.problem import Problem

    problem = Problem(generate_instance(n, density, seed=seed))
    graph = problem.graph()
    goals = [problem.goal_pose(i) for i in range(n)]
    search = MonotoneSearch(graph, goals)
    search.dive = False
    search.backward_after = 0
    search.layer_slowdown = 1
    res = search.search(problem.initial_arrangement(), deadline=Deadline.after(20))
    plain = MonotoneSearch(graph, goals, pruning=False).search(
        problem.initial_arrangement(), deadline=Deadline.after(20)
    )
    assert res.stats["suffix_pruned"] > 0  # instances picked because rule 7 prunes there
    assert res.status == plain.status != "timeout"
