"""Write the shipped ROS map example, instances/rosmap/office.{yaml,pgm}: a small office
floor plan drawn here, as map_saver writes one (0.05 m per pixel, walls black, free
space 254, unknown 205 around the building).

    python scripts/make_office.py
"""

from __future__ import annotations

from pathlib import Path

from PIL import Image

#: the floor plan in cells of 0.5 m (10 px); '~' is space the robot never mapped
PLAN = [
    "~~~~~~~~~~~~~~~~~~~~~~",
    "~####################~",
    "~#....#....#........#~",
    "~#....#....#........#~",
    "~#.........#........#~",
    "~#....#....#...##...#~",
    "~##.###.#####...#...#~",
    "~#..................#~",
    "~#..................#~",
    "~#.###.####.#####.###~",
    "~#....#.........#...#~",
    "~#....#.........#...#~",
    "~####################~",
    "~~~~~~~~~~~~~~~~~~~~~~",
]
PX = 10  # pixels per cell
OUT = Path(__file__).resolve().parent.parent / "instances" / "rosmap"


def main() -> None:
    rows = PLAN
    w, h = max(len(r) for r in rows) * PX, len(rows) * PX
    img = Image.new("L", (w, h), 205)
    shade = {"#": 0, ".": 254}
    for cy, row in enumerate(rows):
        for cx, ch in enumerate(row):
            if ch in shade:
                img.paste(shade[ch], (cx * PX, cy * PX, (cx + 1) * PX, (cy + 1) * PX))
    OUT.mkdir(parents=True, exist_ok=True)
    img.save(OUT / "office.pgm")
    (OUT / "office.yaml").write_text(
        "image: office.pgm\n"
        "mode: trinary\n"
        "resolution: 0.05\n"
        "origin: [-0.5, -0.5, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )


if __name__ == "__main__":
    main()
