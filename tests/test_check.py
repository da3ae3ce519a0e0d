"""The exact plan checker on hand-made plans: tangency, cut-through, walls, holes, starts, goals."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange import examples
from rearrange.check import check_moves, check_plan, point_segment_distances
from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.plan import Plan, PlanMove


def corridor(blocker: tuple[float, float] = (10.0, 7.0)) -> Instance:
    """A 20 x 10 room: object 0 goes (2, 5) -> (18, 5); object 1 stays at ``blocker``."""
    return Instance.model_validate(
        {
            "workspace": {"width": 20, "height": 10},
            "radius": 1,
            "starts": [[2, 5], list(blocker)],
            "goals": [[18, 5], list(blocker)],
        }
    )


def moves(*paths: tuple[int, list[tuple[float, float]]]) -> list[PlanMove]:
    return [PlanMove(object=obj, path=path) for obj, path in paths]


STRAIGHT = moves((0, [(2, 5), (18, 5)]))


def test_example_plan_is_valid() -> None:
    report = check_plan(examples.load_example_plan("swap-and-shift"))
    assert report.valid and report.solved
    assert (report.transfers, report.buffers_used) == (4, 1)
    assert report.violation is None
    assert report.summary() == "valid plan: 4 transfers, 1 buffer move, every disc ends on its goal"


def test_passing_at_exactly_two_radii_is_valid() -> None:
    report = check_moves(corridor((10.0, 7.0)), STRAIGHT)
    assert report.valid and report.solved, report.summary()


def test_passing_just_under_two_radii_fails_with_the_distance() -> None:
    report = check_moves(corridor((10.0, 7.0 - 1e-6)), STRAIGHT)
    assert not report.valid
    v = report.violation
    assert v is not None
    assert (v.kind, v.move_index, v.object, v.segment) == ("collision", 0, 0, 0)
    assert v.found == pytest.approx(2 - 1e-6, abs=1e-12)
    assert v.needed == 2
    assert "passes 1.999999 from object 1" in v.message
    assert report.summary().startswith("invalid plan: move 0 (object 0), segment 0")


def test_segment_cutting_through_a_disc_between_valid_endpoints() -> None:
    inst = corridor((10.0, 5.5))
    report = check_moves(inst, STRAIGHT)
    assert report.violation is not None
    assert report.violation.kind == "collision"
    assert report.violation.found == pytest.approx(0.5)
    # going around the disc instead is fine
    detour = moves((0, [(2, 5), (6, 2), (14, 2), (18, 5)]))
    assert check_moves(inst, detour).valid


def test_first_bad_segment_is_reported() -> None:
    inst = corridor((10.0, 8.0))
    path = moves((0, [(2, 5), (2, 8), (18, 5)]))  # segment 0 is fine, segment 1 hits object 1
    v = check_moves(inst, path).violation
    assert v is not None and v.segment == 1 and v.kind == "collision"
    # a wall violation on a later segment does not hide an earlier collision, and vice versa
    hits_then_wall = moves((0, [(2, 5), (18, 8), (18, 9.5)]))
    v = check_moves(inst, hits_then_wall).violation
    assert v is not None and (v.kind, v.segment) == ("collision", 0)
    wall_then_hits = moves((0, [(2, 5), (2, 9.5), (18, 8)]))
    v = check_moves(inst, wall_then_hits).violation
    assert v is not None and (v.kind, v.segment) == ("workspace", 0)


def test_leaving_the_workspace() -> None:
    inst = corridor((10.0, 2.0))
    touching = moves((0, [(2, 5), (2, 9), (18, 9), (18, 5)]))
    assert check_moves(inst, touching).valid
    out = moves((0, [(2, 5), (2, 9.25), (18, 9.25), (18, 5)]))
    v = check_moves(inst, out).violation
    assert v is not None
    assert (v.kind, v.move_index, v.object, v.segment) == ("workspace", 0, 0, 0)
    assert v.found == pytest.approx(0.75)
    assert v.needed == 1
    assert "the workspace boundary" in v.message
    beyond = moves((0, [(2, 5), (2, 15), (18, 15), (18, 5)]))
    v = check_moves(inst, beyond).violation
    assert v is not None and v.found == 0 and v.segment == 0


def l_room() -> Instance:
    return examples.load("l-with-post")


def test_l_room_path_around_the_corner_touching_the_walls_is_valid() -> None:
    inst = l_room()  # object 0: (12.5, 1.5) -> (2, 12.5); object 1: (2, 12.5) -> (12.5, 4.5)
    plan = moves(
        (1, [(2, 12.5), (5, 12.5), (5, 5), (12.5, 5), (12.5, 4.5)]),
        (0, [(12.5, 1.5), (10.5, 1.5), (10.5, 4.5), (5, 5), (5, 12.5), (2, 12.5)]),
    )
    report = check_moves(inst, plan)
    assert report.valid and report.solved, report.summary()
    assert report.buffers_used == 0


def test_cutting_the_reflex_corner_of_the_l_room_fails() -> None:
    inst = l_room()
    cut = moves((1, [(2, 12.5), (5, 12.5), (5, 6.5), (6.5, 5), (12.5, 4.5)]))
    v = check_moves(inst, cut, require_goals=False).violation
    assert v is not None and (v.kind, v.segment) == ("workspace", 2)
    assert v.found == pytest.approx(0.5 / np.sqrt(2))  # from the corner (6, 6)


def test_entering_the_hole_fails_and_names_it() -> None:
    inst = l_room()
    through_post = moves((0, [(12.5, 1.5), (12.5, 3.0), (3.0, 3.0)]))
    v = check_moves(inst, through_post, require_goals=False).violation
    assert v is not None
    assert (v.kind, v.segment, v.found) == ("workspace", 1, 0.0)
    assert "hole 0" in v.message
    grazing = moves((0, [(12.5, 1.5), (10.0, 1.5), (7.0, 1.5)]))  # 1.0 below the post
    assert check_moves(inst, grazing, require_goals=False).valid
    too_close = moves((0, [(12.5, 1.5), (10.0, 1.6), (7.0, 1.6)]))
    v = check_moves(inst, too_close, require_goals=False).violation
    assert v is not None and "hole 0" in v.message and v.found == pytest.approx(0.9)


def test_wrong_start_point() -> None:
    inst = corridor()
    v = check_moves(inst, moves((0, [(2.1, 5), (18, 5)]))).violation
    assert v is not None
    assert (v.kind, v.move_index, v.object, v.segment) == ("start", 0, 0, None)
    assert v.found == pytest.approx(0.1)
    # the second move of an object starts where its first one ended
    two = moves((0, [(2, 5), (6, 5)]), (0, [(2, 5), (18, 5)]))
    v = check_moves(inst, two).violation
    assert v is not None and v.move_index == 1 and v.found == pytest.approx(4)
    # within the tolerance is fine
    assert check_moves(inst, moves((0, [(2 + 1e-10, 5), (18, 5)]))).valid


def test_not_ending_on_the_goals() -> None:
    inst = corridor()
    report = check_moves(inst, moves((0, [(2, 5), (15, 5)])))
    v = report.violation
    assert v is not None
    assert (v.kind, v.move_index, v.object) == ("goal", None, 0)
    assert v.found == pytest.approx(3)
    assert "after all 1 moves object 0 is at (15, 5), 3 from its goal (18, 5)" in v.message
    assert report.buffers_used == 1
    relaxed = check_moves(inst, moves((0, [(2, 5), (15, 5)])), require_goals=False)
    assert relaxed.valid and not relaxed.solved


def test_object_out_of_range_in_raw_moves() -> None:
    v = check_moves(corridor(), moves((5, [(2, 5), (18, 5)]))).violation
    assert v is not None and v.kind == "object" and "has 2 objects" in v.message


def test_zero_length_segments_and_moves_are_fine() -> None:
    inst = corridor()
    report = check_moves(inst, moves((0, [(2, 5), (2, 5), (18, 5)]), (1, [(10, 7), (10, 7)])))
    assert report.valid and report.transfers == 2 and report.buffers_used == 0


def test_numerically_zero_segments_do_not_confuse_the_geometry() -> None:
    inst = corridor()
    tiny = moves((0, [(2, 5), (2 + 1e-310, 5), (2, 5), (18, 5)]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # GEOS would divide by a subnormal squared length
        report = check_moves(inst, tiny)
    assert report.valid, report.summary()
    assert check_moves(inst, moves((0, [(2, 5), (2 + 1e-310, 5), (2, 9.5)]))).violation


def test_summary_without_a_status() -> None:
    report = check_moves(corridor(), moves((0, [(2, 5), (6, 5)])), require_goals=False)
    assert (
        report.summary()
        == "valid moves: 1 transfer, 1 buffer move; not every disc ends on its goal"
    )
    assert check_moves(corridor(), STRAIGHT).summary().startswith("valid plan: 1 transfer")


def unsolved_plan(status: str, plan_moves: list[PlanMove]) -> Plan:
    return Plan(instance=corridor(), planner="test", status=status, moves=plan_moves)


def test_unsolved_plan_without_moves_has_nothing_to_replay() -> None:
    report = check_plan(unsolved_plan("timeout", []))
    assert report.valid and not report.solved
    assert report.summary() == "valid (status timeout): no moves, nothing to replay"


def test_unsolved_plan_moves_are_still_checked() -> None:
    partial = check_plan(unsolved_plan("timeout", moves((0, [(2, 5), (6, 5)]))))
    assert partial.valid and not partial.solved
    assert "not a solution" in partial.summary()
    bad = check_plan(unsolved_plan("error", moves((0, [(2, 5), (2, 9.5)]))))
    assert not bad.valid and bad.violation is not None
    # moves that happen to reach the goals do not turn a timeout into a solution
    full = check_plan(unsolved_plan("infeasible", STRAIGHT))
    assert full.valid and not full.solved


def test_solved_plan_with_no_moves_is_invalid_unless_starts_are_goals() -> None:
    plan = Plan(instance=corridor(), planner="test", status="solved", moves=[])
    assert not check_plan(plan).valid


def test_point_segment_distance_matches_shapely() -> None:
    rng = np.random.default_rng(5)
    pts = rng.uniform(-5, 5, size=(40, 2))
    a = rng.uniform(-5, 5, size=(30, 2))
    b = a + rng.uniform(-3, 3, size=(30, 2))
    b[0] = a[0]  # a zero-length segment
    ours = point_segment_distances(pts, a, b)
    segs = shapely.linestrings(np.stack([a, b], axis=1))
    theirs = shapely.distance(segs[:, None], shapely.points(pts)[None, :])
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    target=st.tuples(
        st.floats(-2, 22, allow_subnormal=False), st.floats(-2, 12, allow_subnormal=False)
    ),
    via=st.tuples(st.floats(0, 20, allow_subnormal=False), st.floats(0, 10, allow_subnormal=False)),
)
def test_verdict_matches_an_independent_oracle(
    seed: int, target: tuple[float, float], via: tuple[float, float]
) -> None:
    """One two-segment move in a rectangle: the checker agrees with a direct computation."""
    inst = generate_instance(6, 0.25, width=20, height=10, seed=seed)
    r, tol = inst.radius, inst.tolerance
    start = inst.starts[0]
    path = [start, via, target]
    report = check_moves(inst, moves((0, path)), require_goals=False)
    # the rectangle is convex: the disc stays inside iff every vertex keeps r from the sides
    pts = np.asarray(path)
    inside = bool(np.all(pts >= r - tol) and np.all(pts <= np.array([20, 10]) - r + tol))
    line = shapely.LineString(path)
    others = [shapely.Point(p) for p in inst.starts[1:]]
    clear = all(line.distance(p) >= 2 * r - tol for p in others)
    assert report.valid == (inside and clear), report.summary()


# ------------------------------------------------- issue 11: tolerances, digits, long paths
def test_a_small_disc_in_a_huge_workspace_cannot_pass_through_another() -> None:
    # issue 11 item 2: passing 1.11 from a disc (2 needed) was accepted in a 1e9-wide room
    inst = Instance.model_validate(
        {
            "workspace": {"width": 1e9, "height": 8},
            "radius": 1,
            "starts": [[3, 4], [6, 4]],
            "goals": [[9, 4], [6, 4]],
        }
    )
    report = check_moves(inst, moves((0, [(3, 4), (6, 5.2), (9, 4)])))
    assert not report.valid
    assert report.violation is not None and report.violation.kind == "collision"
    assert "passes 1.11417 from object 1" in report.summary()


@pytest.mark.parametrize("shortfall", [1e-5, 1e-6])
def test_collision_messages_show_the_shortfall(shortfall: float) -> None:
    report = check_moves(corridor((10.0, 7.0 - shortfall)), STRAIGHT)
    found = f"{2 - shortfall:.7g}"
    assert f"passes {found} from object 1" in report.summary()


def test_wall_messages_show_the_shortfall() -> None:
    report = check_moves(corridor((10.0, 3.0)), moves((0, [(2, 5), (2, 1 - 2e-6)])))
    assert report.violation is not None and report.violation.kind == "workspace"
    assert "comes within 0.999998 of the workspace boundary, at least 1 (the radius)" in (
        report.summary()
    )


def zigzag(n_points: int, bad_at: int | None = None) -> list[tuple[float, float]]:
    """Object 0 of the corridor wiggling from (2, 5) to (18, 5); ``bad_at`` dips into object 1."""
    xs = np.linspace(2, 18, n_points)
    ys = 5 + 0.5 * np.sin(np.arange(n_points))
    ys[0] = ys[-1] = 5
    pts = np.stack([xs, np.minimum(ys, 5.0)], axis=1)  # never closer to (10, 7) than 2
    if bad_at is not None:
        pts[bad_at] = (10.0, 5.5)
    return [tuple(p) for p in pts.tolist()]


def test_long_paths_are_checked_in_chunks_and_report_the_right_segment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from rearrange import check

    monkeypatch.setattr(check, "SEGMENT_CHUNK", 7)
    path = zigzag(101, bad_at=len(zigzag(101)) // 2)
    path[50] = (10.0, 5.5)
    report = check_moves(corridor(), moves((0, path)))
    v = report.violation
    assert v is not None and (v.kind, v.segment) == ("collision", 49), report.summary()
    path = zigzag(101)
    path[60] = (10.0, 0.5)
    v = check_moves(corridor(), moves((0, path))).violation
    assert v is not None and (v.kind, v.segment) == ("workspace", 59), v


def test_checking_a_long_path_needs_little_memory() -> None:
    # issue 11 item 14: a 2M-vertex plan took 3.2 GB; memory must not grow with the path
    import tracemalloc

    inst = Instance.model_validate(
        {
            "workspace": {"width": 20, "height": 10},
            "radius": 0.1,
            "starts": [[2, 5], *[[1 + i, 9] for i in range(10)]],
            "goals": [[18, 5], *[[1 + i, 9] for i in range(10)]],
        }
    )
    move = moves((0, zigzag(300_000)))
    tracemalloc.start()
    try:
        report = check_moves(inst, move)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert report.valid, report.summary()
    path_bytes = 300_000 * 2 * 8
    assert peak < 4 * path_bytes + 50e6, peak
