"""mRS, the monotone rearrangement solver: depth-first backtracking over the order of the moves.

At each step try every disc not yet at its goal whose walk to the goal is clear, recurse, and
undo on failure.  Unlike DFS_DP it never merges two orders that reach the same set of discs at
goal, so it may visit a subset once per order (``O(n!)``).  With the path dictionary of
:class:`~rearrange.search.dfs_dp.MonotoneSearch` as its query it is complete over the region
graph.

References
----------
M. Stilman, J.-U. Schamburek, J. Kuffner, T. Asfour, "Manipulation Planning Among Movable
Obstacles", ICRA 2007.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from rearrange.problem import Move

if TYPE_CHECKING:
    from rearrange.deadline import Deadline


def backtrack_orders(
    clear: Callable[..., tuple[int, tuple[int, ...] | None] | None],
    current: Sequence[int],
    goals: Sequence[int],
    deadline: Deadline,
    *,
    keep_reached: int = 0,
    stats: dict[str, int] | None = None,
) -> tuple[list[Move] | None, list[tuple[tuple[int, ...], list[Move]]]]:
    """mRS from any arrangement: depth-first over move sequences, undoing on failure.

    ``clear(a, b, occupied, use_blockers=False, obj=o)`` is the path dictionary's query (a
    cached walk while still clear, else the region graph's; ``obj`` the moving disc).
    Returns the moves bringing every disc from ``current`` to its goal (or ``None`` once
    every order failed) and up to ``keep_reached`` arrangements reached on the way with the
    moves that reach them (the RRT baseline grows its tree with them).  Raises
    ``DeadlineExceeded``; counts expanded nodes in ``stats["nodes"]``.
    """
    stats = stats if stats is not None else {"nodes": 1}
    pos = list(current)
    occ = 0
    for p in pos:
        occ |= 1 << p
    path: list[Move] = []
    reached: list[tuple[tuple[int, ...], list[Move]]] = []
    # frames: (remaining objects, occupied, index of the next candidate)
    stack: list[list[Any]] = [[[i for i in range(len(pos)) if pos[i] != goals[i]], occ, 0]]
    polls = 0
    while stack:
        polls += 1
        if not polls % 64:
            deadline.check()
        frame = stack[-1]
        remaining, occ, i = frame
        if not remaining:
            return list(path), reached
        if i >= len(remaining):
            stack.pop()
            if path:
                m = path.pop()
                pos[m.obj] = m.src
            continue
        frame[2] = i + 1
        o = remaining[i]
        a, b = pos[o], goals[o]
        occ_wo = occ & ~(1 << a)
        hit = clear(a, b, occ_wo, use_blockers=False, obj=o)
        if hit is None:
            continue
        stats["nodes"] = stats.get("nodes", 0) + 1
        path.append(Move(o, a, b, hit[1]))
        pos[o] = b
        if len(reached) < keep_reached:
            reached.append((tuple(pos), list(path)))
        stack.append([[x for x in remaining if x != o], occ_wo | (1 << b), 0])
    return None, reached
