"""Adversarial campaign: time limits, Ctrl-C and memory caps on the worlds that explode.

    python scripts/campaign.py [--n 200] [--seed 0] [--out docs/campaign.json]

Families (generated, so nothing outside the repository is needed):

- ``actions``: 24 common actions at one vertex under a stipulation (2^24 action sets);
- ``wide``: a belief that sees 20 observations at once (2^20 readings);
- ``global``: a 5×5 grid where the robot may start anywhere (10^5 beliefs for all sensors);
- ``chain``: a 3 000-step corridor (long chains, deep recursion);
- ``maze``: a random 12×12 map imported with every free cell a start;
- ``rooms`` and ``slip``: the newcomer's map of issue 33, two rooms joined by a corridor
  (11×6, 26 starts, ``colors:4``), without and with ``--slip``.

Commands: ``enumerate`` (upper covers and coarsest partitions), ``distinctions``,
``optimize``, ``count``, ``check --cover finest``, and the two that write files,
``render --what plan`` and ``report`` (for these a file promised written must exist).

Each run is one jpsd command in a fresh process with ``--format json`` and one of: a time
limit of 1-60 s; Ctrl-C at a random moment (and a time limit); a memory cap from 200 MB
(and a time limit). A run passes when its wall time is within the limit + 2 s (+10 % over
20 s; after Ctrl-C, the signal's time + 2 s), its peak resident memory within the cap +
10 %, its standard output is empty or one valid JSON object, and its exit code is one of
0, 1, 2, 3, 130 (a process ended by the SIGINT itself counts as 130, what a shell shows).
"""

from __future__ import annotations

import argparse
import json
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from jpsd.world.generators import global_localisation
from jpsd.world.importers.grid import parse_map

#: runs the wrapper: jpsd in a child, Ctrl-C after ``delay`` s (if >= 0); prints
#: "rc wall peak_kib" on its last stderr line
WRAPPER = r"""
import resource, signal, subprocess, sys, time
delay = float(sys.argv[1])
t = time.monotonic()
p = subprocess.Popen(sys.argv[2:], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
if delay >= 0:
    try:
        out, err = p.communicate(timeout=delay)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)
        out, err = p.communicate()
else:
    out, err = p.communicate()
wall = time.monotonic() - t
peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
sys.stdout.write(out)
sys.stderr.write(err)
print(f"@@ {p.returncode} {wall:.3f} {peak}", file=sys.stderr)
"""

#: the newcomer's two rooms and corridor (issue 33): the left room and the corridor start
ROOMS = """\
....###....
....###....
...........
....###....
....###....
....###...C
"""
ROOM_STARTS = [f"{x},{y}" for y in range(6) for x in range(4)] + ["4,2", "5,2"]

COMMANDS = [
    ["enumerate"],
    ["enumerate", "--partition", "--coarsest"],
    ["distinctions"],
    ["optimize"],
    ["optimize", "--minimize", "distinctions"],
    ["count"],
    ["check", "--cover", "finest"],
    ["render", "--what", "plan"],
    ["report"],
]
#: the commands that write a file (-o) and print no JSON
WRITERS = {"render": ".svg", "report": ".html"}
EXIT_CODES = {0, 1, 2, 3, 130}


def worlds(folder: Path, rng: random.Random) -> dict[str, Path]:
    acts = [f"a{i}" for i in range(24)]
    many = {
        "name": "many-actions",
        "observation_vertices": ["o", "p", "q", "G"],
        "action_vertices": ["u", "v", "w"],
        "edges": [
            {"from": "o", "to": "u", "labels": ["y"]},
            {"from": "p", "to": "v", "labels": ["z"]},
            {"from": "q", "to": "w", "labels": ["y", "z"]},
            *({"from": "u", "to": t, "labels": [a]} for a, t in zip(acts, "pqG" * 8, strict=True)),
            *({"from": "v", "to": t, "labels": [a]} for a, t in zip(acts, "oqG" * 8, strict=True)),
            {"from": "w", "to": "G", "labels": acts},
            {"from": "G", "to": "w", "labels": ["y"]},
        ],
        "initial": ["o", "p"],
        "goal": ["G"],
        "stipulations": ["not known(q)"],
    }
    # 20 starts, each its own observation: one belief sees all 20 (2^20 readings), and the
    # robot must tell the even starts from the odd ones
    wide = {
        "name": "wide",
        "observation_vertices": [f"s{i}" for i in range(20)] + ["G", "T"],
        "action_vertices": [f"u{i}" for i in range(20)],
        "edges": [
            e
            for i in range(20)
            for e in (
                {"from": f"s{i}", "to": f"u{i}", "labels": [f"y{i}"]},
                {"from": f"u{i}", "to": "G", "labels": ["a" if i % 2 else "b"]},
                {"from": f"u{i}", "to": "T", "labels": ["b" if i % 2 else "a"]},
            )
        ],  # fmt: skip
        "initial": [f"s{i}" for i in range(20)],
        "goal": ["G"],
    }
    chain_obs = [f"c{i}" for i in range(3000)] + ["G"]
    chain = {
        "name": "chain",
        "observation_vertices": chain_obs,
        "action_vertices": [f"t{i}" for i in range(3000)],
        "edges": [
            e
            for i in range(3000)
            for e in (
                {"from": f"c{i}", "to": f"t{i}", "labels": [f"y{i % 7}"]},
                {"from": f"t{i}", "to": chain_obs[i + 1], "labels": ["go"]},
                {"from": f"t{i}", "to": "c0", "labels": ["back"]},
            )
        ],  # fmt: skip
        "initial": ["c0", "c1", "c2"],
        "goal": ["G"],
    }
    rows = ["".join("#" if rng.random() < 0.15 else "." for _ in range(12)) for _ in range(12)]
    rows[0] = "." + rows[0][1:]
    maze = parse_map("\n".join(rows), "maze.txt", goal=["0,0"], sensor="walls")
    rooms = {
        name: parse_map(
            ROOMS,
            "rooms.txt",
            starts=ROOM_STARTS,
            sensor="colors:4",
            slip=slip,
            seed=rng.randrange(1000),
        )  # fmt: skip
        for name, slip in (("rooms", False), ("slip", True))
    }
    docs = {
        **rooms,
        "actions": many,
        "wide": wide,
        "global": global_localisation(12, seed=rng.randrange(1000)),
        "chain": chain,
        "maze": maze,
    }
    out = {}
    for name, doc in docs.items():
        out[name] = folder / f"{name}.json"
        out[name].write_text(json.dumps(doc))
    return out


