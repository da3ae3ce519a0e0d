"""Region graphs for discs of different sizes: exact reference, invariants, degeneracies.

A moving disc of radius ``r`` meets the disc of radius ``r_p`` standing at pose ``p`` when its
centre comes closer than ``r + r_p``; the reference is shapely's free space minus those
obstacle discs, grown a little (inside the graph's inflation: sound) or a lot (beyond it:
tight), and the connectivity of the part holding the two centres.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon, box

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.generation import generate_instance
from rearrange.geometry.region_graph import INFLATION, RegionGraph
from rearrange.geometry.region_graph.constants import ROTATION

QUAD_SEGS = 256
#: the inradius of a regular polygon circumscribing the unit circle with ``4 QUAD_SEGS`` sides
CIRCUMSCRIBE = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))


def obstacle_polygons(poses, r, pose_radii, occupied, grow):
    """Polygons holding the obstacle discs of ``occupied``, radius ``(r + r_q)(1 + grow)``."""
    occ = [q for q in range(len(poses)) if occupied >> q & 1]
    rad = [(r + pose_radii[q]) * (1 + grow) * CIRCUMSCRIBE for q in occ]
    pts = [Point(*poses[q]) for q in occ]
    return [p.buffer(rq, quad_segs=QUAD_SEGS) for p, rq in zip(pts, rad, strict=True)]


def reference_connected(free, poses, r, pose_radii, src, dst, occupied, grow) -> bool:
    """Do the centres of ``src`` and ``dst`` lie in one part of the free space minus the
    grown obstacle discs?  (Circumscribing polygons: every disc lies inside its polygon, and
    the polygon within ``2e-5`` of the radius of its disc.)"""
    obs = obstacle_polygons(poses, r, pose_radii, occupied, grow)
    space = free.difference(shapely.union_all(obs)) if obs else free
    a, b = Point(*poses[src]), Point(*poses[dst])
    for part in getattr(space, "geoms", [space]):
        if part.intersects(a):
            return part.intersects(b)
    return False


def covered(poses, r, pose_radii, p, occupied, grow) -> bool:
    """Is pose ``p``'s centre within ``(r + r_q)(1 + grow)`` of an occupied pose ``q``?"""
    return any(
        occupied >> q & 1 and math.dist(poses[p], poses[q]) < (r + pose_radii[q]) * (1 + grow)
        for q in range(len(poses))
    )


def check_query_against_reference(g, free, poses, r, pose_radii, src, dst, occupied) -> bool:
    """Sound: an allowed walk keeps ``INFLATION`` from every disc, so the obstacles grown by
    half of it still let the centres connect.  Tight: when the obstacles grown by three
    times ``INFLATION`` let them connect, the graph allows it.  Returns whether the sound
    side was checked (it is not when an end stands within the inflation of a disc, where
    touching discs are the graph's business and the hand tests')."""
    ok = g.query(src, dst, occupied).ok
    if not ok:
        assert not reference_connected(
            free, poses, r, pose_radii, src, dst, occupied, 3 * INFLATION
        ), ("closed a real passage", src, dst, occupied)
        return True
    if any(covered(poses, r, pose_radii, e, occupied, INFLATION) for e in (src, dst)):
        return False
    assert reference_connected(free, poses, r, pose_radii, src, dst, occupied, INFLATION / 2), (
        "opened a false passage",
        src,
        dst,
        occupied,
    )
    return True


def circle_groups(poses, pose_radii, merged: tuple[int, ...] = ()) -> set[int]:
    """Masks of poses sharing one circle: the same centre and the same radius (and the
    ``merged`` masks, poses made to share one)."""
    groups = set(merged)
    for p in range(len(poses)):
        d = np.hypot(*(poses - poses[p]).T)
        same = (d < 1e-9) & (np.asarray(pose_radii) == pose_radii[p])
        groups.add(sum(1 << int(q) for q in np.flatnonzero(same)))
    return groups


