"""Tests of find_path: every returned polyline is verified exactly, and its yes/no is compared
with the region graph's and with hand-made passages just wider / just narrower than a disc."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.check import check_moves
from rearrange.examples import load as load_example
from rearrange.generation import generate_instance
from rearrange.geometry.paths import find_path, finder
from rearrange.geometry.paths.mesh import funnel
from rearrange.geometry.region_graph import RegionGraph
from rearrange.instance import Instance
from rearrange.plan import PlanMove
from rearrange.realize import walk_guide


# ---------------------------------------------------------------------- exact verification
def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    """Exact (float) distance from point ``p`` to segment ``a -> b``."""
    d = b - a
    dd = float(d @ d)
    t = 0.0 if dd == 0 else min(1.0, max(0.0, float((p - a) @ d) / dd))
    return float(np.hypot(*(a + t * d - p)))


def assert_valid_path(
    inst: Instance, path: list[tuple[float, float]], start, goal, obstacles, slack: float = 0.0
) -> None:
    """Endpoints exact; every segment >= 2r - 1e-9 from every obstacle and inside the
    workspace at distance >= r - 1e-9 from its boundary (``slack``: what the endpoints
    themselves already lack, for endpoints placed within the instance tolerance)."""
    assert len(path) >= 2
    assert path[0] == (float(start[0]), float(start[1]))
    assert path[-1] == (float(goal[0]), float(goal[1]))
    pts = np.asarray(path, dtype=float)
    assert np.all(np.isfinite(pts))
    r = inst.radius
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    for a, b in itertools.pairwise(pts):
        for c in obs:
            d = segment_point_distance(a, b, c)
            assert d >= 2 * r - 1e-9 - slack, f"segment {a}->{b} passes {d} from {c}"
    ws = inst.workspace_polygon
    for a, b in itertools.pairwise(pts):
        seg = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
        d = ws.boundary.distance(seg)
        assert d >= r - 1e-9 - slack, f"segment {a}->{b} comes {d} from the walls"
        assert ws.covers(seg), f"segment {a}->{b} leaves the workspace"


def check_with_checker(inst: Instance, config: np.ndarray, i: int, path) -> None:
    """The project's exact checker agrees: replay the move from ``config``."""
    goals = config.copy()
    goals[i] = path[-1]
    sub = Instance.model_validate(
        {
            "workspace": inst.workspace.model_dump(),
            "radius": inst.radius,
            "starts": config.tolist(),
            "goals": goals.tolist(),
        }
    )
    rep = check_moves(sub, [PlanMove(object=i, path=path)])
    assert rep.valid and rep.solved, rep.summary()


def rect(width: float, height: float, r: float = 1.0, starts=None, goals=None) -> Instance:
    starts = starts if starts is not None else [[r, r]]
    goals = goals if goals is not None else starts
    return Instance.model_validate(
        {
            "workspace": {"width": width, "height": height},
            "radius": r,
            "starts": starts,
            "goals": goals,
        }
    )


def blocked_line(x: float, height: float, r: float, gap_at: float, gap: float) -> np.ndarray:
    """Obstacle centres along ``x`` that wall off the room except one passage of centre
    distance ``gap`` (the pair straddles ``y = gap_at``); all other neighbours overlap."""
    step = 3.0 * r  # < 4r: the 2r-discs overlap, no passage
    below = [gap_at - gap / 2]
    while below[-1] - 1.5 * r > r:  # until a 2r-disc covers the floor of the free space
        below.append(max(below[-1] - step, r))
    above = [gap_at + gap / 2]
    while above[-1] + 1.5 * r < height - r:
        above.append(min(above[-1] + step, height - r))
    ys = sorted(below + above)
    return np.array([[x, y] for y in ys])


# ---------------------------------------------------------------------- hand-made cases
def test_straight_line_when_clear():
    inst = rect(10, 10)
    path = find_path(inst, (2, 2), (8, 8), np.empty((0, 2)))
    assert path == [(2.0, 2.0), (8.0, 8.0)]


def test_start_equals_goal():
    inst = rect(10, 10)
    path = find_path(inst, (5, 5), (5, 5), [[1, 1]])
    assert path == [(5.0, 5.0), (5.0, 5.0)]


def test_detour_around_one_disc():
    inst = rect(20, 10)
    obs = np.array([[10.0, 5.0]])
    path = find_path(inst, (3, 5), (17, 5), obs)
    assert path is not None and len(path) > 2
    assert_valid_path(inst, path, (3, 5), (17, 5), obs)
    # short: at most a little longer than going round the 2r-disc
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    assert length < 14 + 2.5


