"""ROS maps to parts (issue 50): import time, and design over the generated catalogue,
through the CLI in fresh processes (seconds and peak MiB by GNU time).

Maps: the shipped office (143 free cells) and floor plans of about 1,000 free cells
drawn here (rooms off two corridors, written as map_saver would at 0.05 m per pixel).

    python scripts/bench_rosmap.py --out docs/bench_rosmap.md
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from pathlib import Path

import yaml
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent


def floor_plan(w: int, h: int) -> list[str]:
    """Rooms off two corridors: walls every 9 rows and 13 columns with doorways."""
    rows = []
    for y in range(h):
        row = []
        for x in range(w):
            wall = (y % 9 == 8 and x % 10 not in (4, 5)) or (x % 13 == 12 and y % 9 not in (3, 4))
            row.append("#" if wall else ".")
        rows.append("".join(row))
    return rows


def write_map(folder: Path, rows: list[str], px: int = 4) -> Path:
    img = Image.new("L", (len(rows[0]) * px, len(rows) * px), 205)
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            img.paste(254 if ch == "." else 0, (x * px, y * px, (x + 1) * px, (y + 1) * px))
    img.save(folder / "plan.pgm")
    meta = {"image": "plan.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}  # fmt: skip
    (folder / "plan.yaml").write_text(yaml.safe_dump(meta))
    return folder / "plan.yaml"


def timed(cmd: list[str]) -> tuple[subprocess.CompletedProcess, float, int]:
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M", *cmd], capture_output=True, text=True)
    kib = int(p.stderr.strip().splitlines()[-1])
    return p, time.perf_counter() - t0, kib >> 10


def run(out: Path | None) -> None:
    rows = ["| map | free cells | parts | import s | semantics | design s | MiB | cheapest |",
            "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        cases = [("office (shipped)", ROOT / "instances/rosmap/office.yaml", "0.5", "9.25,0.75")]
        for w, h in ((48, 22), (52, 22)):
            sub = t / f"{w}x{h}"
            sub.mkdir()
            cases.append((f"{w}x{h} floor plan", write_map(sub, floor_plan(w, h)), "0.2",
                          f"{w - 1},{h - 1}"))  # fmt: skip
        for name, meta, cell, goal in cases:
            world, parts = t / "w.json", t / "p.yaml"
            p, secs_import, _ = timed(["jpsd", "import", "rosmap", str(meta), "--cell", cell,
                                       "--goal", goal, "--harmful-walls", "-o", str(world),
                                       "--catalogue-out", str(parts)])  # fmt: skip
            free = p.stderr.split(" free cells")[0].rsplit(" ", 1)[-1]
            n_parts = len(yaml.safe_load(parts.read_text())["components"])
            for sem in ("strong", "almost-sure"):
                q, secs, mib = timed(["jpsd", "design", str(world), "--catalogue", str(parts),
                                      "--semantics", sem, "--time-limit", "120"])  # fmt: skip
                cheap = next((ln.split(": ", 1)[1] for ln in q.stdout.splitlines()
                              if ln.startswith("Cheapest:")), "none")  # fmt: skip
                row = (f"| {name} | {free} | {n_parts} | {secs_import:.2f} | {sem} | {secs:.2f} "
                       f"| {mib} | {cheap} |")  # fmt: skip
                print(row, flush=True)
                rows.append(row)
    if out:
        out.write_text(
            "# ROS maps to parts\n\n`python scripts/bench_rosmap.py --out docs/bench_rosmap.md`"
            ": fresh processes, bumping a wall crashes (`--harmful-walls`), every free cell a "
            "start.\n\n" + "\n".join(rows) + "\n"
        )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path)
    run(ap.parse_args().out)