def check_invariants(g: RegionGraph, free: Polygon, poses, pose_radii, merged=()) -> None:
    groups = circle_groups(poses, pose_radii, merged)
    for a in range(g.n_faces):
        for b in g.neighbors[a]:
            assert a in g.neighbors[b]
            assert g.labels[a] ^ g.labels[b] in groups, "labels must differ by one circle"
    for p in range(len(poses)):
        if free.buffer(-1e-9 * g.radius).contains(Point(*poses[p])):
            f = g.pose_face[p]
            assert f >= 0
            assert g.labels[f] >> p & 1, "a pose's centre lies inside its own circle"
    v, e, f, k = g.euler_counts()
    assert v - e + f == 1 + k


def check_exact_labels(g: RegionGraph, poses, pose_radii) -> None:
    """Away from the circles, a face's label is the exact set of circles holding its point."""
    big = (g.radius + np.asarray(pose_radii)) * (1 + INFLATION)
    for f in range(g.n_faces):
        poly = g.face_polygon(f)
        if poly.is_empty or poly.area < 1e-6 * g.radius**2:
            continue
        x, y = g.face_point(f)
        d = np.hypot(poses[:, 0] - x, poses[:, 1] - y)
        if np.any(np.abs(d - big) < big * (1 - math.cos(1 / 48)) * 1.01):
            continue  # the sampled arcs cut that far into the circles (see test_region_graph)
        assert g.labels[f] == sum(1 << int(i) for i in np.flatnonzero(d < big))


def mixed_case(seed: int, spread: tuple[float, float], mover: str, n: int = 12):
    """A mixed-radius instance's poses for its smallest or largest disc, plus buffers made to
    hit the degeneracies: obstacle circles nearly tangent (outside and nested inside each
    other), concentric, one tangent to a wall, a pose on the wall, a pose touching a disc."""
    inst = generate_instance(n, 0.2, seed=seed, radii_spread=spread)
    radii = np.asarray(inst.radii)
    m = int(np.argmin(radii) if mover == "small" else np.argmax(radii))
    r = float(radii[m])
    free = inst.free_space_for(r)
    poses = list(inst.poses())
    pose_radii = list(np.concatenate([radii, radii]))
    rng = np.random.default_rng(seed)
    inner = free.buffer(-1e-6 * r)

    def add(p, rp, on_wall: bool = False) -> None:
        if on_wall or inner.contains(Point(*p)):
            poses.append(np.asarray(p, float))
            pose_radii.append(float(rp))

    def unit() -> np.ndarray:
        a = rng.uniform(0, 2 * math.pi)
        return np.array([math.cos(a), math.sin(a)])

    lo, hi = float(radii.min()), float(radii.max())
    for k in range(8):
        q = int(rng.integers(2 * inst.n))
        c, rq = poses[q], pose_radii[q]
        rp = float(rng.uniform(lo, hi))
        kind = k % 4
        if kind == 0:  # obstacle circles nearly tangent outside: gap ~ 1e-9 .. 1e-3
            dist = (2 * r + rq + rp) * (1 + INFLATION) * (1 + 10 ** rng.uniform(-9, -3))
        elif kind == 1:  # concentric, another radius
            dist = 0.0
        elif kind == 2:  # nested nearly tangent inside
            off = rng.choice([-1, 1]) * 10 ** -rng.uniform(3, 9)
            dist = abs(rq - rp) * (1 + INFLATION) * (1 + off)
        else:  # the moving disc at the new pose touches the disc at q
            dist = r + rq
        add(c + dist * unit(), rp)
    # a pose whose moving disc touches a wall, one whose obstacle circle touches it
    x0, y0, x1, _ = free.bounds
    add((x0 + (x1 - x0) * rng.uniform(0.2, 0.8), y0), lo, on_wall=True)
    add((x0 + (x1 - x0) * rng.uniform(0.2, 0.8), y0 + (r + hi) * (1 + INFLATION)), hi)
    return free, np.asarray(poses), r, pose_radii, m, inst.n


