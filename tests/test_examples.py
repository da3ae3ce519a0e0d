"""The built-in examples ship inside the package and are valid."""

from __future__ import annotations

import pytest

from rearrange import examples
from rearrange.check import check_plan
from rearrange.instance import InstanceError


def test_names_and_paths() -> None:
    assert examples.names() == ["l-with-post", "swap-and-shift"]
    assert examples.names("plan") == ["swap-and-shift"]
    for name in examples.names():
        assert examples.path(name).is_file()
        assert examples.load(name).metadata["name"].lower() == name


def test_example_plan_solves_its_instance() -> None:
    plan = examples.load_example_plan("swap-and-shift")
    assert plan.instance == examples.load("swap-and-shift")
    assert check_plan(plan).solved


def test_unknown_example_lists_the_choices() -> None:
    with pytest.raises(
        InstanceError, match="unknown example instance 'nope': choose one of l-with"
    ):
        examples.path("nope")
    with pytest.raises(InstanceError, match="unknown example plan 'l-with-post'"):
        examples.path("l-with-post", "plan")


def test_docstring_examples_run() -> None:
    import doctest

    import rearrange.examples as module

    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0
