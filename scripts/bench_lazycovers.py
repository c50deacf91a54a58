"""Upper covers where the robot may start anywhere (issue 32), beside the partition engine.

    python scripts/bench_lazycovers.py [--time-limit 30] [--out docs/bench_lazycovers.md]

For each world of the global-localisation family (``scripts/bench_global.py``: 8,
12, 16, 24 and 32 colours, every free cell a start), one fresh process runs
``jpsd enumerate WORLD --format jsonl`` (upper covers; ``auto`` picks the oracle
engine, since no all-sensors graph fits) and another ``enumerate --partition
--coarsest``, each under the time limit. Columns: time to the first answer (read off
the stream as it arrives), answers, complete, total seconds, peak MiB. Every upper
cover is then re-checked here: it suffices on its own lazy graph, and adding any one
of its conflicts breaks it (``jpsd.search.reference.verify_upper``).

``--seeds 0-5 --colours 32 --grid 7x6`` sweeps the family's seeds at one size instead
(upper covers only; ``--harmful-walls`` for maps whose walls hurt), to show how much
one size's members differ.

``--room-map`` runs issue 49's map instead: the shipped ``instances/maps/rooms.map``
imported with every cell a start, harmful walls and the goal at 11,15 (``jpsd import
grid``), upper covers only, with the times of the 100th and the 1,000th cover
(``--time-limit 600 --limit 1000`` is the issue's). Every cover is then re-checked: on
this map that takes about two seconds a cover (each conflict joined is a check), so the
listing's figures are printed first.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_global import FAMILY, write_table  # noqa: E402

#: (what, the extra flags): upper covers, then the partition engine beside them
RUNS = [("upper covers", []), ("coarsest partitions", ["--partition", "--coarsest"])]


def stream(cmd: list[str]) -> dict:
    """Run ``cmd`` (jsonl), timing each answer line as it arrives; peak memory by time(1)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(
        ["/usr/bin/time", "-f", "%M", *cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    first = None
    answers = []
    marks: dict[int, float] = {}  # the 100th and 1,000th answers' times
    tail = {}
    assert p.stdout is not None
    for line in p.stdout:
        d = json.loads(line)
        if "conflicts" in d or "sets" in d:
            answers.append(d)
            if first is None:
                first = time.perf_counter() - t0
            if len(answers) in (100, 1000):
                marks[len(answers)] = round(time.perf_counter() - t0, 2)
        elif "complete" in d:
            tail = d
    err = p.stderr.read() if p.stderr else ""
    p.wait()
    total = time.perf_counter() - t0
    kib = int(err.strip().splitlines()[-1]) if err.strip() else 0
    return {
        "answers": answers,
        "first": None if first is None else round(first, 2),
        "total": round(total, 2),
        "complete": tail.get("complete"),
        "mib": kib >> 10,
        "unfinished": tail.get("unfinished"),
        "marks": marks,
    }


def _recheck_counts(world, covers: list[list[int]]) -> tuple[int, int, int]:
    """(passed verify_upper, of the others sufficient, others): see :func:`recheck`."""
    from jpsd.search.reference import verify_upper
    from jpsd.sensing.certify import certified_check
    from jpsd.sensing.families import maximal_sets
    from jpsd.sensing.oracle import Undecided

    full = (1 << len(world.observations)) - 1
    ok = suffices = too_big = 0
    for k in covers:
        try:
            ok += verify_upper(world, k)
        except Undecided:
            too_big += 1
            # the cap counts conflict-free sets that are not maximal too: no cap here
            suffices += certified_check(world, maximal_sets(k, full, cap=10**6))[0].sufficient
    return ok, suffices, too_big


def recheck(world, covers: list[list[int]], workers: int = 2) -> str:
    """How many of ``covers`` pass ``verify_upper`` (it suffices, and each conflict added
    breaks it). Where some conflict added gives too many readings to build, the cover is
    re-checked for sufficiency alone and counted apart (its answer says "maximal
    unproved"). The listing is over by then, so ``workers`` processes share the covers
    (on the room map a cover takes about two seconds)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if workers > 1 and len(covers) > 20:
        chunks = [covers[i::workers] for i in range(workers)]
        ctx = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(workers, mp_context=ctx) as pool:
            parts = list(pool.map(_recheck_counts, [world] * workers, chunks))
        ok, suffices, too_big = (sum(p[i] for p in parts) for i in range(3))
    else:
        ok, suffices, too_big = _recheck_counts(world, covers)
    if not too_big:
        return f"{ok} of {len(covers)}"
    return f"{ok} of {len(covers)}; of the other {too_big}, {suffices} suffice, maximal unproved"


def recheck_unfinished(world, ys: list[str], unfinished: dict) -> str:
    """The sensor a stopped growth had reached (``"unfinished"``): does it suffice?"""
    from jpsd.sensing.certify import certified_check
    from jpsd.sensing.families import maximal_sets

    ks = [sum(1 << ys.index(y) for y in k) for k in unfinished["conflicts"]]
    sets = maximal_sets(ks, (1 << len(ys)) - 1, cap=10**6)
    ok = certified_check(world, sets)[0].sufficient
    return f"unfinished sensor ({len(ks)} conflicts) {'suffices' if ok else 'FAILS'}"


def _flags(args) -> str:
    """The sweep's flags, as they were given (the table says how it was made)."""
    if not args.seeds:
        return ""
    out = f" --seeds {args.seeds} --colours {args.colours} --grid {args.grid}"
    return out + (" --harmful-walls" if args.harmful_walls else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", default="30")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--seeds", help="sweep these seeds (e.g. 0-5) at --colours / --grid")
    ap.add_argument("--colours", type=int, default=32)
    ap.add_argument("--grid", default="7x6", help="WIDTHxHEIGHT for --seeds")
    ap.add_argument("--harmful-walls", action="store_true")
    ap.add_argument("--room-map", action="store_true", help="issue 49's room map instead")
    ap.add_argument("--limit", help="--room-map: stop after this many covers (the issue: 1000)")
    args = ap.parse_args()
    if args.room_map:
        room_map(args)
        return
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import world_from_dict

    lines = [
        f"`python scripts/bench_lazycovers.py{_flags(args)}` (time limit {args.time_limit} s, "
        "one fresh process per run, `--format jsonl`; seconds include the interpreter's start)",
        "",
        "| colours | grid | starts | run | first (s) | answers | complete | total (s) "
        "| peak MiB | re-checked |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    family, runs = FAMILY, RUNS
    if args.seeds:
        lo, _, hi = args.seeds.partition("-")
        w, h = map(int, args.grid.split("x"))
        family = [(args.colours, w, h, s) for s in range(int(lo), int(hi or lo) + 1)]
        runs = RUNS[:1]
        lines[-2] = lines[-2].replace("| starts |", "| seed | starts |")
        lines[-1] += "---|"
    with tempfile.TemporaryDirectory() as tmp:
        for n, w, h, seed in family:
            doc = global_localisation(
                n, seed=seed, width=w, height=h, harmful_walls=args.harmful_walls
            )
            path = Path(tmp) / f"g{n}.json"
            path.write_text(json.dumps(doc))
            world = world_from_dict(doc)
            ys = doc["observations"]
            base = ["jpsd", "enumerate", str(path), "--quiet", "--format", "jsonl"]
            base += ["--time-limit", args.time_limit]
            for label, extra in runs:
                r = stream([*base, *extra])
                ok = ""
                if not extra:
                    masks = [[sum(1 << ys.index(y) for y in k) for k in a["conflicts"]]
                             for a in r["answers"]]  # fmt: skip
                    ok = recheck(world, masks)
                    if r["unfinished"] and not r["complete"]:
                        ok += "; " + recheck_unfinished(world, ys, r["unfinished"])
                seed_col = [str(seed)] if args.seeds else []
                row = [str(n), f"{w}x{h}", *seed_col, str(len(doc["initial"])), label,
                       str(r["first"]), str(len(r["answers"])), str(r["complete"]),
                       str(r["total"]), str(r["mib"]), ok]  # fmt: skip
                lines.append("| " + " | ".join(row) + " |")
                print(lines[-1], flush=True)
    write_table(lines, args.out)


def room_map(args) -> None:
    """Upper covers on the shipped room map with harmful walls, every cell a start."""
    from jpsd.world.model import load_world

    root = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rooms-harmful.json"
        subprocess.run(
            ["jpsd", "import", "grid", str(root / "instances" / "maps" / "rooms.map"),
             "--starts", "all", "--harmful-walls", "--goal", "11,15", "-o", str(path)],
            check=True, capture_output=True,
        )  # fmt: skip
        world = load_world(path)
        ys = list(world.observations)
        limit = ["--limit", args.limit] if args.limit else []
        r = stream(["jpsd", "enumerate", str(path), "--quiet", "--format", "jsonl",
                    "--time-limit", args.time_limit, *limit])  # fmt: skip
        # the figures first: re-checking 1,000 covers takes longer than finding them
        print(f"listed: first {r['first']} s, marks {r['marks']}, {len(r['answers'])} covers,"
              f" complete {r['complete']}, {r['total']} s; re-checking", flush=True)  # fmt: skip
        masks = [[sum(1 << ys.index(y) for y in k) for k in a["conflicts"]] for a in r["answers"]]
        ok = recheck(world, masks)
    marks = r["marks"]
    lines = [
        f"`python scripts/bench_lazycovers.py --room-map --time-limit {args.time_limit}"
        + (f" --limit {args.limit}" if args.limit else "")
        + "` (one "
        "fresh process, `--format jsonl`; seconds include the interpreter's start): "
        "`instances/maps/rooms.map`, every cell a start, harmful walls, goal 11,15",
        "",
        "| first (s) | 100th (s) | 1,000th (s) | answers | complete | total (s) | peak MiB "
        "| re-checked |",
        "|---|---|---|---|---|---|---|---|",
        f"| {r['first']} | {marks.get(100)} | {marks.get(1000)} | {len(r['answers'])} "
        f"| {r['complete']} | {r['total']} | {r['mib']} | {ok} |",
    ]
    print(lines[-1], flush=True)
    write_table(lines, args.out)


if __name__ == "__main__":
    main()
