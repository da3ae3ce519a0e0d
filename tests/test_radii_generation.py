"""The generator with discs of different sizes (--radii MIN:MAX): density, order, determinism."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
import shapely
from scipy.spatial.distance import cdist

from rearrange.generation import (
    GenerationError,
    check_radii_spread,
    generate_instance,
    radii_for_density,
)
from rearrange.instance import parse_instance


def digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (
            {"n_objects": 12, "density": 0.25, "n_buffers": 3, "seed": 42},
            "644c99b988324123874c2275851d1e58e48ddf6349a4bb8edfbe3226b71b16f5",
        ),
        (
            {"n_objects": 40, "density": 0.4, "seed": 7},
            "430224bb68b6e47bb8d22ecae1262cc9186fe2353bfa19f86ba5276e9925065f",
        ),
    ],
)
def test_without_a_spread_the_output_is_todays(args: dict, expected: str) -> None:
    """Digests of the generator's output before discs of different sizes existed (afd25d7)."""
    assert digest(generate_instance(**args).dumps()) == expected
    assert digest(generate_instance(**args, radii_spread=(1.0, 1.0)).dumps()) == expected
    assert digest(generate_instance(**args, radii_spread=(0.7, 0.7)).dumps()) == expected


@pytest.mark.parametrize(("n", "density"), [(1, 0.1), (10, 0.2), (30, 0.3), (40, 0.35)])
def test_radii_cover_the_density_and_every_disc_fits(n: int, density: float) -> None:
    inst = generate_instance(n, density, seed=3, radii_spread=(0.5, 1.5))
    r = np.asarray(inst.radii)
    assert len(r) == n
    assert math.pi * float(np.sum(r * r)) / 1000**2 == pytest.approx(density, rel=1e-12)
    assert r.max() / r.min() <= 3.0 + 1e-12
    for arr in (np.asarray(inst.starts), np.asarray(inst.goals)):
        d = cdist(arr, arr) + np.diag(np.full(n, np.inf))
        assert (d >= r[:, None] + r[None, :]).all()
        assert (arr >= r[:, None]).all() and (arr <= 1000 - r[:, None]).all()
    assert inst.metadata["radii_spread"] == [0.5, 1.5]
    again = parse_instance(inst.to_json_dict())  # it passes the file validation too
    assert again.dumps() == inst.dumps()
    if n > 1:
        assert inst.format == "rearrangement-instance/2" and inst.radius is None


def test_same_seed_same_bytes_other_seed_differs() -> None:
    a = generate_instance(15, 0.3, n_buffers=4, seed=5, radii_spread=(0.5, 1.5)).dumps()
    b = generate_instance(15, 0.3, n_buffers=4, seed=5, radii_spread=(0.5, 1.5)).dumps()
    c = generate_instance(15, 0.3, n_buffers=4, seed=6, radii_spread=(0.5, 1.5)).dumps()
    assert a == b and a != c


def test_radii_are_uniform_factors_scaled_to_the_density() -> None:
    rng = np.random.default_rng(0)
    r = radii_for_density(2000, 0.2, 1e6, (0.5, 1.5), rng)
    f = r / r.mean()
    assert f.min() > 0.5 * 0.95 and f.max() < 1.5 * 1.05  # factors in [0.5, 1.5] times the mean
    assert np.histogram(r, bins=4)[0].min() > 350  # roughly uniform between the ends
    assert math.pi * float(np.sum(r * r)) / 1e6 == pytest.approx(0.2, rel=1e-12)


def test_the_largest_disc_is_placed_first() -> None:
    """Nothing stands in the first disc's way: it takes the first candidate drawn for it."""
    inst = generate_instance(8, 0.2, seed=11, radii_spread=(0.5, 1.5))
    rng = np.random.default_rng(11)
    r = radii_for_density(8, 0.2, 1e6, (0.5, 1.5), rng)
    np.testing.assert_array_equal(r, inst.radii)
    big = int(np.argmax(r))
    first = rng.uniform([r[big]] * 2, [1000 - r[big]] * 2, size=(8, 2))[0]
    np.testing.assert_array_equal(inst.starts[big], first)


def test_buffers_are_sized_for_the_smallest_disc() -> None:
    inst = generate_instance(10, 0.2, n_buffers=6, seed=2, radii_spread=(0.5, 1.5))
    assert len(inst.buffers) == 6
    free = inst.free_space_for(min(inst.radii))
    assert all(free.covers(shapely.Point(b)) for b in inst.buffers)


@pytest.mark.parametrize(
    ("spread", "expected"),
    [
        ((0.0, 1.0), "0 < min <= max"),
        ((2.0, 1.0), "0 < min <= max"),
        ((1.0, math.inf), "0 < min <= max"),
        ((1.0,), "two numbers"),
        (("a", 1.0), "two numbers"),
    ],
)
def test_bad_spreads(spread: tuple, expected: str) -> None:
    with pytest.raises(GenerationError, match=expected):
        check_radii_spread(spread)
    with pytest.raises(GenerationError, match=expected):
        generate_instance(5, 0.2, seed=0, radii_spread=spread)


def test_a_largest_disc_wider_than_the_workspace_is_refused() -> None:
    with pytest.raises(GenerationError, match="the largest disc, of radius"):
        generate_instance(2, 0.6, width=100, height=10, seed=0, radii_spread=(0.1, 3.0))


def test_too_dense_raises_instead_of_hanging() -> None:
    with pytest.raises(GenerationError, match="too high for random placement"):
        generate_instance(60, 0.8, seed=0, radii_spread=(0.5, 1.5))


@pytest.mark.parametrize("spread", [(1.0, 1e155), (1e-9, 1.0), (1e-300, 1e300)])
def test_a_spread_beyond_the_limits_is_one_clear_error(spread: tuple[float, float]) -> None:
    # found by the CLI fuzz suite: 1:1e+155 overflowed the squares to a radius of 0
    with pytest.raises(GenerationError, match="outside 1e-06:1e\\+06") as err:
        generate_instance(1, 0.1, seed=0, radii_spread=spread)
    assert "\n" not in str(err.value)