@pytest.mark.parametrize("rel", [1e-3, 1e-2, 0.3])
def test_narrow_gap_between_discs_is_passable(rel):
    r = 1.0
    obs = blocked_line(10.0, 12.0, r, 6.3, 4 * r * (1 + rel))
    inst = rect(20, 12, r)
    path = find_path(inst, (3, 6), (17, 6), obs)
    assert path is not None
    assert_valid_path(inst, path, (3, 6), (17, 6), obs)


@pytest.mark.parametrize("rel", [-1e-7, -1e-3, -0.3])
def test_gap_narrower_than_a_disc_is_blocked(rel):
    r = 1.0
    obs = blocked_line(10.0, 12.0, r, 6.3, 4 * r * (1 + rel))
    inst = rect(20, 12, r)
    assert find_path(inst, (3, 6), (17, 6), obs) is None


def test_gap_of_exactly_one_disc():
    # centres exactly 4r apart: the disc can only squeeze through one point, touching both;
    # "no path" is right (the region graph says so) and so is a path that touches exactly
    r = 1.0
    obs = blocked_line(10.0, 12.0, r, 6.3, 4 * r)
    inst = rect(20, 12, r)
    path = find_path(inst, (3, 6), (17, 6), obs)
    if path is not None:
        assert_valid_path(inst, path, (3, 6), (17, 6), obs)


@pytest.mark.parametrize(("rel", "ok"), [(1e-3, True), (-1e-7, False)])
def test_gap_between_disc_and_wall(rel, ok):
    r = 1.0
    inst = rect(20, 12, r)
    # one disc near the floor, the others wall off the rest of the line x = 10
    low = r + 2 * r * (1 + rel)  # its 2r-disc leaves a gap of 2r * rel above y = r
    obs = [[10.0, low]]
    y = low + 3 * r
    while y < 12 - r:
        obs.append([10.0, y])
        y += 3 * r
    obs.append([10.0, 12 - r])
    obs = np.array(obs)
    path = find_path(inst, (3, 6), (17, 6), obs)
    assert (path is not None) == ok
    if ok:
        assert_valid_path(inst, path, (3, 6), (17, 6), obs)


def test_start_and_goal_touching_walls_and_discs():
    r = 1.0
    inst = rect(20, 10, r)
    start, goal = (r, r), (20 - r, 5.0)  # in a corner; against the right wall
    # touching discs: beside the start along the floor (a cusp: the start can only slide up
    # the wall), above the goal along the wall, and left of the goal (a cusp again)
    obs = np.array([[3 * r, r], [20 - r, 5 + 2 * r], [20 - 3 * r, 5.0]])
    path = find_path(inst, start, goal, obs)
    assert path is not None
    assert_valid_path(inst, path, start, goal, obs)
    back = find_path(inst, goal, start, obs)
    assert back is not None
    assert_valid_path(inst, back, goal, start, obs)


def test_touching_a_wall_only():
    r = 1.0
    inst = rect(20, 10, r)
    obs = np.array([[10.0, 5.0]])
    for start, goal in [((r, 5.0), (20 - r, 5.0)), ((10.0, r), (10.0, 10 - r))]:
        path = find_path(inst, start, goal, obs)
        assert path is not None and len(path) > 2
        assert_valid_path(inst, path, start, goal, obs)


def test_start_wedged_between_two_touching_discs():
    r = 1.0
    inst = rect(20, 20, r)
    start = (10.0, 10.0)
    obs = np.array([[10.0 + 2 * r, 10.0], [10.0, 10.0 + 2 * r]])  # both exactly touching
    path = find_path(inst, start, (3.0, 3.0), obs)
    assert path is not None
    assert_valid_path(inst, path, start, (3.0, 3.0), obs)
    path = find_path(inst, start, (17.0, 17.0), obs)
    assert path is not None
    assert_valid_path(inst, path, start, (17.0, 17.0), obs)


def test_discs_touching_each_other_block():
    r = 1.0
    inst = rect(20, 8, r)
    # a column of discs exactly 2r apart from wall to wall: their 2r-discs overlap
    obs = np.array([[10.0, y] for y in np.arange(r, 8, 2 * r)])
    assert find_path(inst, (3, 4), (17, 4), obs) is None
    assert find_path(inst, (3, 4), (5, 2), obs) is not None


