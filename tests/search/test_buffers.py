"""Buffer candidates, their ranking (the paper's three tiers) and the object ranking."""

from __future__ import annotations

import numpy as np
import pytest
from nm_cases import make, swap

from rearrange.generation import generate_instance, sample_buffers
from rearrange.problem import Problem
from rearrange.search.buffers import (
    BufferTable,
    bits,
    default_buffer_count,
    overlap_masks,
    rank_objects,
)


def table_for(inst, extra=None) -> BufferTable:
    problem = Problem(inst, None if extra is None else np.asarray(extra, float))
    return BufferTable(problem, problem.graph())


def test_bits_lists_set_bits_in_order():
    assert bits(0) == []
    assert bits(0b101001) == [0, 3, 5]


def test_default_buffer_count_grows_slowly_and_is_at_least_four():
    counts = [default_buffer_count(n) for n in (1, 5, 20, 40, 100, 1000)]
    assert counts == sorted(counts)
    assert counts[0] >= 4 and counts[-1] <= 12


@pytest.mark.parametrize("seed", range(4))
def test_overlaps_are_symmetric_and_match_centre_distances(seed):
    inst = generate_instance(8, 0.3, seed=seed)
    extra = sample_buffers(inst, 3, np.random.default_rng(seed))
    problem = Problem(inst, extra)
    masks = overlap_masks(problem, problem.graph())
    plain = overlap_masks(problem)  # from distances only
    d = np.linalg.norm(problem.poses[:, None] - problem.poses[None], axis=2)
    two_r = 2 * inst.radius
    for p, mask in enumerate(masks):
        assert not (mask >> p) & 1
        for q in bits(mask):
            assert (masks[q] >> p) & 1
            assert d[p, q] < two_r * (1 + 1e-3)
        for q in range(len(masks)):
            if q != p and d[p, q] < two_r * (1 - 1e-3):
                assert (mask >> q) & 1
        assert mask == plain[p] or all(
            abs(d[p, q] - two_r) < 1e-3 * two_r for q in bits(mask ^ plain[p])
        )


def test_rank_follows_the_papers_tiers():
    # buffer 4 overlaps nothing, buffer 5 overlaps disc 1's goal
    inst = make(
        {"width": 30, "height": 10},
        1.0,
        starts=[(3, 5), (10, 5)],
        goals=[(17, 5), (24, 5)],
        buffers=[(10, 8.5), (24, 6.5)],
    )
    t = table_for(inst)
    assert t.clean_buffers == (4,)
    assert t.dirty_buffers == (5,)
    positions = (2, 1)  # disc 0 on its goal (pose 2), disc 1 on its start (pose 1)
    ranked = t.rank(positions, 1)
    # tier 1: clean buffer 4; tier 2: start of disc 0 (at goal); then free goals: none other
    # than disc 1's own (excluded); then the dirty buffer
    assert ranked == [4, 0, 5]
    assert 3 not in ranked and 1 not in ranked  # its own goal and its current pose


def test_rank_reachable_only_drops_buffers_the_disc_cannot_reach():
    # disc 1 sits in a pocket closed by disc 0; the buffer outside is unreachable for it
    inst = make(
        {"width": 20, "height": 2.5},
        1.0,
        starts=[(4, 1.25), (1.5, 1.25)],
        goals=[(12, 1.25), (15, 1.25)],
        buffers=[(18, 1.25)],
    )
    t = table_for(inst)
    start = (0, 1)
    assert 4 not in t.rank(start, 1, reachable_only=True)
    assert 4 in t.rank(start, 1, reachable_only=False)
    assert 4 in t.rank(start, 0, reachable_only=True)


def test_rank_objects_puts_the_constrained_and_constraining_first():
    inst = make(
        {"width": 30, "height": 10},
        1.0,
        starts=[(3, 5), (7, 5), (20, 5)],
        goals=[(7, 5), (3, 5), (26, 5)],
    )
    t = table_for(inst)
    assert rank_objects(t, (0, 1, 2)) == [0, 1, 2]
    assert rank_objects(t, (0, 1, 5)) == [0, 1]  # disc 2 at its goal is not ranked


def test_swap_table_has_no_clean_buffer_without_candidates():
    t = table_for(swap())
    assert t.clean_buffers == () and t.dirty_buffers == ()
    # disc 1's goal is disc 0's own centre (an empty move): only disc 1's start remains,
    # which is occupied now (so only without reachable_only)
    assert t.rank((0, 1), 0, reachable_only=True) == []
    assert t.rank((0, 1), 0, reachable_only=False) == [1]
