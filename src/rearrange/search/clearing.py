"""``clearing``: a greedy search for dense instances that parks discs anywhere in free space.

Why
---
At density 0.3 and beyond most discs of a random instance cannot move at all at the start:
their neighbours leave no passage ``2r`` wide.  Plans then need many buffers, and buffers
sampled once before the search (what the informed search and the RRT baselines use) are
rarely where a disc can go when it must make room.  This planner chooses every buffer *when it
is needed*, among the faces of the region graph of the arrangement at hand: any point of a
face whose label holds no occupied pose is a legal place to park, and the faces a disc can
reach are known exactly.

How
---
The search works on concrete arrangements (each disc's centre).  At every step it

1. builds the region graph of the current centres, the goals and *spots*: one well-cleared
   point in each face that is free (or covered only by the disc that would park there),
   spread at least ``r`` apart, fewest unfinished goals covered first (found in the previous
   step's graph, whose circles hold every current centre, so one build per step suffices);
2. tries to finish monotonically from there (:class:`~rearrange.search.dfs_dp.MonotoneSearch`
   within a small node budget); a plan ends the search;
3. otherwise measures the *blockage*: for each disc not at its goal, a minimum-constraint
   walk (:func:`~rearrange.search.walks.min_constraint_walk`) to its goal; the potential sums
   over those discs 1 + the discs on the walk + half the other unfinished goals on it;
4. scores every direct move (a disc whose walk is clear goes to its goal; last if its goal
   lies on another disc's walk, which should pass first) and every parking move (a disc on
   someone's walk goes to a spot it can reach) by the change of the potential, estimated
   from the walks (a disc that leaves stops blocking the walks it was on; a spot blocks the
   walks that pass within ``2r`` of it; the moved disc's own walk is recomputed for the best
   few), and makes the best move, ties broken by the seeded generator.  Arrangements already
   visited are not entered again;
5. on a plateau (``patience`` steps without progress) it *focuses* on one blocked disc: its
   blockers are parked off its walk one by one and pinned there (walks avoid them), a
   blocker that cannot reach such a spot gets its own way cleared first (two levels deep),
   and the disc goes home.

After ``steps_per_n * n`` moves without a plan it restarts from the starts with the
generator's next draws, until the deadline (or ``attempts`` attempts; 100 without a time
limit, after which it reports ``infeasible``: not a proof).  The search is *incomplete* and
not optimal: it is what lets dense instances be solved at all; the informed search hands
over to it when its own buffers do not suffice.  Moves are
returned on a :class:`~rearrange.problem.Problem` that holds the parking spots used as extra
buffers (:attr:`PlannerResult.problem`), so path realization and the exact checker see them.
With ``shorten`` (the default) the detours the greedy moves leave are merged afterwards
(:mod:`rearrange.search.shorten`: typically 20 to 40 % fewer transfers at density 0.3).

Discs of different sizes
------------------------
Each step's graph is then one region graph per radius (:mod:`.clearing_radii`): every query,
walk and reachable set of disc ``i`` is asked in the graph of radius ``r_i``, where disc ``j``
standing at its centre is the obstacle ``r_i + r_j``; spots are sampled in the graph of the
largest radius (up to half of them: they hold any disc), then of the smallest; a spot counts
with the largest radius until a disc parks there, and with that disc's radius in the plan's
problem.  Uniform instances take the very same steps as before.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely

from rearrange.bits import bits
from rearrange.deadline import Deadline
from rearrange.geometry.region_graph import RegionGraph
from rearrange.radius_graphs import mover_graph, query, reachable_poses
from rearrange.search.clearing_blockage import Blockage
from rearrange.search.clearing_radii import spots_problem, step_graphs
from rearrange.search.dfs_dp import MonotoneSearch
from rearrange.search.parking import (
    ParkedPlan,
    Place,
    Step,
    deep_point,
    steps_problem,
    steps_to_moves,
)
from rearrange.search.shorten import shorten_moves
from rearrange.search.walks import min_constraint_walk

if TYPE_CHECKING:
    from rearrange.instance import Instance
    from rearrange.radius_graphs import RadiusGraphs

    StepGraph = RegionGraph | RadiusGraphs

__all__ = ["ClearingOptions", "ClearingSearch", "clearing_plan"]


@dataclass
class _Previous:
    """The previous step's graph, what is occupied in its pose indices now (and by which
    disc), its spots, and the pose the moved disc left."""

    graph: StepGraph
    occupied: int
    disc_on: dict[int, int]
    spots: list[tuple[float, float]]
    freed: int


@dataclass
class ClearingOptions:
    """The parameters of :class:`ClearingSearch` (and of the ``clearing`` planner)."""

    steps_per_n: int = 10  # moves per attempt, times n, before a restart
    monotone_nodes: int = 2000  # node budget of each attempt to finish monotonically
    spots: int = 0  # parking spots per step (0: max(24, n))
    refine: int = 8  # parking moves whose own walk is recomputed per step
    block_weight: float = 1.0  # weight of one blocker in the potential
    finish_bonus: float = 1.0  # extra reward of a disc reaching its goal
    goal_weight: float = 0.5  # weight of another unfinished goal on a disc's walk
    patience: int = 4  # steps without progress before clearing one disc's walk
    focus_tries: int = 6  # discs tried then, fewest blockers first
    attempts: int = 0  # attempts before giving up (0: until the deadline; 100 without one)
    shorten: bool = True  # merge detours afterwards (rearrange.search.shorten)


class _Arrangement:
    """Concrete centres of every disc and the place each stands on."""

    def __init__(self, instance: Instance) -> None:
        self.n = instance.n
        goals = np.asarray(instance.goals, dtype=float)
        self.centres = np.asarray(instance.starts, dtype=float).copy()
        self.places: list[Place] = [("s", i) for i in range(self.n)]
        for i in range(self.n):
            if np.array_equal(self.centres[i], goals[i]):
                self.places[i] = ("g", i)

    def at_goal(self, i: int) -> bool:
        return self.places[i] == ("g", i)

    def key(self) -> bytes:
        """The arrangement's identity: its centres (spots made anew keep their place)."""
        return np.round(self.centres, 6).tobytes()

    def key_after(self, obj: int, xy) -> bytes:
        """:meth:`key` once ``obj`` stands at ``xy``."""
        centres = self.centres.copy()
        centres[obj] = xy
        return np.round(centres, 6).tobytes()


