"""Slippery maps in the worst case: doomed vertices (``Dynamics.doomed``) and what they answer.

    python scripts/bench_slippery.py [--time-limit 60] [--jpsd "python -m jpsd"] [--out F]

The shipped maps (``instances/maps``) imported with ``--slip`` (a move may slide one cell
further; the worst case slides), with and without ``--harmful-walls``, every free cell a
start, and again with only the starts that are not doomed. One fresh process runs
``jpsd enumerate WORLD --format json`` on each under the time limit. Columns: the doomed
vertices, the answer (upper covers, or "no sensor suffices"), complete, seconds, peak
MiB. ``--jpsd`` runs another checkout's command for a before/after table (e.g.
``--jpsd "env PYTHONPATH=OTHER_CHECKOUT python -m jpsd"``, run from outside both
checkouts: ``python -m`` puts the working folder first on the path).
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from bench_global import write_table  # noqa: E402

#: (map, goal cell, flags)
MAPS = [
    ("two-rooms.txt", None, ["--sensor", "colors:4", "--slip"]),
    ("rooms.map", "11,15", ["--slip"]),
    ("rooms.map", "11,15", ["--slip", "--harmful-walls"]),
]


def run(cmd: list[str], limit: str) -> dict:
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M", *cmd, "--format", "json", "--time-limit",
                        limit], capture_output=True, text=True)  # fmt: skip
    seconds = time.perf_counter() - t0
    kib = int(p.stderr.strip().splitlines()[-1])
    d = json.loads(p.stdout)
    return {"covers": len(d["covers"]), "complete": d["complete"], "s": seconds, "mib": kib >> 10}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", default="60")
    ap.add_argument("--jpsd", default=f"{sys.executable} -m jpsd")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    from jpsd.sensing.beliefs import Dynamics
    from jpsd.world.model import load_world

    jpsd = shlex.split(args.jpsd)
    lines = [
        f"`python scripts/bench_slippery.py` (time limit {args.time_limit} s, one fresh "
        "process per run, `jpsd enumerate --format json`)",
        "",
        "| map | flags | starts | doomed starts | upper covers | complete | seconds | peak MiB |",
        "|---|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for name, goal, flags in MAPS:
            src = ROOT / "instances" / "maps" / name
            out = Path(tmp) / "w.json"
            base = [sys.executable, "-m", "jpsd", "import", "grid", str(src), *flags]
            base += ["--goal", goal] if goal else []
            subprocess.run([*base, "--starts", "all", "-o", str(out)], check=True,
                           capture_output=True)  # fmt: skip
            w = load_world(out)
            dyn = Dynamics(w)
            ok = [v for v in w.initial if not (dyn.doomed >> dyn.vindex[v]) & 1]
            variants = [("all", out)]
            if ok and len(ok) < len(w.initial):
                some = Path(tmp) / "some.json"
                cells = [v[1:].replace("_", ",") for v in ok]  # c{x}_{y} -> x,y
                subprocess.run([*base, "--starts", *cells, "-o", str(some)], check=True,
                               capture_output=True)  # fmt: skip
                variants.append(("not doomed", some))
            for which, path in variants:
                wv = load_world(path)
                doomed = sum((dyn.doomed >> dyn.vindex[v]) & 1 for v in wv.initial)
                r = run([*jpsd, "enumerate", str(path)], args.time_limit)
                what = r["covers"] if r["covers"] or not r["complete"] else "no sensor suffices"
                lines.append(
                    f"| {name} | {' '.join(flags)} | {which} ({len(wv.initial)}) | {doomed} "
                    f"| {what} | {'yes' if r['complete'] else 'no'} | {r['s']:.2f} "
                    f"| {r['mib']} |"
                )
                print(lines[-1], file=sys.stderr, flush=True)
    write_table(lines, args.out)


if __name__ == "__main__":
    main()
