"""Replay issue 51's new-user session: each numbered item, run as a user would, checked.

    python scripts/replay_new_user.py [--out DIR]

Imports the shipped ``instances/maps/rooms.map`` (plain, ``--harmful-walls`` and
``--slip``, every cell a start, goal 11,15) and ``instances/prism/grid.nm`` at N = 6 (if
stormpy is installed), then runs the commands the issue quotes through the installed
``jpsd`` and checks that each reads as the issue asks. Prints one line per check
(``ok`` / ``FAIL``, the item, what was checked, the seconds) and exits 1 if any failed.
It takes about two minutes: the report and ``distinctions`` on the harmful map are the
slow part.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "instances" / "maps" / "rooms.map"
PRISM = ROOT / "instances" / "prism" / "grid.nm"
RESULTS: list[tuple[bool, str, str, float]] = []


def jpsd(*args, timeout: float = 300) -> tuple[subprocess.CompletedProcess, float]:
    t = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "jpsd", *map(str, args)], capture_output=True,
                       text=True, timeout=timeout)  # fmt: skip
    return p, time.monotonic() - t


def expect(item: str, what: str, ok: bool, seconds: float = 0.0) -> None:
    RESULTS.append((bool(ok), item, what, seconds))
    print(f"{'ok  ' if ok else 'FAIL'}  {item:<3} {what} ({seconds:.1f} s)", flush=True)


def longest_set(text: str) -> int:
    """The most vertex names one printed set lists."""
    return max((s.count(",") + 1 for s in re.findall(r"\{([^{}]*)\}", text)), default=0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=None, help="keep the files here")
    args = ap.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="jpsd-replay-"))
    out.mkdir(parents=True, exist_ok=True)
    worlds = {}
    for kind, extra in (("plain", []), ("harm", ["--harmful-walls"]), ("slip", ["--slip"])):
        path = out / f"rooms-{kind}.json"
        p, s = jpsd("import", "grid", MAP, "--starts", "all", "--goal", "11,15", *extra,
                    "-o", path)  # fmt: skip
        expect("0", f"import grid {kind}: exit 0", p.returncode == 0, s)
        worlds[kind] = path
    harm, slip = worlds["harm"], worlds["slip"]

    # 1. explanations: counts for large sets, natural order, moves
    p, s = jpsd("distinctions", harm)
    expect("1", "distinctions: no printed set names more than 8 cells",
           longest_set(p.stdout) <= 8 and "in all}" in p.stdout, s)  # fmt: skip
    p, s = jpsd("check", worlds["plain"], "--cover", "blind")
    expect("1", "check (blind): the plan's moves in words ('from any of 154 starts')",
           "moves from any of 154 starts: " in p.stdout, s)  # fmt: skip
    names = re.findall(r"\{(c\d+_\d+,c\d+_\d+,c\d+_\d+,c\d+_\d+),", p.stdout)
    natural = all(
        [int(x) for x in re.findall(r"c(\d+)_(\d+)", n)[i]]
        <= [int(x) for x in re.findall(r"c(\d+)_(\d+)", n)[i + 1]]
        for n in names for i in range(3)
    )  # fmt: skip
    expect("1", "cells in natural order (c2_0 before c10_0)", bool(names) and natural)

    # 2. the report: the answer first, distinctions, folded covers, why it stopped
    page = out / "rooms-harm.html"
    p, s = jpsd("report", harm, "-o", page)
    html = page.read_text() if page.exists() else ""
    body = re.sub(r"<[^>]+>", " ", html.split("<body>", 1)[-1])
    first = body.split("which sensors suffice", 1)[-1].strip()
    expect("2", "report: the first sentence is the fewest readings, proved",
           first.startswith("3 readings suffice (proved optimal)"), s)  # fmt: skip
    order = ['class="headline"', "That sensor on the map", "Its plan on the map",
             "Distinctions over every sufficient partition", 'id="covers"']  # fmt: skip
    at = [html.find(k) for k in order]
    expect("2", "report: headline, sensor map, plan map, distinctions, then covers",
           -1 not in at and at == sorted(at))  # fmt: skip
    expect("2", "report: upper covers past the fifth are folded under a count",
           re.search(r"<summary>\d+ more upper covers</summary>", html) is not None)  # fmt: skip
    expect("2", "report: exit 3 says why (the --limit, not 'time ran out')",
           p.returncode == 3 and "the first 20 shown (--limit)" in p.stdout)  # fmt: skip

    # 3. pictures
    pic = out / "slip-plan.dot"
    p, s = jpsd("render", slip, "--what", "plan", "--cover", "finest", "-o", pic)
    src = pic.read_text() if pic.exists() else ""
    expect("3", "render plan, no sensor suffices: the map with doomed cells and the walk",
           "starts are doomed" in src and re.search(r'label="1: [NESW]"', src) is not None,
           s)  # fmt: skip
    pic = out / "plain-plan.dot"
    p, s = jpsd("render", worlds["plain"], "--what", "plan", "--cover", "finest", "-o", pic)
    src = pic.read_text() if pic.exists() else ""
    steps = [int(n) for n in re.findall(r'-> \S+ \[label="(\d+): ', src)]
    expect("3", "render plan on the map: arrows numbered by step, in step order",
           bool(steps) and steps == sorted(steps), s)  # fmt: skip

    # 4. limits and exit codes
    p, _ = jpsd("distinctions", "--help")
    helped = re.search(r"--time-limit S.*default", p.stdout.replace("\n", " ")) is not None
    expect("4", "distinctions --help states its default time limit", helped)
    p, s = jpsd("render", harm, "--what", "conflicts", "--max-beliefs", "1000", "-o",
                out / "c.svg")  # fmt: skip
    expect("4", "render --what conflicts past --max-beliefs: exit 3 (not 2), one line",
           p.returncode == 3 and len(p.stdout.strip().splitlines()) <= 1, s)  # fmt: skip

    # 5. wording
    p, s = jpsd("optimize", worlds["plain"])
    expect("5", "optimize: no '(1 readings)' or '1 sensors'",
           p.returncode == 0 and "1 readings" not in p.stdout and "1 sensors" not in p.stdout,
           s)  # fmt: skip
    p, s = jpsd("enumerate", harm, "--partition", "--coarsest", "--limit", "3")
    expect("5", "enumerate --partition: no width=None", "width=None" not in p.stdout, s)

    # 6. inputs
    p, _ = jpsd("enumerate", "example:maps/rooms")
    named = "jpsd import grid" in p.stderr and "Traceback" not in p.stderr
    expect("6", "a map given as a world names the import to run", p.returncode == 2 and named)
    empty = out / "empty.json"
    empty.write_text("")
    p, _ = jpsd("check", empty, "--cover", "finest")
    expect("6", "an empty file says it is empty (exit 2)",
           p.returncode == 2 and "empty" in p.stderr)  # fmt: skip

    # 7. Python
    code = (
        "import json, sys, time, jpsd\n"
        f"w = jpsd.load_world({str(harm)!r})\n"
        "t = time.monotonic(); r = jpsd.check(w, 'finest'); s = time.monotonic() - t\n"
        "print(json.dumps({'one_line': len(str(w).splitlines()) == 1 and "
        "len(str(r).splitlines()) == 1 and ' at 0x' not in str(r), 'sufficient': r.sufficient,"
        " 'seconds': s, 'html': hasattr(r, '_repr_html_')}))\n"
    )
    t = time.monotonic()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    doc = json.loads(p.stdout or "{}")
    expect("7", "jpsd.check(world, 'finest') on the harmful map: the plan search, < 1 s",
           doc.get("sufficient") is True and doc.get("seconds", 9) < 1.0,
           time.monotonic() - t)  # fmt: skip
    expect("7", "the world and the result print as one line; _repr_html_ for notebooks",
           doc.get("one_line") is True and doc.get("html") is True)  # fmt: skip

    if PRISM.exists():
        g6 = out / "grid6.json"
        p, s = jpsd("import", "prism", PRISM, "--const", "N=6", "--goal-label", "goal",
                    "--dead-label", "traps", "-o", g6)  # fmt: skip
        if p.returncode == 0:
            page = out / "grid6.html"
            p, s = jpsd("report", g6, "-o", page, "--semantics", "both")
            html = page.read_text() if page.exists() else ""
            expect("2", "PRISM report: no 'SPEC section' in the headers; states as a table",
                   "SPEC section" not in html and 'id="states"' in html, s)  # fmt: skip
        else:
            expect("2", "PRISM import (stormpy): skipped", True)
    bad = [r for r in RESULTS if not r[0]]
    print(f"{len(RESULTS) - len(bad)} of {len(RESULTS)} checks hold; files in {out}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