CASES = [
    (seed, spread, mover)
    for seed in range(4)
    for spread in [(0.5, 1.5), (0.2, 1.0)]
    for mover in ("small", "large")
]


@pytest.mark.parametrize(("seed", "spread", "mover"), CASES)
def test_mixed_radius_queries_agree_with_exact_reference(seed, spread, mover) -> None:
    free, poses, r, pose_radii, m, n = mixed_case(seed, spread, mover)
    g = RegionGraph.build(free, poses, r, pose_radii=pose_radii)
    assert g.radius == r and g.pose_radii == tuple(pose_radii)
    check_invariants(g, free, poses, pose_radii)
    rng = np.random.default_rng(1000 + seed)
    inside = [p for p in range(len(poses)) if free.covers(Point(*poses[p]))]
    sound_checked = 0
    for k in range(30):
        src, dst = (m, n + m) if k % 3 == 0 else (int(x) for x in rng.choice(inside, 2, False))
        occ = 0
        for q in range(len(poses)):
            if q not in (src, dst) and rng.random() < 0.35:
                occ |= 1 << q
        sound_checked += check_query_against_reference(g, free, poses, r, pose_radii, src, dst, occ)
    assert sound_checked >= 10


@pytest.mark.parametrize(
    ("seed", "spread", "mover"),
    [(0, (0.5, 1.5), "small"), (1, (0.2, 1.0), "small"), (2, (0.2, 1.0), "large")],
)
def test_mixed_radius_labels_are_exact_and_faces_tile_the_free_space(seed, spread, mover):
    free, poses, r, pose_radii, _, _ = mixed_case(seed, spread, mover)
    g = RegionGraph.build(free, poses, r, pose_radii=pose_radii)
    check_exact_labels(g, poses, pose_radii)
    total = sum(g.face_polygon(f).area for f in range(g.n_faces))
    assert total == pytest.approx(free.area, rel=1e-3)


@pytest.mark.parametrize("seed", range(3))
def test_equal_pose_radii_give_the_uniform_graph(seed: int) -> None:
    inst = generate_instance(20, 0.25, seed=seed, n_buffers=4)
    poses, r = inst.poses(), inst.radius
    plain = RegionGraph.build(inst.free_space, poses, r)
    same = RegionGraph.build(inst.free_space, poses, r, pose_radii=[r] * len(poses))
    for g in (plain, same):
        assert g.pose_radii == (r,) * len(poses)
    assert same.labels == plain.labels
    assert same.neighbors == plain.neighbors
    assert same.pose_face == plain.pose_face
    assert same.touch == plain.touch
    # the general construction (radii an ulp apart from r) finds the same subdivision
    near = RegionGraph.build(inst.free_space, poses, r, pose_radii=[r * (1 + 1e-12)] * len(poses))
    assert sorted(near.labels) == sorted(plain.labels)
    assert near.n_adjacencies == plain.n_adjacencies
    assert [near.labels[f] for f in near.pose_face] == [plain.labels[f] for f in plain.pose_face]
    assert near.touch == plain.touch


def _corridor(r: float, gap: float):
    """A room 7 high; obstacle discs of radius 1 on the floor and the ceiling leave an opening
    ``gap`` high between them; the moving disc goes from the left to the right."""
    height = 4.0 + gap
    free = box(r, r, 20.0 - r, height - r)
    poses = np.array([[10.0, 1.0], [10.0, height - 1.0], [3.0, height / 2], [17.0, height / 2]])
    return free, poses, [1.0, 1.0, r, r]


@pytest.mark.parametrize(("r", "passes"), [(0.5, True), (1.0, True), (1.49, True), (2.0, False)])
def test_a_small_disc_passes_a_gap_a_big_one_cannot(r: float, passes: bool) -> None:
    free, poses, radii = _corridor(r, gap=3.0)  # a disc passes iff 2r < 3
    g = RegionGraph.build(free, poses, r, pose_radii=radii)
    check_invariants(g, free, poses, radii)
    assert g.query(2, 3, 0b11).ok is passes
    assert g.query(2, 3, 0b00).ok
    if not passes:
        assert g.query(2, 3, 0b11).blockers == 0b11


