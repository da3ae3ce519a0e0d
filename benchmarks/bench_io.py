"""Benchmark: instance generation (neighbour grid vs direct test) and the exact plan checker.

* generation: median seconds of ``generate_instance(n, D)`` over ``--repeats`` seeds, as
  shipped (neighbour grid from 200 discs on) and with the direct all-pairs test (same output),
  and the ratio;
* checker: median seconds of ``check_moves`` replaying ``n`` moves of ``--segments``
  segments each (every disc revisits its own centre, so the plan is valid and every segment
  is tested against every wall and every other disc), and the time per segment.

Run:  ``python benchmarks/bench_io.py`` (under a minute), ``--quick`` for less.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from rearrange import generation
from rearrange.check import check_moves
from rearrange.generation import generate_instance
from rearrange.plan import PlanMove


def median_seconds(fn: Callable[[int], object], repeats: int) -> float:
    """Median wall time of ``fn(k)`` for ``k = 0 .. repeats - 1`` (after one warm-up call)."""
    fn(repeats)
    times = []
    for k in range(repeats):
        t = time.perf_counter()
        fn(k)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_generation(cases: list[tuple[int, float]], repeats: int) -> None:
    print(f"{'n':>6} {'D':>5} {'default s':>10} {'direct s':>9} {'direct/default':>15}")
    for n, d in cases:

        def make(seed: int, n: int = n, d: float = d) -> object:
            return generate_instance(n, d, seed=seed)

        grid = median_seconds(make, repeats)
        saved = generation._MAX_GRID_CELLS
        generation._MAX_GRID_CELLS = 0  # force the direct test
        try:
            direct = median_seconds(make, repeats)
        finally:
            generation._MAX_GRID_CELLS = saved
        print(f"{n:>6} {d:>5} {grid:>10.4f} {direct:>9.4f} {direct / grid:>15.1f}")


def bench_checker(sizes: list[int], segments: int, repeats: int) -> None:
    print(f"{'n':>6} {'moves':>6} {'segments':>9} {'check s':>9} {'us/segment':>11}")
    for n in sizes:
        inst = generate_instance(n, 0.3, seed=1)
        moves = [
            PlanMove(object=i, path=[tuple(p)] * (segments + 1)) for i, p in enumerate(inst.starts)
        ]
        t = median_seconds(lambda _k, inst=inst, moves=moves: check_moves(inst, moves), repeats)
        total = n * segments
        print(f"{n:>6} {n:>6} {total:>9} {t:>9.4f} {1e6 * t / total:>11.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--segments", type=int, default=10)
    args = parser.parse_args()
    repeats = 2 if args.quick else args.repeats
    gen_cases = [(30, 0.2), (100, 0.3), (300, 0.45)]
    if not args.quick:
        gen_cases += [(1000, 0.45)]
    print("== generation (median seconds per instance)")
    bench_generation(gen_cases, repeats)
    print("== exact checker (median seconds per plan)")
    bench_checker([30, 100] if args.quick else [30, 100, 300], args.segments, repeats)


if __name__ == "__main__":
    main()
