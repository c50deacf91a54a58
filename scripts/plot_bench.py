"""Plot seconds against |Y| per backend from a bench_engine.py JSON file.

python scripts/plot_bench.py docs/bench_engine.json docs/bench.png
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src: str = "docs/bench_engine.json", dst: str = "docs/bench.png") -> int:
    rows = json.loads(Path(src).read_text())["rows"]
    series: dict[str, list[tuple[int, float, bool]]] = defaultdict(list)
    for r in rows:
        if r["family"] != "grid":
            continue
        series[r["backend"]].append((r["n"], r["total_s"], r["complete"]))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    style = {
        "sat": ("o-", "pysat (Glucose 3)"),
        "cpsat": ("s-", "CP-SAT"),
        "baseline": ("^-", "explicit search (paper)"),
    }
    offsets = {"sat": -0.12, "cpsat": 0.0, "baseline": 0.12}
    for be, pts in sorted(series.items()):
        pts.sort()
        mk, label = style.get(be, ("x-", be))
        dx = offsets.get(be, 0.0)
        # every world as a point (hollow: stopped by the time limit), median as a line
        ax.plot(
            [p[0] + dx for p in pts if p[2]],
            [p[1] for p in pts if p[2]],
            mk[0],
            alpha=0.8,
            label=label,
        )
        ax.plot(
            [p[0] + dx for p in pts if not p[2]],
            [p[1] for p in pts if not p[2]],
            mk[0],
            mfc="white",
            alpha=0.8,
            color=ax.lines[-1].get_color(),
        )
        xs = sorted({p[0] for p in pts})
        med = [
            sorted(p[1] for p in pts if p[0] == x)[len([p for p in pts if p[0] == x]) // 2]
            for x in xs
        ]
        ax.plot([x + dx for x in xs], med, "-", alpha=0.5, color=ax.lines[-1].get_color())
    ax.set_yscale("log")
    ax.set_xlabel("|Y| (observations)")
    ax.set_ylabel("seconds to enumerate every upper cover")
    ax.set_title("grid-world family, 2 seeds per |Y|; hollow = stopped by the time limit")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"wrote {dst}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
