"""Solving in the normalised frame: the same answer far from the origin, tiny or huge; what
doubles cannot hold is refused with a one-line error."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange import examples
from rearrange.check import check_plan
from rearrange.generation import generate_instance
from rearrange.geometry.normalize import MAX_SPAN, Normalization
from rearrange.instance import Instance, InstanceError
from rearrange.pipeline import solve

#: (scale, offset in radii of the scaled instance): 1e-6 .. 1e6, translations up to 1e9 r
TRANSFORMS = [
    (1e-6, 0.0),
    (1e-6, 1e9),
    (1e-3, -1e6),
    (1.0, 1e9),
    (1.0, -3e8),
    (1e3, 1e3),
    (1e6, -1e9),
    (1e6, 0.0),
]


def transformed(inst: Instance, scale: float, offset: float) -> Instance:
    """``inst`` scaled by ``scale`` and translated by ``offset`` radii, as a polygon room."""
    off = offset * inst.radius * scale
    f = lambda pts: [[x * scale + off, y * scale - off] for x, y in pts]  # noqa: E731
    ws = inst.workspace_polygon
    return Instance.model_validate(
        {
            "workspace": {
                "polygon": f(list(ws.exterior.coords)[:-1]),
                "holes": [f(list(h.coords)[:-1]) for h in ws.interiors],
            },
            "radius": inst.radius * scale,
            "starts": f(inst.starts),
            "goals": f(inst.goals),
            "buffers": f(inst.buffers),
        }
    )


CASES = {
    "generated": generate_instance(8, 0.2, seed=1),
    "monotone": generate_instance(6, 0.15, seed=4),
    "l-with-post": examples.load("l-with-post"),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize(("scale", "offset"), TRANSFORMS)
@pytest.mark.parametrize("planner", ["dfs_dp", "informed"])
def test_same_answer_scaled_and_translated(
    case: str, scale: float, offset: float, planner: str
) -> None:
    base = CASES[case]
    ref = solve(transformed(base, 1.0, 0.0), planner, time_limit=20)
    inst = transformed(base, scale, offset)
    plan = solve(inst, planner, time_limit=20)
    assert plan.status == ref.status, plan.stats.get("message")
    assert plan.stats["faces"] == ref.stats["faces"]
    if plan.status == "solved":
        assert check_plan(plan).solved
        assert [m.object for m in plan.moves] == [m.object for m in ref.moves]


def test_rectangles_scale_too() -> None:
    base = generate_instance(8, 0.2, seed=1)
    ref = solve(base, "informed", time_limit=20)
    for scale in (1e-12, 1e80):
        data = base.to_json_dict()
        data["workspace"] = {k: v * scale for k, v in data["workspace"].items()}
        data["radius"] *= scale
        for key in ("starts", "goals"):
            data[key] = [[x * scale, y * scale] for x, y in data[key]]
        plan = solve(Instance.model_validate(data), "informed", time_limit=20)
        assert plan.status == ref.status == "solved"
        assert plan.stats["faces"] == ref.stats["faces"]
        assert check_plan(plan).solved


def test_paths_end_exactly_on_the_original_poses() -> None:
    inst = transformed(generate_instance(6, 0.15, seed=4), 1.0, 1e9)
    plan = solve(inst, "dfs_dp", time_limit=20)
    assert plan.status == "solved"
    at = [tuple(p) for p in inst.starts]
    for m in plan.moves:
        assert tuple(m.path[0]) == at[m.object]
        at[m.object] = tuple(m.path[-1])
    assert at == [tuple(g) for g in inst.goals]


def test_round_trip_of_the_map() -> None:
    inst = transformed(CASES["l-with-post"], 1e-3, 1e6)
    norm = Normalization.of(inst)
    assert 0.7 < norm.instance.radius < 1.42
    x0, y0, _, _ = norm.instance.workspace_polygon.bounds
    assert (x0, y0) == (0.0, 0.0)
    back = np.asarray(norm.to_original(norm.instance.starts))
    assert np.allclose(back, np.asarray(inst.starts), rtol=1e-15, atol=0)
    assert norm.instance.tolerance >= inst.tolerance / inst.radius


def _room(width: float, r: float, offset: float = 0.0) -> Instance:
    o = offset
    return Instance.model_validate(
        {
            "workspace": {
                "polygon": [[o, o], [o + width, o], [o + width, o + 8 * r], [o, o + 8 * r]]
            },
            "radius": r,
            "starts": [[o + 2 * r, o + 4 * r]],
            "goals": [[o + 5 * r, o + 4 * r]],
        }
    )


def test_too_wide_a_workspace_is_refused() -> None:
    with pytest.raises(InstanceError, match="radii across") as err:
        Normalization.of(_room(1e8, 1.0))
    assert "\n" not in str(err.value)
    Normalization.of(_room(MAX_SPAN, 1.0))  # the limit itself is fine


def test_coordinates_doubles_cannot_resolve_are_refused() -> None:
    with pytest.raises(InstanceError, match=r"doubles are .* radii apart") as err:
        Normalization.of(_room(10.0, 1.0, offset=9e9))  # ulp 1.9e-6
    assert "\n" not in str(err.value)
    Normalization.of(_room(10.0, 1.0, offset=4e9))  # an ulp of 4.8e-7: fine


@pytest.mark.parametrize(("scale", "offset"), [(1e-6, 1e9), (1.0, -3e8), (1e6, 1e9)])
def test_region_graph_and_paths_normalise_by_themselves(scale: float, offset: float) -> None:
    from rearrange.check import check_moves
    from rearrange.geometry.paths import find_path
    from rearrange.plan import PlanMove
    from rearrange.problem import Problem

    base = transformed(CASES["generated"], 1.0, 0.0)
    inst = transformed(CASES["generated"], scale, offset)
    g0, g1 = Problem(base).graph(), Problem(inst).graph()
    assert (g1.n_faces, g1.labels, g1.neighbors) == (g0.n_faces, g0.labels, g0.neighbors)
    f = max(range(g0.n_faces), key=lambda k: g0.face_polygon(k).area)
    ratio = g1.face_polygon(f).area / g0.face_polygon(f).area
    assert ratio == pytest.approx(scale * scale, rel=1e-6)  # the translation rounds poses
    # a disc crossing the room among the others, found without the pipeline's help
    others = np.asarray(inst.starts[1:])
    path = find_path(inst, inst.starts[0], inst.goals[0], others)
    path0 = find_path(base, base.starts[0], base.goals[0], np.asarray(base.starts[1:]))
    assert (path is None) == (path0 is None)
    if path is not None and not any(np.allclose(inst.goals[0], o) for o in others):
        report = check_moves(inst, [PlanMove(object=0, path=path)], require_goals=False)
        assert report.valid, report.summary()
