"""The per-sensor check from the adversary's side against the plan search alone.

    python scripts/bench_adversary.py [--colours 32] [--time-limit 30] [--out FILE]

On a global-localisation world (``scripts/bench_global.py``'s family: every free cell
a start), every check the oracle is asked is recorded while ``jpsd enumerate`` lists
upper covers (the lazy engine, up to its first cover) and while the partition search
lists coarsest partitions (``--time-limit`` seconds). Each recorded check is then
decided again, in process, two ways: by the plan search alone (the adversary's search
switched off; its belief bound 50 000, as the upper-cover search has it) and by the
adversary's search alone (``jpsd.sensing.adversary``, up to 10^6 beliefs). Both answers
must agree wherever both decide. Columns: checks, kind (noisy covers or partitions),
verdict, seconds and undecided checks for each.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def record(world, run_factory) -> list[tuple]:
    """Every check a run asks: (sets, assumed losers, assumed winners)."""
    from jpsd.sensing import oracle as om

    calls: list[tuple] = []
    orig = om.Oracle.decide

    def decide(self, sets, assume_lose=frozenset(), assume_win=frozenset()):
        calls.append((list(sets), set(assume_lose), set(assume_win)))
        return orig(self, sets, assume_lose, assume_win)

    om.Oracle.decide = decide  # type: ignore[method-assign]
    try:
        for _ in run_factory():
            pass
    finally:
        om.Oracle.decide = orig  # type: ignore[method-assign]
    return calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--colours", type=int, default=32)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    from bench_global import FAMILY

    from jpsd.errors import Undecided
    from jpsd.search.coarsest import CoarsestPartitions
    from jpsd.search.lazycovers import LazyEnumeration
    from jpsd.sensing import oracle as om
    from jpsd.sensing.adversary import Win, adversary_search
    from jpsd.sensing.beliefs import Dynamics
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import world_from_dict

    k, w, h, seed = next(f for f in FAMILY if f[0] == args.colours)
    world = world_from_dict(global_localisation(k, seed=seed, width=w, height=h))
    n = len(world.observations)
    runs = {
        "upper covers, to the first": lambda: LazyEnumeration(
            world, time_limit=args.time_limit, limit=1
        ),
        f"coarsest partitions, {args.time_limit:g} s": lambda: CoarsestPartitions(
            world, time_limit=args.time_limit
        ),
    }
    rows = []
    for name, factory in runs.items():
        calls = record(world, factory)
        dyn = Dynamics(world)
        plan_only = om.Oracle(world, dyn)
        plan_only.bound = 50_000
        tot: Counter = Counter()
        for sets, lose, win in calls:
            kind = "partition" if sum(m.bit_count() for m in sets) == n else "noisy"
            old = om.ADVERSARY_FIRST, om.REFUTE_FROM
            om.ADVERSARY_FIRST, om.REFUTE_FROM = 0, 10**12
            t = time.perf_counter()
            try:
                a = plan_only.decide(sets, lose, win).sufficient
            except Undecided:
                a = None
            finally:
                om.ADVERSARY_FIRST, om.REFUTE_FROM = old
            ta = time.perf_counter() - t
            t = time.perf_counter()
            got = adversary_search(dyn, sets, 10**6, assume_lose=lose, assume_win=win)
            tb = time.perf_counter() - t
            b = None if got is None else isinstance(got, Win)
            if a is not None and b is not None and a != b:
                raise SystemExit(f"the two searches disagree on {sets}")
            verdict = a if a is not None else b
            key = (kind, "suffices" if verdict else "fails" if verdict is False else "?")
            tot[key + ("n",)] += 1
            tot[key + ("plan s",)] += ta
            tot[key + ("plan undecided",)] += a is None
            tot[key + ("adv s",)] += tb
            tot[key + ("adv undecided",)] += b is None
        for kind, verdict in sorted({key[:2] for key in tot}):
            g = (kind, verdict)
            rows.append(
                f"| {name} | {kind} | {verdict} | {tot[g + ('n',)]} "
                f"| {tot[g + ('plan s',)]:.2f} | {tot[g + ('plan undecided',)]} "
                f"| {tot[g + ('adv s',)]:.2f} | {tot[g + ('adv undecided',)]} |"
            )
            print(rows[-1], flush=True)
    head = [
        f"`python scripts/bench_adversary.py {' '.join(sys.argv[1:])}` ({k} colours, "
        f"{w}x{h}, seed {seed}; every check the run asked, decided again each way)",
        "",
        "| run | checks of | verdict | checks | plan search alone (s) | undecided "
        "| adversary alone (s) | undecided |",
        "|---|---|---|---|---|---|---|---|",
    ]
    text = "\n".join(head + rows) + "\n"
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
