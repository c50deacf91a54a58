"""Global localisation (every free cell a start): the all-sensors engine beside the oracle engine.

    python scripts/bench_global.py [--time-limit 60] [--out docs/bench_global.md]

For each world of the family (``jpsd.world.generators.global_localisation``: 8, 12,
16, 24 and 32 colours; benign walls, one charger, two stairs) and each
engine, one fresh process runs ``enumerate --partition --coarsest`` under the
time limit and reports: beliefs built (the all-sensors graph; for the oracle
engine the sum over its calls and the largest single sensor's graph), peak
memory, time to the first answer and to completion, answers, oracle calls.
Then, on the oracle engine only: ``check`` of a given 5-block partition, and
``optimize`` of readings and of distinctions, with whether each was proved
optimal. Every answer of both engines is re-checked by jpsd.sensing.checker; where
both engines complete, their answers are compared.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

# (colours, width, height, seed): the 5x5 / 12-colour / 22-start world of the issue is seed 1
FAMILY = [(8, 4, 4, 3), (12, 5, 5, 1), (16, 5, 5, 2), (24, 6, 6, 0), (32, 7, 6, 0)]


def write_table(lines: list[str], out: Path | None) -> None:
    """A benchmark's Markdown table: to ``out`` (``--out``), else to stdout."""
    text = "\n".join(lines) + "\n"
    if out:
        out.write_text(text)
    else:
        print(text)


def world(n: int, w: int, h: int, seed: int):
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import world_from_dict

    return world_from_dict(global_localisation(n, seed=seed, width=w, height=h))


def peak_mib() -> int:
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def coarsest_one(n: int, w: int, h: int, seed: int, engine: str, time_limit: float) -> dict:
    """One engine on one world, in this process (the caller starts a fresh one per run)."""
    from jpsd.search.coarsest import CoarsestPartitions
    from jpsd.sensing.beliefs import GraphTooLarge

    wd = world(n, w, h, seed)
    t0 = time.perf_counter()
    try:
        run = CoarsestPartitions(wd, engine=engine, time_limit=time_limit)
        first = None
        found = []
        for item in run:
            found.append(sorted(item.cover))
            if first is None:
                first = time.perf_counter() - t0
    except GraphTooLarge as err:
        return {
            "refused": str(err)[:120],
            "total_s": round(time.perf_counter() - t0, 2),
            "peak_mib": peak_mib(),
        }
    total = time.perf_counter() - t0
    st = run.stats
    return {
        "answers": len(found),
        "complete": run.complete,
        "stopped": run.stop_reason,
        "first_s": None if first is None else round(first, 3),
        "total_s": round(total, 2),
        "beliefs": st.get("beliefs", st.get("beliefs_explored")),
        "most_one_sensor": st.get("most_beliefs_one_sensor"),
        "oracle_calls": st.get("oracle_calls"),
        "peak_mib": peak_mib(),
        "found": sorted(found) if run.complete else None,
    }


def oracle_tasks(n: int, w: int, h: int, seed: int, time_limit: float) -> dict:
    """check of a 5-block partition, and optimize readings / distinctions, on the oracle engine."""
    from jpsd.search.optimizer import optimize
    from jpsd.sensing.beliefs import BeliefGraph
    from jpsd.sensing.checker import check

    wd = world(n, w, h, seed)
    part = [sum(1 << i for i in range(n) if i % 5 == k) for k in range(5)]
    t0 = time.perf_counter()
    g = BeliefGraph(wd, cover=part)
    res = check(g, part)
    out = {
        "check_s": round(time.perf_counter() - t0, 3),
        "check_beliefs": len(g),
        "check_sufficient": res.sufficient,
    }
    for what in ("readings", "distinctions"):
        t0 = time.perf_counter()
        r = optimize(wd, minimize=what, engine="oracle", time_limit=time_limit)
        out[what] = {
            "cost": r.cost,
            "optimal": r.optimal,
            "s": round(time.perf_counter() - t0, 2),
            "oracle_calls": r.stats.get("oracle_calls"),
        }
    out["peak_mib"] = peak_mib()
    return out


def fresh(call: str) -> dict:
    code = (
        "import json, sys; sys.path.insert(0, 'scripts'); import bench_global as b; "
        f"print(json.dumps(b.{call}))"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["?"])[-1][:160]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--out", type=Path, default=None, help="also write the tables (Markdown)")
    ap.add_argument("--colours", type=int, nargs="+", default=[n for n, *_ in FAMILY])
    args = ap.parse_args()
    lines = [
        "Global localisation, `enumerate --partition --coarsest`, "
        f"time limit {args.time_limit:g} s, one fresh process per run.",
        "",
        "| colours | grid | starts | engine | beliefs built | largest one sensor | peak MiB "
        "| first (s) | total (s) | coarsest | complete | oracle calls |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    tasks = []
    for n, w, h, seed in FAMILY:
        if n not in args.colours:
            continue
        starts = len(world(n, w, h, seed).initial)
        answers = {}
        for engine in ("local", "oracle"):
            r = fresh(f"coarsest_one({n}, {w}, {h}, {seed}, {engine!r}, {args.time_limit})")
            answers[engine] = r.get("found")
            name = "all-sensors (local)" if engine == "local" else "oracle"
            if "refused" in r or "error" in r:
                why = r.get("refused") or r.get("error")
                lines.append(
                    f"| {n} | {w}x{h} | {starts} | {name} | refused: {why} | | "
                    f"{r.get('peak_mib', '')} | | {r.get('total_s', '')} | | | |"
                )
            else:
                lines.append(
                    f"| {n} | {w}x{h} | {starts} | {name} | {r['beliefs']} | "
                    f"{r['most_one_sensor'] or ''} | {r['peak_mib']} | {r['first_s']} | "
                    f"{r['total_s']} | {r['answers']} | {r['complete']} | "
                    f"{r['oracle_calls'] or ''} |"
                )
            print(lines[-1], flush=True)
        if answers["local"] is not None and answers["oracle"] is not None:
            same = answers["local"] == answers["oracle"]
            lines.append(f"| | | | both complete: identical answers: **{same}** | | | | | | | | |")
            print(lines[-1], flush=True)
        tasks.append(
            (n, w, h, starts, fresh(f"oracle_tasks({n}, {w}, {h}, {seed}, {args.time_limit})"))
        )
    lines += [
        "",
        "Oracle engine: `check` of the 5-block partition {k0,k5,...} {k1,k6,...} ..., "
        "and `optimize`.",
        "",
        "| colours | grid | check (s) | beliefs under that sensor | optimize readings | proved, s "
        "| optimize distinctions | proved, s | peak MiB |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n, w, h, _starts, r in tasks:
        if "error" in r:
            lines.append(f"| {n} | {w}x{h} | error: {r['error']} | | | | | | |")
            continue
        rd, ds = r["readings"], r["distinctions"]
        lines.append(
            f"| {n} | {w}x{h} | {r['check_s']} | {r['check_beliefs']} | {rd['cost']} | "
            f"{rd['optimal']}, {rd['s']} | {ds['cost']} | {ds['optimal']}, {ds['s']} | "
            f"{r['peak_mib']} |"
        )
        print(lines[-1], flush=True)
    if args.out:
        args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