@pytest.mark.parametrize("rel", [-1e-3, -1e-9, 0.0, 1e-9, 0.9, 1.1, 10.0])
def test_the_gap_opens_exactly_at_the_moving_discs_width(rel: float) -> None:
    """Discs of radius 1 and 3 on the floor and the ceiling leave a gap ``2r (1 + rel)`` for
    a moving disc of radius 0.4: closed when narrower than the disc, open when wider by
    more than the inflation of both obstacle circles, ``(2r + 1 + 3) INFLATION``."""
    r, r1, r2 = 0.4, 1.0, 3.0
    k = (2 * r + r1 + r2) / (2 * r) * INFLATION  # the tightness bound, relative to 2r
    rel = rel * k if 0.5 < rel < 20 else rel
    gap = 2 * r * (1 + rel)
    height = 2 * r1 + gap + 2 * r2
    free = box(r, r, 30.0 - r, height - r)
    poses = np.array([[15.0, r1], [15.0, height - r2], [3.0, height / 2], [27.0, height / 2]])
    radii = [r1, r2, r, r]
    g = RegionGraph.build(free, poses, r, pose_radii=radii)
    check_invariants(g, free, poses, radii)
    assert g.query(2, 3, 0b11).ok is (rel > k)
    assert g.query(2, 3, 0b01).ok and g.query(2, 3, 0b10).ok


#: the direction that the construction (rotated by ``ROTATION``) sees as -x: a tangency there
#: is where point location shoots its rays from
LEFT = (-math.cos(ROTATION), math.sin(ROTATION))


@pytest.mark.parametrize("side", [(1.0, 0.0), LEFT])
@pytest.mark.parametrize(
    "offset", [-1e-3, -1e-5, -1e-7, -3e-8, -1e-9, 0.0, 1e-9, 3e-8, 1e-7, 1e-5, 1e-3, "concentric"]
)
def test_nested_circles_near_internal_tangency(offset, side) -> None:
    """A small obstacle circle inside a big one, a hair from touching it from inside (or
    concentric): the labels stay exact and a disc still goes round the small obstacle."""
    r, rb, rs = 1.0, 4.0, 1.0
    big, small = (r + rb) * (1 + INFLATION), (r + rs) * (1 + INFLATION)
    free = box(r, r, 40 - r, 20 - r)
    cb = np.array([20.0, 10.0])
    dist = 0.0 if offset == "concentric" else (big - small) + offset * small
    poses = np.array(
        [cb, cb + dist * np.array(side), [3.0, 10.0], [37.0, 10.0], cb + np.array([0.0, 7.0])]
    )
    radii = [rb, rs, r, r, r]
    g = RegionGraph.build(free, poses, r, pose_radii=radii)
    check_invariants(g, free, poses, radii)
    check_exact_labels(g, poses, radii)
    for occ in (0, 0b01, 0b10, 0b11, 0b10010):
        for src, dst in ((2, 3), (2, 4), (3, 4)):
            if not occ >> src & 1 and not occ >> dst & 1:
                check_query_against_reference(g, free, poses, r, radii, src, dst, occ)
    assert g.query(2, 3, 0b10).ok and g.query(2, 3, 0b01).ok