def one(world: Path, command: list[str], mode: str, rng: random.Random) -> dict:
    limit = rng.choice([1, 2, 3, 5, 8, 13, 20, 30, 60] if mode == "time" else [5, 10, 20])
    cap_mb = rng.choice([200, 300, 500, 1000]) if mode == "memory" else None
    delay = round(rng.uniform(0.05, min(limit, 6)), 2) if mode == "sigint" else -1.0
    written = None
    if command[0] in WRITERS:
        written = world.parent / f"out-{rng.randrange(10**9)}{WRITERS[command[0]]}"
        args = [sys.executable, "-m", "jpsd", *command, str(world), "-o", str(written),
                "--time-limit", str(limit)]  # fmt: skip
    else:
        args = [sys.executable, "-m", "jpsd", *command, str(world), "--format", "json",
                "--time-limit", str(limit)]  # fmt: skip
    if cap_mb:
        args += ["--max-memory", f"{cap_mb}M"]
    p = subprocess.run([sys.executable, "-c", WRAPPER, str(delay), *args], capture_output=True,
                       text=True)  # fmt: skip
    tail = [ln for ln in p.stderr.splitlines() if ln.startswith("@@ ")][-1].split()
    rc, wall, peak_mib = int(tail[1]), float(tail[2]), int(tail[3]) / 1024
    if rc == -2:  # ended by the SIGINT itself (before Python's handler was in place, or as
        rc = 130  # Python's own exit for an unhandled Ctrl-C): a shell reports 128 + 2
    problems = []
    if rc not in EXIT_CODES:
        problems.append(f"exit code {rc}")
    stopped_at = delay if 0 <= delay < wall else None
    allowed = (stopped_at + 2) if stopped_at is not None else (
        limit * 1.1 if limit > 20 else limit + 2)  # fmt: skip
    if wall > allowed:
        problems.append(f"wall {wall:.1f} s > {allowed:.1f} s")
    bound = cap_mb if cap_mb else 4096
    if peak_mib > bound * 1.1:
        problems.append(f"peak {peak_mib:.0f} MiB > {bound} MiB + 10%")
    if p.stdout.strip() and written is None:
        try:
            json.loads(p.stdout)
        except ValueError:
            problems.append("stdout is not one JSON object")
    lines = [ln for ln in p.stderr.splitlines() if ln and not ln.startswith("@@ ")]
    if written is not None:
        said = any("written" in ln and "not written" not in ln for ln in lines)
        files = [f for f in (written, written.with_suffix(".dot")) if f.exists()]
        there = any(f.stat().st_size > 0 for f in files)  # .dot: no Graphviz to lay it out
        if (rc == 0 or said) and not there:
            problems.append("a file said written (or exit 0) is not there")
        for f in files:
            f.unlink()
    return {
        "world": world.stem, "command": " ".join(command), "mode": mode, "limit": limit,
        "cap_mb": cap_mb, "sigint_at": delay if delay >= 0 else None, "rc": rc,
        "wall": round(wall, 2), "peak_mib": round(peak_mib), "ok": not problems,
        "problems": problems,
        "last_line": (lines or [""])[-1].replace(f"{world.parent}/", "")[:200],
    }  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    runs = []
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        ws = worlds(Path(tmp), rng)
        for i in range(args.n):
            name = rng.choice(sorted(ws))
            command = rng.choice(COMMANDS)
            if name == "actions" and command[0] in ("distinctions", "optimize", "render", "report"):
                command = ["enumerate"]  # stipulations: these refuse at once (exit 2)
            mode = rng.choice(["time", "time", "sigint", "memory"])
            r = one(ws[name], command, mode, rng)
            runs.append(r)
            flag = "ok " if r["ok"] else "BAD"
            print(f"{i + 1:3d} {flag} {name:8s} {r['command']:38s} {mode:7s} rc={r['rc']:<3d} "
                  f"{r['wall']:6.1f}s {r['peak_mib']:5d}MiB {'; '.join(r['problems'])}",
                  flush=True)  # fmt: skip
    bad = [r for r in runs if not r["ok"]]
    codes: dict[int, int] = {}
    for r in runs:
        codes[r["rc"]] = codes.get(r["rc"], 0) + 1
    summary = {
        "runs": len(runs), "bad": len(bad), "exit_codes": dict(sorted(codes.items())),
        "max_overshoot_s": round(max(r["wall"] - (r["limit"] if not r["sigint_at"]
                                 else min(r["sigint_at"], r["limit"])) for r in runs), 2),
        "max_peak_over_cap": round(max((r["peak_mib"] / r["cap_mb"]) for r in runs
                                       if r["cap_mb"]), 3) if any(r["cap_mb"] for r in runs)
        else None,
        "seconds": round(time.monotonic() - t0),
    }  # fmt: skip
    print(json.dumps(summary))
    if args.out:
        args.out.write_text(json.dumps({"summary": summary, "runs": runs}, indent=1) + "\n")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
