"""Probability one through the CLI beside the strong check, the whole-graph fixpoint and
Storm (issue 47).

For each PRISM model of ``instances/prism/`` and each size, the model's own observations
(the finest sensor of the imported world), each in a fresh process:

- ``jpsd check --semantics strong`` and ``--semantics almost-sure`` (seconds, peak MiB);
- ``jpsd.decide`` with probability one timed in its process once the world and every
  module of ``jpsd.sensing`` are loaded (the
  counterpart of Storm's search alone);
- the fixpoint alone on the sensor's whole belief-support graph, as every almost-sure
  check ran before the strong plan search went first (in a process of its own,
  ``--max-beliefs`` 500 000 as the CLI's default);
- Storm's qualitative analysis (``analyze_for_initial_states(20)``, the iterative policy
  search) on the same program, its build excluded, with a time limit.

    python scripts/bench_surely.py --out docs/bench_surely.md
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "instances" / "prism"
SIZES = {
    "obstacle.nm": [12, 20, 40, 80],
    "grid.nm": [6, 12, 24, 50, 100],
    "evade.nm": [6, 12, 24],
    "spotted.nm": [3, 4, 5, 6],
}
LIMIT = 120

_FIXPOINT = """
import sys, time
from jpsd.world.model import load_world
from jpsd.sensing.beliefs import BeliefGraph, GraphTooLarge
from jpsd.sensing.almostsure import check_almost_sure
w = load_world(sys.argv[1]); cover = tuple(1 << i for i in range(len(w.observations)))
try:
    g = BeliefGraph(w, cover=cover, deadline=time.monotonic() + float(sys.argv[2]))
    print("suffices" if check_almost_sure(g, cover).sufficient else "fails", len(g))
except GraphTooLarge:
    print("undecided", 500000)
"""

_DECIDE = """
import sys, time
from jpsd.world.model import load_world
from jpsd.sensing.decide import decide
import importlib, pkgutil, jpsd.sensing  # noqa: E401 - every module of sensing/ loaded
for m in pkgutil.iter_modules(jpsd.sensing.__path__):  # first, as stormpy is for Storm
    importlib.import_module("jpsd.sensing." + m.name)
