"""The outcome of a DFS_DP search: status, plan, and every arrangement it reached.

A state is the bit mask of events done (:mod:`~rearrange.search.dfs_dp.events`); the result
keeps, for each reached state, its parent and the move between them, so the moves to any
reached arrangement can be read back (the informed search grows its tree from them).

References
----------
R. Wang, K. Gao, D. Nakhimovich, J. Yu, K. E. Bekris, "Uniform Object Rearrangement: From
Complete Monotone Primitives to Efficient Non-Monotone Informed Search", ICRA 2021, section
"High Performance Monotone Solver" (the DP table of DFS_DP: reached arrangements and parents).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from rearrange.bits import bits
from rearrange.problem import Move

__all__ = ["SearchResult"]


@dataclass
class SearchResult:
    """The outcome of :meth:`~rearrange.search.dfs_dp.MonotoneSearch.search`.

    ``status``: ``"solved"``, ``"exhausted"`` (proof that no plan exists over the region graph),
    ``"timeout"``, ``"budget"`` (or ``"depth"`` for a depth-bounded search that left states
    unexpanded).  ``moves``: the plan when solved.  ``nodes``: states expanded.  ``reason``:
    which rule proved an ``"exhausted"``.  ``stats``: query and cache counters.
    """

    status: str
    moves: list[Move] | None
    nodes: int
    reason: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    current: tuple[int, ...] = ()  #: the arrangement the search started from
    routes: tuple[tuple[int, ...], ...] = ()  #: per object, the poses it visits in order
    event_obj: tuple[int, ...] = ()  #: per event, the object moving
    event_rank: tuple[int, ...] = ()  #: per event ``e``: it is its object's ``k``-th
    #: reached state -> (parent state, move from it), ``None`` for the root
    parents: dict[int, tuple[int, Move] | None] = field(default_factory=dict, repr=False)
    root: int = 0  #: the root state (objects without events)

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def exhausted(self) -> bool:
        return self.status == "exhausted"

    def __len__(self) -> int:  # number of reached arrangements
        return len(self.parents)

    def arrangement(self, state: int) -> tuple[int, ...]:
        """The pose of every object in the encoded ``state``."""
        phase = [0] * len(self.routes)
        for e in bits(state & ~self.root):
            phase[self.event_obj[e]] = max(phase[self.event_obj[e]], self.event_rank[e])
        return tuple(route[k] for route, k in zip(self.routes, phase, strict=True))

    def moves_to(self, state: int) -> list[Move]:
        """The moves from the root arrangement to the reached ``state``."""
        out: list[Move] = []
        link = self.parents[state]
        while link is not None:
            state, move = link
            out.append(move)
            link = self.parents[state]
        out.reverse()
        return out

    def states(self) -> list[int]:
        """Encoded states reached, in the order the search reached them."""
        return list(self.parents)

    def reached(self) -> Iterator[tuple[tuple[int, ...], list[Move]]]:
        """Every accessible arrangement reached, with the moves reaching it from the root."""
        for state in self.parents:
            yield self.arrangement(state), self.moves_to(state)
