"""Both semantics side by side (issue 29): strong (SPEC section 4) beside almost-sure (11).

    python scripts/bench_almostsure.py [--pomdp DIR] [--out docs/bench_almostsure.md]

Worlds: the global-localisation family of ``scripts/bench_global.py`` with
``fail=True`` (each move may also fail and leave the robot where it is; every free
cell a start), and, with ``--pomdp DIR``, every Cassandra ``.POMDP`` file there
imported at thresholds 0 and 0.1 (goal: the largest positive reward; tiger files:
opening the door without the tiger). For each world and semantics, each command a
fresh process through the command line with ``--format json``:

- ``check --cover finest``: does the finest sensor suffice, and in what time;
- ``optimize --partition`` (fewest readings): the cheapest partition, proved or not,
  and the time to the proof;
- ``enumerate --partition --coarsest``: how many coarsest partitions, and whether
  the list is complete within the time limit;
- peak memory of the largest of the three.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_global import FAMILY, write_table  # noqa: E402
from bench_storm import _timed  # noqa: E402

SEMANTICS = ("strong", "almost-sure")


def _family(tmp: Path) -> list[tuple[str, Path]]:
    from jpsd.world.generators import global_localisation

    out = []
    for n, w, h, seed in FAMILY:
        doc = global_localisation(n, seed=seed, width=w, height=h, fail=True)
        path = tmp / f"{doc['name']}.json"
        path.write_text(json.dumps(doc))
        out.append((f"global {w}x{h}, {n} colours, fail", path))
    return out


def _pomdps(folder: Path, tmp: Path) -> list[tuple[str, Path]]:
    out = []
    for src in sorted(folder.glob("*.POMDP")) + sorted(folder.glob("*.pomdp")):
        for threshold in ("0", "0.1"):
            goal = ["--goal-reward"]
            if src.stem.startswith("tiger."):
                goal = ["--goal-action", "open-right:tiger-left"]
                goal += ["--goal-action", "open-left:tiger-right"]
            path = tmp / f"{src.stem}-{threshold}.json"
            cmd = ["jpsd", "import", "pomdp", str(src), "--threshold", threshold, *goal]
            p, _, _ = _timed([*cmd, "-o", str(path)])
            if p.returncode:
                print(f"{src.name}: import failed: {p.stderr.strip()[:200]}", file=sys.stderr)
                continue
            out.append((f"{src.name} at {threshold}", path))
    return out


def _json(stdout: str) -> dict:
    try:
        return json.loads(stdout)
    except json.JSONDecodeError:
        return {}


def one(path: Path, semantics: str, limit: str) -> dict:
    common = ["--semantics", semantics, "--format", "json", "--time-limit", limit]
    p, secs, mib = _timed(["jpsd", "check", str(path), "--cover", "finest", *common])
    finest = {0: "suffices", 1: "fails"}.get(p.returncode, "undecided")
    row = {"finest": finest, "check_s": round(secs, 2), "peak_mib": mib}
    if finest != "suffices":
        return row
    p, secs, mib = _timed(["jpsd", "optimize", str(path), "--partition", *common])
    got = _json(p.stdout)
    row.update(
        cheapest=got.get("cost"),
        optimal=got.get("optimal"),
        optimize_s=round(secs, 2),
        peak_mib=max(row["peak_mib"], mib),
    )
    p, secs, mib = _timed(["jpsd", "enumerate", str(path), "--partition", "--coarsest", *common])
    got = _json(p.stdout)
    row.update(
        coarsest=len(got.get("covers", [])),
        complete=got.get("complete"),
        enumerate_s=round(secs, 2),
        peak_mib=max(row["peak_mib"], mib),
    )
    return row


def _cells(r: dict) -> list[str]:
    if r["finest"] != "suffices":
        return [f"{r['finest']} ({r['check_s']} s)", "", "", str(r["peak_mib"])]
    proof = "proved" if r.get("optimal") else "not proved"
    return [
        f"suffices ({r['check_s']} s)",
        f"{r.get('cheapest')} ({proof}, {r.get('optimize_s')} s)",
        f"{r.get('coarsest')} ({'complete' if r.get('complete') else 'partial'}, "
        f"{r.get('enumerate_s')} s)",
        str(r["peak_mib"]),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pomdp", type=Path, help="a folder of Cassandra .POMDP files")
    ap.add_argument("--time-limit", default="60")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    lines = [
        f"`python scripts/bench_almostsure.py{' --pomdp DIR' if args.pomdp else ''}` "
        f"(each command a fresh process, `--format json`, time limit {args.time_limit} s; "
        "seconds include the interpreter's start, about 0.3 s)",
        "",
        "| world | semantics | finest sensor | cheapest partition (readings) "
        "| coarsest partitions | peak MiB |",
        "|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        worlds = _family(Path(tmp))
        if args.pomdp:
            worlds += _pomdps(args.pomdp, Path(tmp))
        for name, path in worlds:
            for semantics in SEMANTICS:
                row = one(path, semantics, args.time_limit)
                lines.append("| " + " | ".join([name, semantics, *_cells(row)]) + " |")
                print(lines[-1], flush=True)
    write_table(lines, args.out)


if __name__ == "__main__":
    main()
