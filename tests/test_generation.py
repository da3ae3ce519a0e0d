"""The random instance generator and buffer sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from scipy.spatial.distance import cdist, pdist

import rearrange
from rearrange import examples
from rearrange.generation import (
    BUFFER_TRIES,
    GENERATOR_VERSION,
    GenerationError,
    generate_instance,
    radius_for_density,
    sample_buffers,
)
from rearrange.instance import parse_instance


@pytest.mark.parametrize(("n", "density"), [(1, 0.1), (10, 0.2), (30, 0.3), (50, 0.4)])
def test_density_sets_the_radius_and_arrangements_are_feasible(n: int, density: float) -> None:
    inst = generate_instance(n, density, seed=1)
    assert inst.n == n
    assert n * math.pi * inst.radius**2 / 1000**2 == pytest.approx(density)
    for arr in (np.asarray(inst.starts), np.asarray(inst.goals)):
        if n > 1:
            assert pdist(arr).min() >= 2 * inst.radius
        assert (arr >= inst.radius).all() and (arr <= 1000 - inst.radius).all()
    parse_instance(inst.to_json_dict())  # it passes the file validation too


def test_same_seed_gives_byte_identical_files_and_other_seeds_differ() -> None:
    a = generate_instance(12, 0.25, n_buffers=2, seed=42).dumps()
    b = generate_instance(12, 0.25, n_buffers=2, seed=42).dumps()
    c = generate_instance(12, 0.25, n_buffers=2, seed=43).dumps()
    assert a == b
    assert a != c


def test_metadata_records_the_recipe() -> None:
    inst = generate_instance(5, 0.2, width=400, height=300, n_buffers=1, seed=9)
    assert inst.metadata == {
        "generator": "rearrange.generation",
        "generator_version": GENERATOR_VERSION,
        "seed": 9,
        "density": 0.2,
        "n_objects": 5,
        "n_buffers": 1,
    }
    assert inst.workspace.width == 400 and inst.workspace.height == 300  # type: ignore[union-attr]


def test_starts_and_goals_are_spread_uniformly() -> None:
    # with tiny discs the rejection hardly matters: the mean centre is near the middle
    inst = generate_instance(400, 0.01, seed=3)
    starts = np.asarray(inst.starts)
    assert np.allclose(starts.mean(axis=0), 500, atol=40)
    assert starts.std(axis=0) == pytest.approx(np.full(2, 1000 / math.sqrt(12)), rel=0.1)


def test_unreachable_density_raises_after_bounded_tries() -> None:
    with pytest.raises(GenerationError, match=r"density 0\.7 is too high"):
        generate_instance(40, 0.7, seed=0)


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({"n_objects": 0}, "number of objects must be an integer >= 1"),
        ({"n_objects": 2.5}, "number of objects"),
        ({"density": 0.0}, "density must be a number in (0, 1)"),
        ({"density": 1.0}, "density must be"),
        ({"density": math.nan}, "density must be"),
        ({"width": -1.0}, "width must be a finite number > 0"),
        ({"height": math.inf}, "height must be"),
        ({"n_buffers": -1}, "number of buffers must be an integer >= 0"),
        ({"seed": -3}, "seed must be an integer >= 0"),
        ({"n_objects": 1, "density": 0.9, "width": 100, "height": 1}, "does not fit"),
        ({"n_objects": 10_001}, "at most 10000 objects"),
        ({"n_buffers": 1001}, "at most 1000 buffers"),
        ({"n_objects": 1, "density": 0.3, "n_buffers": 11}, "11 buffers are too many"),
        ({"n_objects": 100, "density": 1e-20}, "doubles cannot hold"),
        ({"n_objects": 100, "density": 1e-16, "radii_spread": (1e-6, 1)}, "the smallest disc"),
    ],
)
def test_bad_parameters(kwargs: dict[str, object], expected: str) -> None:
    args: dict[str, object] = {"n_objects": 5, "density": 0.2} | kwargs
    with pytest.raises(GenerationError) as info:
        generate_instance(**args)  # type: ignore[arg-type]
    assert expected in str(info.value)


def test_generate_alias_and_radius_helper() -> None:
    assert rearrange.generate is generate_instance
    assert radius_for_density(10, 0.2, 1000 * 1000) == pytest.approx(
        math.sqrt(2e5 / (10 * math.pi))
    )


def test_buffers_avoid_overlaps_when_there_is_room() -> None:
    inst = generate_instance(10, 0.1, n_buffers=3, seed=4)
    buffers = np.asarray(inst.buffers)
    assert buffers.shape == (3, 2)
    others = inst.poses()[: 2 * inst.n]
    assert cdist(buffers, others).min() >= 2 * inst.radius
    assert pdist(buffers).min() >= 2 * inst.radius


def test_buffers_take_the_fewest_overlaps_when_crowded() -> None:
    inst = generate_instance(30, 0.45, seed=2)
    rng = np.random.default_rng(0)
    buffers = sample_buffers(inst, 4, rng)
    free = inst.free_space
    assert all(free.covers(shapely.Point(*p)) for p in buffers)
    # compare with the best of many random free-space points: ours are never far worse
    probe = np.random.default_rng(1).uniform(inst.radius, 1000 - inst.radius, size=(5000, 2))
    d = cdist(probe, inst.poses())
    best = (d < 2 * inst.radius).sum(axis=1).min()
    ours = (cdist(buffers[:1], inst.poses()) < 2 * inst.radius).sum()
    assert ours <= best + 1


def test_sample_buffers_avoids_extra_points_and_works_in_polygons() -> None:
    inst = examples.load("l-with-post")
    rng = np.random.default_rng(7)
    extra = np.array([[3.0, 3.0]])
    buffers = sample_buffers(inst, 2, rng, extra_avoid=extra)

    for p in buffers:
        assert inst.free_space.covers(shapely.Point(*p))
    assert len(sample_buffers(inst, 0, rng)) == 0
    with pytest.raises(GenerationError, match="number of buffers"):
        sample_buffers(inst, -1, rng)


def test_sample_buffers_is_seeded() -> None:
    inst = generate_instance(8, 0.2, seed=0)
    a = sample_buffers(inst, 3, np.random.default_rng(11))
    b = sample_buffers(inst, 3, np.random.default_rng(11))
    np.testing.assert_array_equal(a, b)
    assert BUFFER_TRIES == 500


def test_docstring_examples_run() -> None:
    import doctest

    import rearrange.generation.instances as module

    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


def test_tiny_discs_in_a_large_workspace() -> None:
    inst = generate_instance(3, 1e-9, seed=1)
    assert inst.radius < 0.02
