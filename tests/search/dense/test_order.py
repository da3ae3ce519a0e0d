"""arrival_order: precedence from walk dependencies, fewest discs parked."""

from __future__ import annotations

import numpy as np
from optimum_cases import chain, ring

from rearrange.deadline import Deadline
from rearrange.geometry.region_graph import RegionGraph
from rearrange.search.dense.order import arrival_order, walk_dependencies


def _order(instance, seconds=2.0):
    n = instance.n
    graph = RegionGraph.build(instance.free_space, instance.poses()[: 2 * n], instance.radius)
    deps = walk_dependencies(graph, n, list(range(n)), Deadline.never())
    goals = np.asarray(instance.goals, float)
    return deps, arrival_order(deps, goals, instance.free_space.bounds, seconds)


def test_a_chain_is_ordered_from_its_free_end_without_parking():
    deps, (order, parked) = _order(chain(5))
    assert parked == set()
    assert order == [4, 3, 2, 1, 0]  # each disc's goal is the next one's start
    for i in range(4):
        assert i + 1 in deps.starts_on_walk[i]


def test_a_ring_parks_exactly_one_disc():
    _, (order, parked) = _order(ring(6))
    assert len(parked) == 1 and sorted(order) == list(range(6))


def test_the_greedy_fallback_also_breaks_the_ring():
    _, (order, parked) = _order(ring(6), seconds=0.0)
    assert len(parked) >= 1 and sorted(order) == list(range(6))


def _feedback_order(instance):
    from rearrange.search.dense.order import feedback_order
    from rearrange.search.lower_bound import dependency_graph, lower_bound

    n = instance.n
    graph = RegionGraph.build(instance.free_space, instance.poses()[: 2 * n], instance.radius)
    deps = walk_dependencies(graph, n, list(range(n)), Deadline.never())
    _, edges = dependency_graph(instance)
    feedback = set(lower_bound(instance).feedback_set)
    goals = np.asarray(instance.goals, float)
    order, parked = feedback_order(deps, edges, feedback, goals, instance.free_space.bounds)
    return edges, feedback, order, parked


def test_trlb_order_is_topological_without_the_feedback_set_which_goes_last():
    edges, feedback, order, parked = _feedback_order(chain(5))
    assert feedback == parked == set() and order == [4, 3, 2, 1, 0]
    edges, feedback, order, parked = _feedback_order(ring(6))
    assert parked == feedback and len(feedback) == 1 and sorted(order) == list(range(6))
    assert order[-1] in feedback
    at = {d: k for k, d in enumerate(order)}
    for i, j in edges:  # j leaves before i arrives, unless j is parked
        assert j in feedback or at[j] < at[i]