w = load_world(sys.argv[1])
t0 = time.perf_counter()
d = decide(w, "finest", semantics="almost-sure", time_limit=float(sys.argv[2]))
print("suffices" if d.sufficient else "fails", round(time.perf_counter() - t0, 4))
"""

_STORM = """
import sys, time, stormpy, stormpy.pomdp as pomdp
prog = stormpy.parse_prism_program(sys.argv[1])
prog = stormpy.instantiate_constants(prog, sys.argv[2])[0]
opts = stormpy.BuilderOptions(); opts.set_build_all_labels(); opts.set_build_choice_labels()
model = stormpy.build_model(prog, options=opts)
prop = stormpy.parse_properties('Pmax=? [!"traps" U "goal"]', prog)[0]
prepared = pomdp.prepare_for_qualitative_search(pomdp.make_canonic(model), prop)
t0 = time.perf_counter()
won = pomdp.create_iterative_policy_search(prepared, prop).analyze_for_initial_states(20)
print("suffices" if won else "no policy found", round(time.perf_counter() - t0, 3))
"""


def _timed(cmd: list[str], limit: float = LIMIT) -> tuple[str, float, int, int]:
    """(stdout, seconds, peak MiB, exit code; -1 past the limit)."""
    t0 = time.perf_counter()
    # a session of its own: past the limit the whole group goes (GNU time and its child)
    p = subprocess.Popen(["/usr/bin/time", "-f", "%M", *cmd], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)  # fmt: skip
    try:
        out, err = p.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return "", limit, 0, -1
    secs = time.perf_counter() - t0
    tail = err.strip().splitlines()
    kib = int(tail[-1]) if tail and tail[-1].isdigit() else 0
    return out, secs, kib >> 10, p.returncode


def _check(world: Path, semantics: str) -> str:
    out, secs, mib, rc = _timed(["jpsd", "check", str(world), "--cover", "finest",
                                 "--semantics", semantics, "--format", "json",
                                 "--time-limit", str(LIMIT)])  # fmt: skip
    if rc == -1 or rc == 3:
        return f"undecided, {secs:.2f} s"
    if rc not in (0, 1):
        return f"error {rc}"
    doc = json.loads(out)
    verdict = "suffices" if doc["sufficient"] else "fails"
    how = " (strong plan)" if "a strong plan" in doc["stats"]["engine"] else ""
    return f"{verdict}{how}, {secs:.2f} s, {mib} MiB"


def run(out: Path | None) -> None:
    rows = [
        "| model | N | states | strong check | almost-sure check | almost-sure decide alone "
        "| fixpoint alone (before) | Storm qualitative: search (whole process) "
        "| Storm search / decide |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for name, sizes in SIZES.items():
            for n in sizes:
                world = Path(tmp) / f"{Path(name).stem}-{n}.json"
                p = subprocess.run(["jpsd", "import", "prism", str(MODELS / name), "--const",
                                    f"N={n}", "--goal-label", "goal", "--dead-label", "traps",
                                    "-o", str(world)], capture_output=True, text=True)  # fmt: skip
                if p.returncode:
                    print(p.stderr, file=sys.stderr)
                    continue
                states = p.stderr.split(" states,")[0].rsplit(" ", 1)[-1]
                strong = _check(world, "strong")
                sure = _check(world, "almost-sure")
                dc, _, _, rc = _timed([sys.executable, "-c", _DECIDE, str(world), str(LIMIT)])
                alone = f"{dc.split()[0]}, {dc.split()[1]} s" if rc == 0 and dc else "undecided"
                fx, secs, mib, rc = _timed([sys.executable, "-c", _FIXPOINT, str(world),
                                            str(LIMIT)])  # fmt: skip
                fixpoint = (f"{fx.split()[0]}, {secs:.2f} s, {mib} MiB" if rc == 0 and fx
                            else f"undecided, {secs:.2f} s")  # fmt: skip
                st, secs, _, rc = _timed([sys.executable, "-c", _STORM, str(MODELS / name),
                                          f"N={n}"])  # fmt: skip
                storm = (f"{st.split()[0]}{' ' + st.split()[1] if 'no' in st else ''}, "
                         f"{st.split()[-1]} s ({secs:.2f} s in all)" if rc == 0 and st
                         else f"> {LIMIT} s" if rc == -1 else f"error {rc}")  # fmt: skip
                ratio = ""
                if rc == 0 and st.startswith("suffices") and dc.startswith("suffices"):
                    ratio = f"{float(st.split()[-1]) / max(float(dc.split()[1]), 1e-4):.0f}x"
                row = (f"| {name} | {n} | {states} | {strong} | {sure} | {alone} | {fixpoint} "
                       f"| {storm} | {ratio} |")  # fmt: skip
                print(row, flush=True)
                rows.append(row)
    if out:
        out.write_text(
            "# Probability one beside the strong check, the fixpoint and Storm\n\n"
            "`python scripts/bench_surely.py --out docs/bench_surely.md`: each cell a fresh "
            "process, the model's own observations; the Storm column's first time is its "
            "iterative policy search alone, the second its whole process (Python, stormpy, "
            "parsing and building the model), as jpsd's check columns are. *Decide alone* is "
            "`jpsd.decide(world, 'finest', semantics='almost-sure')` timed inside its process "
            "once the world is loaded and its modules imported (its Dynamics built in the "
            "timing), the counterpart of "
            "Storm's search alone (its model built outside the timing); the last column "
            "divides the two where both find a policy.\n\n" + "\n".join(rows) + "\n"
        )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path)
    run(ap.parse_args().out)
