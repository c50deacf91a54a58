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
    for be, pts in sorted(series.items()):
        pts.sort()
        mk, label = style.get(be, ("x-", be))
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        ax.plot(xs, ys, mk, label=label, alpha=0.8)
        for x, y, ok in pts:
            if not ok:  # hit the time limit: drawn hollow
                ax.plot([x], [y], "o", mfc="white", mec="black", ms=9)
    ax.set_yscale("log")
    ax.set_xlabel("|Y| (observations)")
    ax.set_ylabel("seconds to enumerate every upper cover")
    ax.set_title("grid-world family; hollow = stopped by the time limit")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(f"wrote {dst}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
