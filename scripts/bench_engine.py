"""Engine benchmark: grid-world localisation family and random worlds.

    python scripts/bench_engine.py [--sizes 3 4 ... 12] [--backends sat cpsat]
                                   [--time-limit 60] [--seeds 2] [--out docs/bench_engine.json]

For each world: beliefs, variables, clauses, upper covers, solver calls,
seconds to the first upper cover, total seconds, covers per second, peak
memory (ru_maxrss of this process), per backend. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

from jpsd.beliefs import BeliefGraph
from jpsd.checker import suffices
from jpsd.engine import Enumeration
from jpsd.generators import grid_localisation, random_world
from jpsd.world import world_from_dict


def solvable_grid(n_colors: int, seed: int, **kw):
    """The first solvable world of the seeded family at or after ``seed``."""
    s = seed
    while True:
        w = world_from_dict(grid_localisation(n_colors, seed=s, **kw))
        g = BeliefGraph(w)
        if len(w.observations) == n_colors and suffices(g, tuple(1 << i for i in range(n_colors))):
            return w, g, s
        s += 1000


def run_baseline(world, graph, time_limit):
    from jpsd.baseline import explicit_search

    r = explicit_search(world, time_limit=time_limit, graph=graph)
    return {
        "upper": len(r.covers) if r.complete else None,
        "complete": r.complete,
        "first_s": None,
        "total_s": r.seconds,
        "rate_after_first": None,
        "rate": None,
        "solver_calls": None,
        "variables": None,
        "clauses": None,
        "encode_s": None,
        "tree_vertices": r.tree_vertices,
    }


def run_one(world, graph, backend, time_limit, solver=None):
    if backend == "baseline":
        return run_baseline(world, graph, time_limit)
    t0 = time.perf_counter()
    run = Enumeration(world, backend=backend, solver=solver, time_limit=time_limit, graph=graph)
    first = None
    n = 0
    for _ in run:
        n += 1
        if first is None:
            first = time.perf_counter() - t0
    total = time.perf_counter() - t0
    after = (n - 1) / (total - first) if n > 1 and total > first else None
    return {
        "upper": n,
        "complete": run.complete,
        "first_s": round(first, 3) if first is not None else None,
        "total_s": round(total, 3),
        "rate_after_first": round(after, 1) if after else None,
        "rate": round(n / total, 1) if total > 0 else None,
        "solver_calls": run.stats.get("solver_calls"),
        "variables": run.stats["variables"],
        "clauses": run.stats["clauses"],
        "encode_s": run.stats["encode_seconds"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=list(range(3, 13)))
    ap.add_argument(
        "--backends",
        nargs="+",
        default=["sat", "cpsat", "baseline"],
        help="sat, cpsat and/or baseline (the paper's explicit search)",
    )
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--random", type=int, default=3, help="random worlds per size (|Y|<=6)")
    ap.add_argument("--grid", default="6x5", help="grid WxH")
    ap.add_argument("--starts", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--solver", default=None, help="pysat solver for the sat backend")
    args = ap.parse_args()
    gw, gh = map(int, args.grid.split("x"))
    rows = []
    worlds = []
    for n in args.sizes:
        for k in range(args.seeds):
            w, g, s = solvable_grid(n, k, width=gw, height=gh, n_starts=args.starts)
            worlds.append(("grid", n, s, w, g))
    for n in [s for s in args.sizes if s <= 6]:
        for k in range(args.random):
            w = world_from_dict(random_world(10, n, seed=k, n_initial=3))
            worlds.append(("random", n, k, w, BeliefGraph(w)))
    print(
        "| family | \\|Y\\| | seed | beliefs | backend | vars | clauses | upper | complete "
        "| calls | first (s) | total (s) | upper/s | upper/s after first |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for fam, n, s, w, g in worlds:
        for be in args.backends:
            r = run_one(w, g, be, args.time_limit, args.solver)
            r.update(family=fam, n=n, seed=s, beliefs=len(g), backend=be, world=w.name)
            rows.append(r)
            print(
                f"| {fam} | {n} | {s} | {len(g)} | {be} | {r['variables']} | {r['clauses']} "
                f"| {r['upper']} | {r['complete']} | {r['solver_calls']} | {r['first_s']} "
                f"| {r['total_s']} | {r['rate']} | {r['rate_after_first']} |"
            )
            sys.stdout.flush()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak memory (ru_maxrss): {peak:.0f} MiB")
    if args.out:
        args.out.write_text(json.dumps({"rows": rows, "peak_mib": peak}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