def test_colliding_start_has_no_path():
    inst = rect(10, 10)
    assert find_path(inst, (5, 5), (8, 8), [[6, 5]]) is None
    assert find_path(inst, (2, 2), (5, 5), [[6, 5]]) is None  # goal collides


def test_corridor_exactly_one_disc_wide():
    r = 1.0
    inst = rect(10, 2 * r, r, starts=[[2, 1]])
    assert inst.free_space.area == 0
    path = find_path(inst, (2, 1), (8, 1), np.empty((0, 2)))
    assert path == [(2.0, 1.0), (8.0, 1.0)]
    assert find_path(inst, (2, 1), (8, 1), [[5, 1]]) is None


def test_l_shaped_room_with_post():
    inst = load_example("l-with-post")
    s0, s1 = np.array(inst.starts)
    g0, g1 = np.array(inst.goals)
    # object 1 first (object 0 stays at its start), then object 0 round the corner
    p1 = find_path(inst, s1, g1, [s0])
    assert p1 is not None
    assert_valid_path(inst, p1, s1, g1, [s0])
    p0 = find_path(inst, s0, g0, [g1])
    assert p0 is not None
    assert_valid_path(inst, p0, s0, g0, [g1])
    config = np.array([s0, s1])
    check_with_checker(inst, config, 1, p1)


def test_disc_touching_a_polygon_wall():
    # polygon walls are eroded exactly: a touching disc's centre is on the free space's edge
    r = 1.0
    inst = Instance.model_validate(
        {
            "workspace": {
                "polygon": [[0, 0], [10, 0], [10, 10], [0, 10]],
                "holes": [[[4, 4], [6, 4], [6, 6], [4, 6]]],
            },
            "radius": r,
            "starts": [[r, 5.0]],
            "goals": [[5.0, 6 + r]],
        }
    )
    start, goal = (r, 5.0), (5.0, 6 + r)  # against the outer wall; on top of the post
    assert inst.free_space.distance(shapely.Point(start)) <= 1e-12
    path = find_path(inst, start, goal, np.empty((0, 2)))
    assert path is not None
    assert_valid_path(inst, path, start, goal, [])
    # round the post to the other side
    path = find_path(inst, start, (9.0, 5.0), [[5.0, 2.0]])
    assert path is not None
    assert_valid_path(inst, path, start, (9.0, 5.0), [[5.0, 2.0]])


def test_goal_in_a_closed_pocket():
    r = 1.0
    inst = rect(30, 30, r)
    ring = np.array(
        [
            [15 + 3 * r * math.cos(a), 15 + 3 * r * math.sin(a)]
            for a in np.linspace(0, 2 * math.pi, 9)[:-1]
        ]
    )  # 8 discs round (15, 15)
    assert find_path(inst, (3, 3), (15, 15), ring) is None
    assert find_path(inst, (15, 15), (3, 3), ring) is None


def test_bad_arguments_raise():
    inst = rect(10, 10)
    with pytest.raises(ValueError, match="start_xy"):
        find_path(inst, (math.nan, 1), (2, 2), [])
    with pytest.raises(ValueError, match="obstacles"):
        find_path(inst, (2, 2), (3, 3), [[math.inf, 0]])


def test_funnel_pulls_the_string_tight():
    # a channel of two triangles sharing the edge (1, -1)-(1, 1): the straight line wins
    portals = [((0.0, 0.0), (0.0, 0.0)), ((1.0, 1.0), (1.0, -1.0)), ((2.0, 0.0), (2.0, 0.0))]
    assert funnel(portals) == [(0.0, 0.0), (2.0, 0.0)]
    # a portal forcing a bend at its left end (1, -0.5)
    portals = [((0.0, 0.0), (0.0, 0.0)), ((1.0, -0.5), (1.0, -2.0)), ((2.0, 0.0), (2.0, 0.0))]
    assert funnel(portals) == [(0.0, 0.0), (1.0, -0.5), (2.0, 0.0)]


