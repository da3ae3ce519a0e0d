"""The dense search on hand cases (optimum reached) and its options."""

from __future__ import annotations

import numpy as np
import pytest
from optimum_cases import chain, open_swap, ring

from rearrange.deadline import Deadline
from rearrange.search.dense import DenseOptions, dense_plan
from rearrange.search.dense.driver import swapped
from rearrange.search.lower_bound import lower_bound
from rearrange.search.parking import Step, reverse_steps


@pytest.mark.parametrize(
    "instance", [open_swap(), ring(6), chain(5)], ids=["swap", "ring", "chain"]
)
def test_hand_cases_meet_the_lower_bound(instance):
    found = dense_plan(instance, Deadline.after(30), np.random.default_rng(0))
    assert found.moves is not None
    assert len(found.moves) == lower_bound(instance).value


def test_swapped_exchanges_starts_and_goals():
    inst = chain(3)
    back = swapped(inst)
    assert back.starts == inst.goals and back.goals == inst.starts


def test_reverse_steps_undo_in_reverse_order():
    steps = [Step(0, ("s", 0), ("b", 0)), Step(1, ("s", 1), ("g", 1))]
    assert reverse_steps(steps) == [Step(1, ("s", 1), ("g", 1)), Step(0, ("b", 0), ("g", 0))]


@pytest.mark.parametrize(
    "bad", [{"attempts": -1}, {"noise": -0.5}, {"optimize": 1}, {"steps_per_n": 0}]
)
def test_bad_options_are_refused(bad):
    with pytest.raises(ValueError):
        DenseOptions(**bad)