class ClearingSearch:
    """The greedy clearing search of the module docstring, over one instance."""

    def __init__(
        self,
        instance: Instance,
        rng: np.random.Generator,
        deadline: Deadline,
        options: ClearingOptions | None = None,
    ) -> None:
        self.instance = instance
        self.rng = rng
        self.deadline = deadline
        self.opts = opts = options or ClearingOptions()
        self.n = instance.n
        #: discs of different sizes: each move decided in the mover's graph (clearing_radii)
        self.mixed = instance.radius is None
        radii = [float(r) for r in instance.radii] if self.mixed else []
        self.r = min(radii) if self.mixed else float(instance.radius)
        self.space = instance.free_space
        #: the radii spots are sampled for, each with the number of spots chosen up to it
        max_spots = opts.spots or max(24, self.n)
        self.spot_radii = (
            [(max(radii), max_spots // 2), (self.r, max_spots)]
            if self.mixed
            else [(self.r, max_spots)]
        )
        self._spaces = {self.r: self.space}
        self.goals_xy = np.asarray(instance.goals, dtype=float)
        # without a deadline a hopeless instance must still end
        unbounded = not math.isfinite(deadline.at)
        self.attempts = opts.attempts or (100 if unbounded else 1 << 62)
        self.spot_xy: list[tuple[float, float]] = []  # every parking spot used, by index
        self.spot_owner: list[int] = []  # the disc parked on each spot
        self.stats = {"steps": 0, "restarts": 0, "graphs": 0, "monotone_calls": 0}

    # ------------------------------------------------------------------ driver
    def run(self) -> list[Step] | None:
        """Moves from the starts to the goals, or ``None`` after :attr:`attempts` attempts.

        Raises ``DeadlineExceeded`` when the deadline passes first.
        """
        for _ in range(self.attempts):
            steps = self._attempt()
            if steps is not None:
                return steps
            self.stats["restarts"] += 1
        return None

    def _attempt(self) -> list[Step] | None:
        arr = _Arrangement(self.instance)
        visited = {arr.key()}
        steps: list[Step] = []
        last_obj = -1
        focus: int | None = None  # the disc whose walk is being cleared, on a plateau
        pinned: set[int] = set()  # the blockers parked off the focus's walk
        best = (0, -math.inf)  # (discs at goal, -blockage): the progress made so far
        since_best = 0
        prev = None
        for _ in range(self.opts.steps_per_n * self.n):
            self.deadline.check()
            graph, spot_places = self._graph(arr, prev)
            finish = self._finish(graph, arr, spot_places)
            if finish is not None:
                return steps + finish
            blk = self._walks(graph, arr)
            if blk is None:
                return None  # some goal is out of reach whatever the others do
            potential = blk.total()
            at_goal = self.n - len(blk.touched)
            if (at_goal, -potential) > best:
                best, since_best = (at_goal, -potential), 0
            else:
                since_best += 1
            move = None
            if focus is None and since_best >= self.opts.patience:
                since_best = 0
                for j in self._focus_order(blk)[: self.opts.focus_tries]:
                    move = self._focus_move(graph, arr, spot_places, blk, j, set())
                    if move is not None:
                        focus, pinned = j, set()
                        break
            elif focus is not None:
                move = self._focus_move(graph, arr, spot_places, blk, focus, pinned)
            if focus is not None:
                if move is None or move[0] == focus:
                    focus = None  # done, or stuck: back to the greedy moves
                else:
                    pinned.add(move[0])
            if move is None:
                move = self._choose(graph, arr, spot_places, blk, visited, last_obj)
            if move is None:
                return None
            obj, pose = move
            n = self.n
            disc_on = {i: i for i in range(n) if i != obj}
            disc_on[pose] = obj
            occupied = ((1 << n) - 1) & ~(1 << obj) | (1 << pose)
            prev = _Previous(graph, occupied, disc_on, spot_places, obj)
            dst = self._place_of(pose, spot_places, obj)
            steps.append(Step(obj, arr.places[obj], dst))
            arr.places[obj] = dst
            arr.centres[obj] = self._xy(dst)
            visited.add(arr.key())
            last_obj = obj
            self.stats["steps"] += 1
        return None

    # ------------------------------------------------------------------ places and graphs
    def _xy(self, place: Place) -> np.ndarray:
        kind, i = place
        if kind == "s":
            return np.asarray(self.instance.starts[i], dtype=float)
        if kind == "g":
            return self.goals_xy[i]
        return np.asarray(self.spot_xy[i], dtype=float)

    def _place_of(self, pose: int, spot_places: list[tuple[float, float]], obj: int) -> Place:
        """The place of ``pose`` for disc ``obj``; a spot becomes a new one, ``obj``'s."""
        n = self.n
        if n <= pose < 2 * n:
            return ("g", pose - n)
        self.spot_xy.append(spot_places[pose - 2 * n])
        self.spot_owner.append(obj)
        return ("b", len(self.spot_xy) - 1)

    def _build(self, centres: np.ndarray, spots: list[tuple[float, float]]) -> StepGraph:
        """The graph of one step: one region graph, or one per radius (discs of different
        sizes, :func:`~rearrange.search.clearing_radii.step_graphs`)."""
        self.stats["graphs"] += 1
        if self.mixed:
            return step_graphs(self.instance, centres, np.asarray(spots, dtype=float))
        poses = np.vstack([centres, self.goals_xy, np.asarray(spots, dtype=float).reshape(-1, 2)])
        return RegionGraph.build(self.space, poses, self.r, self.deadline)

    def _space_for(self, r: float):
        """Where the centre of a disc of radius ``r`` may be."""
        if r not in self._spaces:
            self._spaces[r] = self.instance.free_space_for(r)
        return self._spaces[r]

    def _graph(
        self, arr: _Arrangement, prev: _Previous | None
    ) -> tuple[StepGraph, list[tuple[float, float]]]:
        """The region graph of the current centres (poses ``0..n-1``), the goals and spots.

        After the first step the spots come from the previous step's graph (its circles hold
        every current centre, so one build per step suffices): the old spots still clear,
        plus new ones in the faces the moved disc has just left.
        """
        n = self.n
        if prev is None:
            first = self._build(arr.centres, [])
            spots = self._spots(first, (1 << n) - 1, {i: i for i in range(n)}, arr, [], -1)
        else:
            kept = [p for p in prev.spots if self._spot_ok(p, arr.centres, self.r)]
            spots = self._spots(prev.graph, prev.occupied, prev.disc_on, arr, kept, prev.freed)
        return self._build(arr.centres, spots), spots

    def _spot_ok(self, p: tuple[float, float], centres: np.ndarray, r: float) -> bool:
        """Clear of every disc for a disc of radius ``r``, or inside one disc's circle but
        not on top of it."""
        d = np.hypot(centres[:, 0] - p[0], centres[:, 1] - p[1])
        if self.mixed:
            near = d < (r + np.asarray(self.instance.radii, dtype=float)) * (1 + 1e-3)
        else:
            near = d < 2 * self.r * (1 + 1e-3)
        return near.sum() == 0 or (near.sum() == 1 and d[near][0] >= 0.1 * r)

    def _spots(
        self,
        graph: StepGraph,
        occupied: int,
        disc_on: dict[int, int],
        arr: _Arrangement,
        kept: list[tuple[float, float]],
        freed: int,
    ) -> list[tuple[float, float]]:
        """Parking spots: ``kept`` plus a well-cleared point in faces at most one disc covers.

        Only faces covered by pose ``freed`` are looked at when it is given (``>= 0``).  Faces
        covering fewer unfinished goals, then fewer poses, come first; each gives its pole of
        inaccessibility, kept when :meth:`_spot_ok` and at least ``r`` from the other spots.
        Discs of different sizes: first in the graph of the largest radius (up to half the
        spots), then of the smallest, each with its own ``r`` (:attr:`spot_radii`).
        """
        n = self.n
        unfinished_goals = sum(1 << (n + i) for i in range(n) if not arr.at_goal(i))
        chosen = list(kept)
        for r, limit in self.spot_radii:
            g = graph.problem.graph_for_radius(r, self.deadline) if self.mixed else graph
            space = self._space_for(r)
            cands = [
                ((label & unfinished_goals).bit_count(), label.bit_count(), f)
                for f, label in enumerate(g.labels)
                if (freed < 0 or (label >> freed) & 1) and (label & occupied).bit_count() <= 1
            ]
            cands.sort()
            for _, _, f in cands:
                if len(chosen) >= limit:
                    break
                self.deadline.check()
                poly = g.face_polygon(f)
                if poly.is_empty or poly.area <= 0:
                    continue
                p = deep_point(poly, r)
                if p is None or not space.contains(shapely.Point(p)):
                    continue
                if any(math.hypot(p[0] - x, p[1] - y) < r for x, y in chosen):
                    continue
                if self._spot_ok(p, arr.centres, r):
                    chosen.append(p)
        return chosen

    # ------------------------------------------------------------------ one step
    def _finish(
        self, graph: StepGraph, arr: _Arrangement, spot_places: list[tuple[float, float]]
    ) -> list[Step] | None:
        """Monotone moves from here to the goals, when a small search finds them."""
        n = self.n
        current = [n + i if arr.at_goal(i) else i for i in range(n)]
        search = MonotoneSearch(graph, [n + i for i in range(n)])
        self.stats["monotone_calls"] += 1
        res = search.search(current, deadline=self.deadline, max_nodes=self.opts.monotone_nodes)
        if res.status == "timeout":
            self.deadline.check()
        if not res.solved:
            return None
        out = []
        for m in res.moves or []:
            src = arr.places[m.obj] if m.src < n else self._place_of(m.src, spot_places, m.obj)
            out.append(Step(m.obj, src, self._place_of(m.dst, spot_places, m.obj)))
        return out

    def _walks(self, graph: StepGraph, arr: _Arrangement) -> Blockage | None:
        """Every unfinished disc's minimum-constraint walk home, or ``None`` if one has none.

        Walks count the other discs and the other unfinished goals alike, so they avoid the
        places that will be taken later as well as those taken now.
        """
        n = self.n
        occupied = (1 << n) - 1
        unfinished = [j for j in range(n) if not arr.at_goal(j)]
        goals = sum(1 << (n + j) for j in unfinished)
        out = Blockage(occupied, goals, self.opts.block_weight, self.opts.goal_weight)
        for j in unfinished:
            found = min_constraint_walk(
                mover_graph(graph, j), j, n + j, out.counted(j), deadline=self.deadline
            )
            if found is None:
                return None
            out.touched[j] = found[1]
        return out

    def _focus_order(self, blk: Blockage) -> list[int]:
        """The blocked discs, fewest blockers first (ties: the seeded generator)."""
        stuck = [j for j in blk.touched if blk.blocked(j)]
        keys = {j: (blk.blocked(j).bit_count(), self.rng.random()) for j in stuck}
        return sorted(stuck, key=keys.__getitem__)

    def _parking(
        self,
        graph: StepGraph,
        arr: _Arrangement,
        n_spots: int,
        blk: Blockage,
        movers: set[int],
        avoid: int = 0,
    ) -> list[tuple[float, int, int]]:
        """Scored parking moves ``(score, disc, spot pose)`` of ``movers``, best first.

        Spots on the poses of ``avoid`` are left out.  The moved disc's own walk from the
        spot is recomputed for the :attr:`refine` best rough scores.
        """
        n = self.n
        spot_mask = (((1 << n_spots) - 1) << (2 * n)) & ~avoid
        rough: list[tuple[float, int, int]] = []
        for k in movers:
            reach = reachable_poses(graph, k, blk.occupied & ~(1 << k), k) & spot_mask
            own = -blk.cost(k) if k in blk.touched else 1.0  # its own walk, found below
            for c in bits(reach):
                noise = 0.1 * self.rng.random()
                rough.append((blk.others_change(k, c) + own + noise, k, c))
        rough.sort()
        out = []
        for score, k, c in rough[: self.opts.refine]:
            found = min_constraint_walk(
                mover_graph(graph, k), c, n + k, blk.counted(k), deadline=self.deadline
            )
            if found is not None:
                out.append((score + blk.walk_cost(found[1], k), k, c))
        out.sort()
        return out

    def _choose(
        self,
        graph: StepGraph,
        arr: _Arrangement,
        spot_places: list[tuple[float, float]],
        blk: Blockage,
        visited: set[bytes],
        last_obj: int,
    ) -> tuple[int, int] | None:
        """The greedy move ``(object, destination pose)`` that most lowers the potential."""
        n = self.n
        options: list[tuple[float, int, int]] = []
        for j in blk.touched:
            if blk.blocked(j) == 0 and query(graph, j, n + j, blk.occupied & ~(1 << j), j).ok:
                gain = blk.others_change(j, n + j)
                # A goal on another disc's walk is taken last: that disc should pass first.
                score = (
                    gain - blk.cost(j) - 1.0 - self.opts.finish_bonus if gain <= 0 else 10.0 + gain
                )
                options.append((score + 0.1 * self.rng.random(), j, n + j))
        movers = set()
        for j in blk.touched:
            movers.update(bits(blk.blocked(j)))
        movers.discard(last_obj)
        if not movers:  # only goals stand in the way: park an unfinished disc
            movers = set(blk.touched) - {last_obj}
        options += self._parking(graph, arr, len(spot_places), blk, movers)
        options.sort()
        for _, k, pose in options:
            xy = self.goals_xy[k] if pose < 2 * n else spot_places[pose - 2 * n]
            if arr.key_after(k, xy) not in visited:
                return k, pose
        return None

    def _focus_move(
        self,
        graph: StepGraph,
        arr: _Arrangement,
        spot_places: list[tuple[float, float]],
        blk: Blockage,
        j: int,
        pinned: set[int],
    ) -> tuple[int, int] | None:
        """The next move that clears disc ``j``'s walk home (``j``'s own move once clear).

        Blockers parked for ``j`` are *pinned*: walks are searched around them (their poses
        are forbidden), so each parking shortens the list of discs still in the way.  A
        blocker that cannot reach any spot off the walk gets its own way to such a spot
        cleared first (:meth:`_clear`, two levels deep).
        """
        if j not in blk.touched:
            return None
        return self._clear(graph, arr, len(spot_places), blk, j, None, 0, pinned, 0)

    def _clear(
        self,
        graph: StepGraph,
        arr: _Arrangement,
        n_spots: int,
        blk: Blockage,
        x: int,
        targets: int | None,
        avoid: int,
        pinned: set[int],
        depth: int,
    ) -> tuple[int, int] | None:
        """A move towards bringing disc ``x`` home (``targets`` None) or to one of the spot
        poses in ``targets``, with walks around the pinned discs and the spots off ``avoid``."""
        n = self.n
        forbidden = sum(1 << k for k in pinned)
        others = blk.occupied & ~(1 << x)
        counted = blk.counted(x) & ~forbidden
        own = mover_graph(graph, x)
        if targets is None:
            found = min_constraint_walk(own, x, n + x, counted, forbidden, deadline=self.deadline)
            dest = n + x
        else:
            found, dest = None, -1
            for c in list(bits(targets))[: self.opts.refine]:
                w = min_constraint_walk(own, x, c, counted, forbidden, deadline=self.deadline)
                if w is not None and (
                    found is None or (w[1] & others).bit_count() < (found[1] & others).bit_count()
                ):
                    found, dest = w, c
        if found is None:
            return None
        touched = found[1]
        blockers = touched & others & ~forbidden
        if blockers == 0:
            return (x, dest) if query(graph, x, dest, others, x).ok else None
        movers = set(bits(blockers)) - pinned
        options = self._parking(graph, arr, n_spots, blk, movers, avoid=avoid | touched)
        if options:
            return options[0][1], options[0][2]
        if depth >= 2:
            return None
        spot_mask = ((1 << n_spots) - 1) << (2 * n)
        free_spots = spot_mask & ~(avoid | touched)
        for b in sorted(movers):
            move = self._clear(
                graph, arr, n_spots, blk, b, free_spots, avoid | touched, pinned | {x}, depth + 1
            )
            if move is not None:
                return move
        return None


def clearing_plan(
    instance: Instance,
    deadline: Deadline,
    rng: np.random.Generator,
    options: ClearingOptions | None = None,
) -> ParkedPlan:
    """Run :class:`ClearingSearch`; the result carries the problem with its parking spots."""
    search = ClearingSearch(instance, rng, deadline, options)
    found = search.run()
    if found is None:
        return ParkedPlan(
            None,
            None,
            dict(search.stats),
            f"no plan in {search.attempts} attempts (an incomplete search: not a proof)",
        )
    steps = found
    if search.mixed:
        problem = spots_problem(instance, search.spot_xy, search.spot_owner)
    else:
        problem = steps_problem(instance, search.spot_xy)
    moves = steps_to_moves(instance, steps)
    stats = {**search.stats, "spots_used": len(search.spot_xy), "transfers_found": len(moves)}
    if search.opts.shorten and moves:
        # at most a third of the time left: the paths and the checker come after
        budget = Deadline(min(deadline.at, time.perf_counter() + deadline.remaining() / 3))
        t0 = time.perf_counter()
        start = problem.initial_arrangement()
        moves = shorten_moves(problem.graph(deadline), start, moves, budget)
        stats["shorten_seconds"] = time.perf_counter() - t0
    return ParkedPlan(moves, problem, stats)
