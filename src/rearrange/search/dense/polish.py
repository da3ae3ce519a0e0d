"""Fewer transfers in a found plan: collapse a disc's runs of moves, re-time them, re-park.

:func:`~rearrange.search.shorten.shorten_moves` sends a disc straight to where its *next*
move takes it, at the time of the earlier move.  A dense plan parks discs and moves them from
spot to spot; :func:`polish_moves` looks at every *run* of consecutive moves of one disc
(``A -> x1 -> ... -> B``, the moves of the other discs interleaved) and tries, longest run
first:

* **collapse**: one move ``A -> B`` at *any* time within the run (the disc waits at ``A``
  while the others move, then goes, and stays at ``B``) -- or none at all when ``A = B``;
* **re-park**: two moves ``A -> c -> B`` through one pose ``c`` of the problem (a spot,
  start or goal) where the disc bothers none of the moves in between, replacing a run of
  three or more moves.

A change touches only the run's window: before it and after it every disc stands where it
stood, so only the window's moves are asked again.  Each other move of the window is asked
once per pose the disc may wait at (it succeeds with the disc at that pose or not), which
makes finding the feasible times a scan instead of a replay per time.  Every question is an
exact region-graph query, and the result is replayed in full
(:func:`~rearrange.search.shorten.replay_ok`) before it is returned, so it is a valid plan
of the same problem, never longer.  Deterministic (fixed scan order), stops at the deadline
with the best valid plan so far.  Discs of different sizes: ``graph`` is a
:class:`~rearrange.radius_graphs.RadiusGraphs` and each question is asked in the graph of the
disc that moves (a re-park pose only where that disc may stand).

References: the post-processing of TRLB (Gao, Feng, Yu, "Fast High-Quality Tabletop
Rearrangement in Bounded Workspace", ICRA 2022), which removes buffer visits a lifting plan
does not need; here for sliding moves on the region graph.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import TYPE_CHECKING

from rearrange.deadline import DeadlineExceeded
from rearrange.geometry.region_graph.graph import Query
from rearrange.problem import Move
from rearrange.radius_graphs import RadiusGraphs, mover_graph, query
from rearrange.search.shorten import replay_ok

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.geometry.region_graph import RegionGraph

__all__ = ["polish_moves"]

#: runs longer than this many moves of one disc are not tried as a whole
MAX_RUN = 8
#: failures and walks remembered per pair of poses (:meth:`_Polisher._known`)
MEMO = 16


def polish_moves(
    graph: RegionGraph | RadiusGraphs,
    start: Sequence[int],
    moves: Sequence[Move],
    deadline: Deadline,
    poses: Sequence[int] | None = None,
) -> list[Move]:
    """``moves`` with runs collapsed or re-parked (module docstring); never longer, valid.

    ``start[o]`` is disc ``o``'s pose before the first move; ``poses`` the poses a disc may
    be re-parked at (default: every pose of ``graph``).  Walks are dropped.  Returns
    ``moves`` unchanged (as fresh moves) if they do not replay.
    """
    plan = [Move(m.obj, m.src, m.dst) for m in moves]
    n_poses = graph.n_poses if isinstance(graph, RadiusGraphs) else len(graph.pose_face)
    spare = list(range(n_poses)) if poses is None else list(poses)
    try:
        if not replay_ok(graph, list(start), plan, deadline):
            return plan
        polisher = _Polisher(graph, list(start), list(plan), spare, deadline)
        with contextlib.suppress(DeadlineExceeded):
            polisher.run()
        best = polisher.plan
        # a last full replay: the local reasoning must never hand out an invalid plan
        return best if replay_ok(graph, list(start), best, deadline) else plan
    except DeadlineExceeded:  # no time to check: the plan as it came
        return plan


class _Polisher:
    def __init__(
        self,
        graph: RegionGraph | RadiusGraphs,
        start: list[int],
        plan: list[Move],
        poses: list[int],
        deadline: Deadline,
    ):
        self.graph = graph
        self.start = start
        self.plan = plan
        self.poses = poses
        self.deadline = deadline
        self.ats: list[list[int]] = []
        self._answers: dict[tuple[int, ...], bool] = {}
        #: (src, dst) -> blockers of failed queries, interference sets of face-to-face walks
        self._memo: dict[tuple[int, int], tuple[list[int], list[int]]] = {}
        #: discs of different sizes: the radius class of each disc (answers differ by it)
        self._class = graph.disc_class if isinstance(graph, RadiusGraphs) else None
        #: (move, disc) -> the move's mask without the disc, its query, the poses near it
        self._without: dict[tuple[int, int], tuple[int, Query | None, int]] = {}
        self._bases: dict[tuple[int, int, int], tuple[Query | None, int]] = {}
        #: runs that could not be improved: (arrangement at the run, its moves)
        self._failed: set[tuple[tuple[int, ...], tuple[tuple[int, int, int], ...]]] = set()
        self._arrangements()

    def _query(self, src: int, dst: int, mask: int, obj: int) -> bool:
        """The region graph's answer for disc ``obj``, remembered: the same questions recur
        across runs.  Discs of one size: first read off earlier answers between the same
        poses (:meth:`_known`)."""
        key = (src, dst, mask) if self._class is None else (src, dst, mask, self._class[obj])
        ok = self._answers.get(key)
        if ok is None:
            if self._class is not None:
                ok = query(self.graph, src, dst, mask, obj).ok
            else:
                ok = self._ask(src, dst, mask).ok
            self._answers[key] = ok
        return ok

    def _ask(self, src: int, dst: int, mask: int) -> Query:
        """The graph's query (discs of one size), or an answer read off earlier queries
        between the same poses (:meth:`_known`), whose walk (``touched``) is as valid."""
        q = self._known(src, dst, mask)
        if q is None:
            q = self.graph.query(src, dst, mask)
            self._learn(src, dst, mask, q)
        return q

    def _known(self, src: int, dst: int, mask: int) -> Query | None:
        """The answer from earlier queries between ``src`` and ``dst`` (discs of one size),
        or ``None``: a failure's blockers all in ``mask`` fail it too (the query's
        contract); a walk from ``src``'s face to ``dst``'s whose faces ``mask`` leaves
        free (and free end faces) makes it succeed (no walk of faces is given)."""
        fails, walks = self._memo.get((src, dst), ((), ()))
        for blockers in fails:
            if blockers & ~mask == 0:
                return Query(False, blockers=blockers)
        labels, pose_face = self.graph.labels, self.graph.pose_face
        fs, fd = pose_face[src], pose_face[dst]
        if fs < 0 or fd < 0 or (labels[fs] | labels[fd]) & mask:
            return None  # the ends need their escapes: ask the graph
        for touched in walks:
            if touched & mask == 0:
                return Query(True, touched=touched)
        return None

    def _learn(self, src: int, dst: int, mask: int, q: Query) -> None:
        """Remember ``q`` (the answer with ``mask``) for :meth:`_known`."""
        fails, walks = self._memo.setdefault((src, dst), ([], []))
        if not q.ok:
            if q.blockers and len(fails) < MEMO:
                fails.append(q.blockers)
        else:
            labels, pose_face = self.graph.labels, self.graph.pose_face
            ends = labels[pose_face[src]] | labels[pose_face[dst]]
            if not ends & mask and len(walks) < MEMO:  # a walk from face to face
                walks.append(q.touched)

    def _base(self, src: int, dst: int, rest: int) -> tuple[Query | None, int]:
        """The query of a move (discs of one size) with ``rest`` occupied (``None``: ``src``
        taken) and the poses whose discs would touch its walk or its end faces, remembered."""
        key = (src, dst, rest)
        found = self._bases.get(key)
        if found is None:
            q = self._ask(src, dst, rest) if not (rest >> src) & 1 else None
            near = 0
            if q is not None and q.ok:
                labels, pose_face = self.graph.labels, self.graph.pose_face
                near = q.touched | labels[pose_face[src]] | labels[pose_face[dst]]
            found = self._bases[key] = (q, near)
        return found

    def _without_disc(self, u: int, obj: int) -> tuple[int, Query | None, int]:
        """Move ``u``'s mask without its mover and ``obj``, a query of it, the poses near
        its walk (discs of one size), remembered per move.

        Where ``obj`` covers neither end face of the move, the walk of the move as planned
        (every other disc standing) serves: it avoids the smaller mask too, and its ends
        escape the same discs, so :meth:`_ok` gives the same answers with it; one query per
        move instead of one per move and disc."""
        key = (u, obj)
        base = self._without.get(key)
        if base is not None:
            return base
        self.deadline.check()
        m = self.plan[u]
        at = self.ats[u]
        rest = 0
        for j, p in enumerate(at):
            if j != m.obj and j != obj:
                rest |= 1 << p
        labels, pose_face = self.graph.labels, self.graph.pose_face
        bit = 1 << at[obj]
        fs, fd = pose_face[m.src], pose_face[m.dst]
        q = None
        if fs >= 0 and fd >= 0 and not (labels[fs] | labels[fd]) & bit and not (rest >> m.src) & 1:
            planned, near = self._base(m.src, m.dst, rest | bit)
            if planned is not None and planned.ok:
                q = planned
        if q is None:
            q, near = self._base(m.src, m.dst, rest)
        base = self._without[key] = (rest, q, near)
        return base

    def _arrangements(self) -> None:
        self._without.clear()  # move numbers change with the plan
        at = list(self.start)
        self.ats = []
        for m in self.plan:
            self.ats.append(list(at))
            at[m.obj] = m.dst
        self.ats.append(at)

    def _ok(self, u: int, obj: int, pose: int) -> bool:
        """Does move ``u`` (of another disc) succeed with ``obj`` standing at ``pose``?

        Answered from the move's query without ``obj`` where that decides it (the same
        answer as the full query): it fails for every superset of its blockers, and its
        walk stays valid when ``pose`` covers none of its faces nor the end faces (then
        the ends escape the same discs).  The full query only where ``pose`` is near.
        """
        m = self.plan[u]
        at = self.ats[u]
        if self._class is not None:  # discs of different sizes: the full query, mover's graph
            mask = 0
            for j, p in enumerate(at):
                if j != m.obj:
                    mask |= 1 << (pose if j == obj else p)
            if (mask >> m.src) & 1:
                return False
            return self._query(m.src, m.dst, mask, m.obj)
        rest, q, near = self._without_disc(u, obj)
        bit = 1 << pose
        if pose == m.src or q is None:
            return False
        if not q.ok or rest & bit:
            return q.ok  # fails with more discs too; or pose taken already: the same mask
        if not near & bit:
            return True
        return self._query(m.src, m.dst, rest | bit, m.obj)

    def _waiting_answers(self, obj: int, waits: list[int]) -> tuple[int, int] | None:
        """What :meth:`_ok` answers for the moves ``waits`` with ``obj`` waiting at any pose,
        as masks: ``None`` when one of them fails wherever ``obj`` waits, else ``(refused,
        asked)``: the poses where one fails for sure (a move's source), and the poses where
        some answer needs its full query; every other pose succeeds for all of them.
        Discs of different sizes: every pose is asked (:meth:`_ok` has no shortcut there)."""
        if self._class is not None:
            return 0, -1
        refused = asked = 0
        for u in waits:
            rest, q, near = self._without_disc(u, obj)
            if q is None or not q.ok:
                return None
            refused |= 1 << self.plan[u].src
            asked |= near & ~rest
        return refused, asked & ~refused

    def _own_ok(self, at_index: int, obj: int, src: int, dst: int) -> bool:
        """Does ``obj`` get from ``src`` to ``dst`` with the others as before move ``at_index``?"""
        if src == dst:
            return True
        at = self.ats[at_index]
        mask = 0
        for j, p in enumerate(at):
            if j != obj:
                mask |= 1 << p
        if (mask >> src) & 1 or (mask >> dst) & 1:
            return False
        return self._query(src, dst, mask, obj)

    def run(self) -> None:
        improved = True
        while improved:
            improved = False
            k = 0
            while k < len(self.plan):
                self.deadline.check()
                if self._improve_at(k):
                    improved = True
                    self._arrangements()
                    continue  # the same place again
                k += 1

    def _improve_at(self, k: int) -> bool:
        plan = self.plan
        obj = plan[k].obj
        own = [i for i in range(k, len(plan)) if plan[i].obj == obj][:MAX_RUN]
        if len(own) < 2:
            return False
        # the answer depends only on the arrangement at k and the moves up to the run's end:
        # a run that failed before, unchanged, fails again (later passes ask only new ones)
        key = (tuple(self.ats[k]), tuple((m.obj, m.src, m.dst) for m in plan[k : own[-1] + 1]))
        if key in self._failed:
            return False
        for last in range(len(own) - 1, 0, -1):
            if self._collapse(obj, own[: last + 1]):
                return True
            if last >= 2 and self._repark(obj, own[: last + 1]):
                return True
        self._failed.add(key)
        return False

    def _window(self, obj: int, own: list[int]) -> list[int]:
        return [u for u in range(own[0], own[-1] + 1) if self.plan[u].obj != obj]

    def _replace(self, obj: int, own: list[int], new: list[tuple[int, Move]]) -> bool:
        """Drop ``obj``'s moves ``own`` and put each new move right before window move
        number ``s`` (``s = len(window)``: after the window), if the window still replays
        to the same arrangement."""
        window = self._window(obj, own)
        ends = own[-1] + 1
        middle: list[Move] = []
        for s, u in enumerate(window):
            middle.extend(m for t, m in new if t == s)
            middle.append(self.plan[u])
        middle.extend(m for t, m in new if t == len(window))
        at = list(self.ats[own[0]])
        if not self._replay(at, middle) or at != self.ats[ends]:
            return False
        self.plan[own[0] : ends] = middle
        return True

    def _replay(self, at: list[int], moves: list[Move]) -> bool:
        """:func:`~rearrange.search.shorten.replay_ok` with the remembered answers
        (:meth:`_query`); the whole plan is replayed once more by :func:`polish_moves`."""
        for m in moves:
            self.deadline.check()
            if at[m.obj] != m.src:
                return False
            mask = 0
            for j, p in enumerate(at):
                if j != m.obj:
                    mask |= 1 << p
            if (mask >> m.src) & 1 or not self._query(m.src, m.dst, mask, m.obj):
                return False
            at[m.obj] = m.dst
        return True

    def _prefix_suffix(self, obj: int, window: list[int], a: int, b: int) -> tuple[int, int]:
        """How many window moves succeed from the front with ``obj`` at ``a``, and from
        where on all succeed with it at ``b``."""
        fa = 0
        while fa < len(window) and self._ok(window[fa], obj, a):
            fa += 1
        lb = len(window)
        while lb > 0 and self._ok(window[lb - 1], obj, b):
            lb -= 1
        return fa, lb

    def _index(self, own: list[int], window: list[int], s: int) -> int:
        return window[s] if s < len(window) else own[-1] + 1

    def _collapse(self, obj: int, own: list[int]) -> bool:
        plan = self.plan
        a, b = plan[own[0]].src, plan[own[-1]].dst
        window = self._window(obj, own)
        fa, lb = self._prefix_suffix(obj, window, a, b)
        if a == b:
            return fa == len(window) and self._replace(obj, own, [])
        for s in range(fa, lb - 1, -1):  # latest time first: the disc waits where it is
            if self._own_ok(self._index(own, window, s), obj, a, b) and self._replace(
                obj, own, [(s, Move(obj, a, b))]
            ):
                return True
        return False

    def _repark(self, obj: int, own: list[int]) -> bool:
        plan = self.plan
        a, b = plan[own[0]].src, plan[own[-1]].dst
        window = self._window(obj, own)
        fa, lb = self._prefix_suffix(obj, window, a, b)
        lo, hi = min(fa, lb), lb  # obj must wait at c through window moves lo .. hi-1
        used = {plan[i].dst for i in own}
        # poses some other disc stands on while obj would wait: c must not touch them
        busy = 0
        for t in range(self._index(own, window, lo), self._index(own, window, hi) + 1):
            for j, p in enumerate(self.ats[t]):
                if j != obj:
                    busy |= 1 << p
        own_graph = mover_graph(self.graph, obj)
        labels, pose_face = own_graph.labels, own_graph.pose_face
        waits = [window[s] for s in range(lo, hi)]
        settled = self._waiting_answers(obj, waits)
        if settled is None:
            return False  # a move of the wait fails wherever obj waits
        refused, asked = settled
        for c in self.poses:
            if c in used or c == a or pose_face[c] < 0:
                continue
            if labels[pose_face[c]] & busy & ~(1 << c):
                continue
            self.deadline.check()
            bit = 1 << c
            if refused & bit:
                continue
            if asked & bit and not all(self._ok(u, obj, c) for u in waits):
                continue
            s1 = lo
            while not self._own_ok(self._index(own, window, s1), obj, a, c):
                s1 -= 1  # go to c earlier
                if s1 < 0 or not self._ok(window[s1], obj, c):
                    break
            else:
                s2 = hi
                while not self._own_ok(self._index(own, window, s2), obj, c, b):
                    if s2 >= len(window) or not self._ok(window[s2], obj, c):
                        break
                    s2 += 1  # leave c later
                else:
                    new = [(s1, Move(obj, a, c)), (s2, Move(obj, c, b))]
                    if self._replace(obj, own, new):
                        return True
        return False