# ---------------------------------------------------------------------- random instances
def random_moves(inst: Instance, rng: np.random.Generator, count: int):
    """Random plan-like moves: discs at starts or goals, one moves to its other pose."""
    n = inst.n
    S, G = np.asarray(inst.starts), np.asarray(inst.goals)
    for _ in range(count):
        # from the starts, move random discs onto their goals where those are free
        config, at_goal = S.copy(), np.zeros(n, dtype=bool)
        share = rng.random()
        for j in rng.permutation(n):
            if rng.random() < share:
                others = np.delete(config, j, axis=0)
                if np.hypot(*(others - G[j]).T).min(initial=np.inf) >= 2 * inst.radius:
                    config[j], at_goal[j] = G[j], True
        # mostly a disc whose other pose is free (the moves a plan makes), sometimes any disc
        other = np.where(at_goal[:, None], S, G)
        d2 = ((other[:, None, :] - config[None, :, :]) ** 2).sum(axis=2)
        np.fill_diagonal(d2, np.inf)
        free = np.flatnonzero(d2.min(axis=1) >= (2 * inst.radius) ** 2)
        pick = free if len(free) and rng.random() < 0.8 else np.arange(n)
        i = int(rng.choice(pick))
        dst = other[i]
        yield config, i, dst, at_goal


@pytest.mark.parametrize(
    ("n", "density", "seeds", "per_seed"),
    [(10, 0.1, 6, 15), (10, 0.3, 6, 15), (30, 0.2, 4, 15), (50, 0.3, 2, 15), (100, 0.3, 2, 40)],
)
def test_random_moves_are_valid(n, density, seeds, per_seed):
    found = 0
    for seed in range(seeds):
        inst = generate_instance(n, density, seed=seed)
        rng = np.random.default_rng(1000 + seed)
        for config, i, dst, _ in random_moves(inst, rng, per_seed):
            obs = np.delete(config, i, axis=0)
            path = find_path(inst, config[i], dst, obs)
            if np.hypot(*(obs - dst).T).min() < 2 * inst.radius:
                assert path is None  # the destination is taken
                continue
            if path is None:
                continue
            found += 1
            assert_valid_path(inst, path, config[i], dst, obs)
            check_with_checker(inst, config, i, path)
    assert found > 0


@pytest.mark.parametrize(("n", "density", "seeds"), [(20, 0.1, 3), (30, 0.2, 3), (60, 0.3, 2)])
def test_agrees_with_region_graph(n, density, seeds):
    """Graph yes implies path yes; path yes with graph no only for gaps < 6e-4 r (rare)."""
    counts = {"yes/yes": 0, "no/no": 0, "graph only": 0, "path only": 0}
    for seed in range(seeds):
        inst = generate_instance(n, density, seed=seed)
        poses = inst.poses()
        graph = RegionGraph.build(inst.free_space, poses, inst.radius)
        rng = np.random.default_rng(seed)
        for config, i, dst, at_goal in random_moves(inst, rng, 40):
            src_pose = n + i if at_goal[i] else i
            dst_pose = i if at_goal[i] else n + i
            occupied = 0
            for j in range(n):
                if j != i:
                    occupied |= 1 << (n + j if at_goal[j] else j)
            q = graph.query(src_pose, dst_pose, occupied)
            graph_ok = q.ok
            obs = np.delete(config, i, axis=0)
            path = find_path(inst, config[i], dst, obs)
            if path is not None:
                assert_valid_path(inst, path, config[i], dst, obs)
            if graph_ok:  # guided by the walk (as realize_moves does): found too, and valid
                guided = find_path(
                    inst, config[i], dst, obs, guide=walk_guide(graph, q.walk, poses)
                )
                assert guided is not None
                assert_valid_path(inst, guided, config[i], dst, obs)
            key = {
                (True, True): "yes/yes",
                (False, False): "no/no",
                (True, False): "graph only",
                (False, True): "path only",
            }[(graph_ok, path is not None)]
            counts[key] += 1
    assert counts["graph only"] == 0, counts
    assert counts["path only"] <= 0.01 * sum(counts.values()), counts
    assert counts["yes/yes"] > 0 and counts["no/no"] > 0, counts


# ---------------------------------------------------------------------- property test
@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(0, 12),
    touching=st.booleans(),
)
def test_property_small_rooms(seed, k, touching):
    """Random small rooms: any path returned is exactly valid; a clear room always has one."""
    rng = np.random.default_rng(seed)
    r = 1.0
    w, h = rng.uniform(6, 14, size=2)
    inst = rect(float(w), float(h), r)
    lo, hi = np.array([r, r]), np.array([w - r, h - r])
    start, goal = rng.uniform(lo, hi), rng.uniform(lo, hi)
    obs = rng.uniform(lo, hi, size=(k, 2))
    if touching and k:  # put the first obstacle exactly 2r from the start
        a = rng.uniform(0, 2 * math.pi)
        obs[0] = start + 2 * r * np.array([math.cos(a), math.sin(a)])
    keep = (np.hypot(*(obs - start).T) >= 2 * r) & (np.hypot(*(obs - goal).T) >= 2 * r)
    obs = obs[keep]
    path = find_path(inst, start, goal, obs)
    if path is not None:
        assert_valid_path(inst, path, start, goal, obs)
    elif len(obs) == 0:
        pytest.fail("an empty room must have a path")


