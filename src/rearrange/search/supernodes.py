"""Super nodes: the arrangements monotone moves reach from a root, kept as pending routes.

A *perturbation* ``P(o, b)`` parks disc ``o`` on buffer ``b``; the arrangement it produces
roots a *super node*: every arrangement reachable from it by monotone moves.  A super node is
stored as the start plus its perturbations as *pending routes* of the routed search
(:class:`~rearrange.search.routed.RoutedSearch`), so one local search from the start covers
every member.  This module holds what the searches over super nodes share: a cheap member
(:func:`greedy_execution`), the dependency cycles that bound the perturbations still needed
(:func:`dependency_cycles`), the object ranking built on them (:func:`ranked_objects`) and the
paper's random super-node tree (:func:`grow_super_nodes`, the ``supernode_rrt`` baseline).

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021.
R. E. Tarjan, "Depth-first search and linear graph algorithms", SIAM J. Computing, 1972.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rearrange.bits import bits
from rearrange.deadline import DeadlineExceeded
from rearrange.problem import Move
from rearrange.search.buffers import BufferTable, rank_objects
from rearrange.search.routed import Arrangement, RoutedSearch, RouteKey, add_visit, route_dict

if TYPE_CHECKING:
    import numpy as np

    from rearrange.deadline import Deadline

#: Route keys remembered as tried (about 200 bytes each); past this the memory restarts, so
#: a repeated choice is searched again (same answer, more time).
MAX_SEEN = 1_000_000


def greedy_execution(
    search: RoutedSearch, root: Arrangement, routes: dict[int, tuple[int, ...]]
) -> tuple[Arrangement, list[Move]]:
    """Move discs to their next route pose (buffer, then goal) while any can go.

    A cheap member of the super node: the starts and goals it frees are buffer candidates
    for the next perturbation.  Returns the arrangement reached and the moves made.  Path
    queries go through the core's caches.
    """
    n = search.n
    pos = list(root)
    todo = [[*routes.get(o, ()), n + o] for o in range(n)]
    for o in range(n):
        while todo[o] and todo[o][0] == pos[o]:
            todo[o].pop(0)
    occ = 0
    for p in pos:
        occ |= 1 << p
    clear = search.core.clear
    moves: list[Move] = []
    progress = True
    while progress:
        progress = False
        for o in range(n):
            if not todo[o]:
                continue
            a, b = pos[o], todo[o][0]
            if (occ >> b) & 1:
                continue
            hit = clear(a, b, occ & ~(1 << a), obj=o)
            if hit is not None:
                occ = (occ & ~(1 << a)) | (1 << b)
                pos[o] = b
                todo[o].pop(0)
                moves.append(Move(o, a, b, hit[1]))
                progress = True
    return tuple(pos), moves


def dependency_cycles(
    table: BufferTable, positions: Arrangement, exclude: int = 0
) -> tuple[int, int]:
    """Mask of the discs on a dependency cycle among the discs not at goal, and the count of
    such cycles (strongly connected components with a cycle); discs in ``exclude`` (a mask)
    are left out.

    Disc ``j`` depends on ``i`` when ``i``'s current pose overlaps ``j``'s goal (``i`` must
    leave first).  Discs that each move once, straight to their goals, cannot all be on one
    cycle of these dependencies: one of them must be parked elsewhere first.  The components
    are disjoint, so their count is a lower bound on the discs still to be perturbed.
    """
    n = table.n
    todo = [i for i in range(n) if positions[i] != n + i and not (exclude >> i) & 1]
    where = {positions[i]: i for i in todo}
    succ: dict[int, list[int]] = {}
    for j in todo:
        succ[j] = [
            where[p]
            for p in bits(table.overlap[n + j])
            if p in where
            and where[p] != j
            and (table.exact is None or table.exact(j, n + j, where[p], p))
        ]
    # Tarjan's strongly connected components (iterative)
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    stack: list[int] = []
    on: set[int] = set()
    out = 0
    count = 0
    counter = 0
    for v0 in todo:
        if v0 in index:
            continue
        work = [(v0, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on.add(v)
            if i < len(succ[v]):
                work.append((v, i + 1))
                w = succ[v][i]
                if w not in index:
                    work.append((w, 0))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    count += 1
                    for w in comp:
                        out |= 1 << w
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return out, count


def ranked_objects(table: BufferTable, positions: Arrangement) -> list[int]:
    """Discs not at goal: those on dependency cycles first, then by dependency degree."""
    ring = dependency_cycles(table, positions)[0]
    objs = rank_objects(table, positions)
    return [o for o in objs if (ring >> o) & 1] + [o for o in objs if not (ring >> o) & 1]


def grow_super_nodes(
    search: RoutedSearch,
    deadline: Deadline,
    rng: np.random.Generator,
    max_super_nodes: int = 100_000,
) -> tuple[list[Move] | None, dict[str, Any]]:
    """Random super node, random perturbation, EDFS_DP from the start (the paper's baseline).

    Each iteration picks a super node uniformly, adds a random perturbation (a random disc
    not at its goal, a random candidate pose) and runs the routed search; a failure adds the
    new super node, up to ``max_super_nodes`` (then the tree stops growing; the perturbations
    of its nodes are still drawn).  Tried routes are remembered up to :data:`MAX_SEEN`.
    Returns the plan (``None`` when the deadline passed first) and counts.
    """
    n = search.n
    nodes: list[RouteKey] = [()]
    seen: set[RouteKey] = {()}
    iterations = 0
    found: list[Move] | None = None
    try:
        res = search.run(search.start, None, deadline)
        if res.solved:
            found = list(res.moves or [])
        while found is None:
            deadline.check()
            iterations += 1
            routes0 = nodes[int(rng.integers(len(nodes)))]
            o = int(rng.integers(n))
            b = int(rng.integers(search.problem.n_poses))
            if b == n + o or b == search.start[o] or search.start[o] == n + o:
                continue
            routes = add_visit(routes0, o, b)
            if routes in seen:
                continue
            if len(seen) >= MAX_SEEN:
                seen.clear()  # bounded memory: a repeat now costs a search, not an answer
            seen.add(routes)
            res = search.run(search.start, route_dict(routes), deadline)
            if res.solved:
                found = list(res.moves or [])
            elif len(nodes) < max_super_nodes:
                nodes.append(routes)
    except DeadlineExceeded:
        pass
    return found, {"super_nodes": len(nodes), "iterations": iterations}