def test_nearly_equal_radii_at_one_place_share_a_circle() -> None:
    """Poses closer than MERGE whose radii differ by less than MERGE share one circle (the
    larger); clearly different radii at one centre keep two circles."""
    r = 1.0
    free = box(r, r, 20 - r, 20 - r)
    c = np.array([10.0, 10.0])
    poses = np.array([c, c + np.array([1e-7, 0.0]), c, [3.0, 3.0], [17.0, 17.0]])
    radii = [1.0, 1.0 + 1e-7, 2.0, r, r]
    g = RegionGraph.build(free, poses, r, pose_radii=radii)
    check_invariants(g, free, poses, radii, merged=(0b11,))
    f0 = g.pose_face[0]
    assert g.labels[f0] & 0b111 == 0b111
    # the ring between the radius-2 and the radius-1 circles holds pose 2 only
    ring = [f for f in range(g.n_faces) if g.labels[f] & 0b111 == 0b100]
    assert ring
    x, y = g.face_point(ring[0])
    assert 2.0 < math.dist((x, y), c) < 3.0 * (1 + INFLATION)


def test_a_small_disc_touching_a_big_one_can_part() -> None:
    """The moving disc (radius 1) stands touching a disc of radius 3 and a wall: touching is
    allowed (the big one is in its touch set, not the other way round) and it can leave."""
    r = 1.0
    free = box(r, r, 20 - r, 12 - r)
    poses = np.array([[6.0, 1.0], [6.0, 5.0], [16.0, 6.0], [6.0, 9.0]])
    radii = [r, 3.0, r, r]
    g = RegionGraph.build(free, poses, r, pose_radii=radii)
    assert g.touch[0] >> 1 & 1 and not g.touch[1] >> 0 & 1
    q = g.query(0, 2, 1 << 1)
    assert q.ok and q.touched & (1 << 1) == 0
    assert g.query(2, 0, 1 << 1).ok  # and arrive beside it
    # a disc overlapping the big one (not merely touching) is blocked by it
    poses[0] = (6.0, 1.0 + 1e-3)
    g2 = RegionGraph.build(free, poses, r, pose_radii=radii)
    assert g2.touch[0] == 0 and not g2.query(0, 2, 1 << 1).ok


def test_poses_where_the_moving_disc_does_not_fit_are_on_no_face() -> None:
    """A small disc's pose by the wall lies outside the big moving disc's free space: it is
    on no face (so it seeds no label), and queries from or to it fail."""
    big = 2.0
    free = box(big, big, 20 - big, 20 - big)
    poses = np.array([[1.0, 10.0], [10.0, 10.0], [16.0, 16.0], [19.0, 4.0]])
    radii = [1.0, 1.0, big, 1.0]
    g = RegionGraph.build(free, poses, big, pose_radii=radii)
    assert g.pose_face[0] == -1 and g.pose_face[3] == -1 and g.pose_face[1] >= 0
    assert not g.query(0, 2, 0).ok and not g.query(2, 0, 0).ok
    assert g.query(1, 2, 0).ok
    check_exact_labels(g, poses, radii)


def test_bad_pose_radii_are_refused() -> None:
    poses = np.array([[2.0, 2.0], [5.0, 5.0]])
    for bad in ([1.0], [1.0, -1.0], [1.0, math.nan], [[1.0, 1.0]]):
        with pytest.raises(ValueError, match="pose_radii"):
            RegionGraph.build(box(1, 1, 9, 9), poses, 1.0, pose_radii=bad)


def test_deadline_is_polled_with_pose_radii() -> None:
    free, poses, r, pose_radii, _, _ = mixed_case(0, (0.5, 1.5), "small")
    with pytest.raises(DeadlineExceeded):
        RegionGraph.build(free, poses, r, deadline=Deadline.after(0.0), pose_radii=pose_radii)


def test_face_polygons_draw_each_circle_at_its_radius() -> None:
    r = 1.0
    free = box(r, r, 20 - r, 20 - r)
    poses = np.array([[10.0, 10.0], [4.0, 4.0]])
    g = RegionGraph.build(free, poses, r, pose_radii=[3.0, 0.5])
    f0, f1 = g.pose_face
    assert g.face_polygon(f0).area == pytest.approx(math.pi * (4 * (1 + INFLATION)) ** 2, 1e-3)
    assert g.face_polygon(f1).area == pytest.approx(math.pi * (1.5 * (1 + INFLATION)) ** 2, 1e-3)