@pytest.mark.parametrize(
    "pts",
    [
        [(0, 0), (10, 0)],
        [(0, 0), (10, 0), (0, 0), (0, 10)],  # turns back on itself
        [(0, 0), (10, 0), (10.5, 0.1), (0, 0.2)],  # a sharp spike
    ],
)
def test_corridor_holds_the_true_buffer(pts):
    line = np.asarray(pts, dtype=float)
    exact = shapely.buffer(shapely.LineString(line), 1.0, quad_segs=256)
    assert exact.difference(finder._corridor(line, 1.0)).area < 1e-12


def test_guide_is_only_a_hint():
    r = 1.0
    inst = rect(20, 12, r)
    obs = blocked_line(10.0, 12.0, r, 6.3, 4 * r * (1 + 1e-2))
    good = [(10.0, 6.3)]  # through the gap
    bad = [(10.0, 11.0), (15.0, 1.0)]  # over a wall of discs and through a corner
    for guide in (good, bad, np.empty((0, 2))):
        path = find_path(inst, (3, 6), (17, 6), obs, guide=guide)
        assert path is not None
        assert_valid_path(inst, path, (3, 6), (17, 6), obs)
    blocked = blocked_line(10.0, 12.0, r, 6.3, 4 * r * (1 - 1e-3))
    assert find_path(inst, (3, 6), (17, 6), blocked, guide=good) is None


def test_long_detour_beyond_every_corridor():
    # a wall of overlapping discs across the room with one gap at the far end: the path has
    # to leave every corridor round the straight line (the whole-space stages find it)
    r = 1.0
    inst = rect(60, 40, r)
    wall = np.array([[30.0, y] for y in np.arange(r, 40 - 8 * r, 3 * r)])
    start, goal = (27.0, 5.0), (33.0, 5.0)
    path = find_path(inst, start, goal, wall)
    assert path is not None
    assert_valid_path(inst, path, start, goal, wall)
    assert max(y for _, y in path) >= wall[:, 1].max() + 2 * r - 1e-9  # round the end
    closed = np.array([[30.0, y] for y in [*np.arange(r, 40 - r, 3 * r), 40 - r]])  # no gap
    assert find_path(inst, start, goal, closed) is None


@pytest.mark.parametrize("scale", [1e-3, 1e4])
def test_scale_invariance(scale):
    r = 1.0 * scale
    inst = rect(20 * scale, 12 * scale, r)
    obs = blocked_line(10.0 * scale, 12.0 * scale, r, 6.3 * scale, 4 * r * (1 + 1e-3))
    start, goal = (3 * scale, 6 * scale), (17 * scale, 6 * scale)
    path = find_path(inst, start, goal, obs)
    assert path is not None
    pts = np.asarray(path)
    d = finder._point_segment_distances(obs, pts[:-1], pts[1:]).min()
    assert d >= 2 * r * (1 - 1e-12)
    blocked = blocked_line(10.0 * scale, 12.0 * scale, r, 6.3 * scale, 4 * r * (1 - 1e-7))
    assert find_path(inst, start, goal, blocked) is None


def test_endpoints_overlapping_within_the_tolerance():
    # instances accept discs up to `tolerance` closer than 2r; such a start still moves
    inst = rect(1000, 1000, 30.0)
    tol = inst.tolerance
    obs = np.array([[500.0, 500.0], [700.0, 300.0]])
    start = (500.0 + 60.0 - 0.5 * tol, 500.0)  # 0.5 tol too close to the first obstacle
    goal = (700.0, 300.0 + 60.0 - 0.5 * tol)  # and the goal to the second
    path = find_path(inst, start, goal, obs)
    assert path is not None
    assert_valid_path(inst, path, start, goal, obs, slack=tol)
    assert find_path(inst, (500.0 + 60.0 - 2 * tol, 500.0), goal, obs) is None  # beyond it
