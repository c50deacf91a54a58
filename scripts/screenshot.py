"""Render a jpsd HTML report to PNG with headless Chromium (Debian's ``chromium`` package).

    python scripts/screenshot.py WORLD OUT.png [--width 1400] [--height 2400]

Writes the report of WORLD to a temporary page, then has Chromium take a
screenshot of it: for checking the page by eye and for the docs. Exits 2
with one line when Chromium is not installed (``apt-get install chromium``).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from jpsd.tasks.page import build_report
from jpsd.world.model import load_world


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("world")
    ap.add_argument("out", type=Path)
    ap.add_argument("--width", type=int, default=1400)
    ap.add_argument("--height", type=int, default=2400)
    args = ap.parse_args()
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("screenshot: chromium not found (apt-get install chromium)", file=sys.stderr)
        return 2
    page, _ = build_report(load_world(args.world))
    with tempfile.TemporaryDirectory() as tmp:
        html = Path(tmp) / "report.html"
        html.write_text(page)
        cmd = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            f"--window-size={args.width},{args.height}",
            f"--screenshot={args.out.resolve()}",
            html.as_uri(),
        ]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if p.returncode != 0 or not args.out.exists():
        print(f"screenshot: chromium failed: {p.stderr.strip()[-200:]}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
