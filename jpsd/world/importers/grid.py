"""Grid maps, read into a p-graph: ASCII floor plans and MovingAI ``.map`` files.

Two forms are read:

- **MovingAI** (``type octile`` / ``height H`` / ``width W`` / ``map``, then H rows of W
  characters): ``.`` ``G`` ``S`` are passable, ``@`` ``O`` ``T`` ``W`` are blocked.
- **ASCII**, as :func:`jpsd.world.generators.grid_world` reads it: ``.`` floor, ``#`` wall,
  ``S`` stairs (a dead end), ``C`` charger (a goal), a digit a start cell. Rows may be
  ragged; outside the map is wall.

Cells are ``x,y``: column, then row, from 0 at the top left. The robot moves N, E, S, W;
a move into a wall leaves it where it is (``harmful_walls`` makes it a crash instead), and
``slip`` lets a move slide one cell further. Goal cells are absorbing. Sensors:

- ``walls`` (also ``walls4``): which of the 4 neighbours are walls, e.g. ``NE`` or
  ``open``, as in the cheese and hallway mazes;
- ``colors:K``: every cell painted one of K colours at random (``seed``);
- a JSON file: ``{"x,y": label, ...}`` or a list of rows of labels.

>>> doc = parse_map("C..\\n.#.\\n...", "<map>", sensor="walls")
>>> len(doc["initial"]), doc["goal"]
(7, ['c0_0'])
"""

from __future__ import annotations

import json
import random
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ...errors import InputError, quote
from ..generators import MOVES, grid_world

_MOVINGAI_FREE = set(".GS")
_MOVINGAI_BLOCKED = set("@OTW")
_ASCII = set(".#SC0123456789")
SENSORS = ("walls", "walls4", "colors:K", "FILE.json")


def _movingai(lines: list[str], source: str) -> list[str]:
    head: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        key, _, value = lines[i].strip().partition(" ")
        if key:
            head[key] = value.strip()
        i += 1
    if i == len(lines):
        raise InputError(source, "line 1", "a MovingAI map needs a 'map' line before its rows")
    try:
        h, w = int(head["height"]), int(head["width"])
    except (KeyError, ValueError):
        raise InputError(
            source, "header", "a MovingAI map needs 'height H' and 'width W'"
        ) from None
    rows = [r.rstrip("\r\n") for r in lines[i + 1 : i + 1 + h]]
    if len(rows) != h:
        raise InputError(
            source, f"line {i + 2 + len(rows)}", f"expected {h} rows, found {len(rows)}"
        )
    out = []
    for y, row in enumerate(rows):
        if len(row) != w:
            raise InputError(source, f"line {i + 2 + y}", f"row has {len(row)} cells, not {w}")
        cells = []
        for x, ch in enumerate(row):
            if ch in _MOVINGAI_FREE:
                cells.append(".")
            elif ch in _MOVINGAI_BLOCKED:
                cells.append("#")
            else:
                raise InputError(
                    source, f"line {i + 2 + y}", f"unknown map cell {quote(ch)} at {x},{y}"
                )
        out.append("".join(cells))
    return out


def _ascii(lines: list[str], source: str) -> list[str]:
    rows = [r.rstrip("\r\n").rstrip() for r in lines]
    while rows and not rows[-1]:
        rows.pop()
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            if ch not in _ASCII:
                raise InputError(
                    source,
                    f"line {y + 1}",
                    f"unknown map cell {quote(ch)} at {x},{y} (ASCII maps use . # S C and digits)",
                )
    if not any(ch != "#" for row in rows for ch in row):
        raise InputError(source, "map", "the map has no free cell")
    return rows


def parse_cells(items: Sequence[str], what: str) -> list[tuple[int, int]]:
    """``["3,4", "5,6"]`` -> ``[(3, 4), (5, 6)]``; anything else names the bad item."""
    out = []
    for it in items:
        for part in it.replace(";", " ").split():
            try:
                x, y = (int(v) for v in part.split(","))
            except ValueError:
                raise InputError("", what, f"expected cells as x,y, not {quote(part)}") from None
            out.append((x, y))
    return out


def _labeller(sensor: str, rows: list[str], free: list[tuple[int, int]], source: str, seed: int):
    def wall(x: int, y: int) -> bool:
        return not (0 <= y < len(rows) and 0 <= x < len(rows[y])) or rows[y][x] == "#"

    if sensor in ("walls", "walls4"):

        def walls(x: int, y: int, ch: str) -> str:
            sides = "".join(m for m, (dx, dy) in MOVES.items() if wall(x + dx, y + dy))
            return sides or "open"

        return walls
    if sensor.startswith("colors:"):
        try:
            k = int(sensor.split(":", 1)[1])
        except ValueError:
            k = 0
        if k < 1:
            raise InputError(
                source, "--sensor", f"colors:K needs a whole K >= 1, not {quote(sensor)}"
            )
        rng = random.Random(seed)
        paint = {c: f"k{rng.randrange(k)}" for c in free}
        return lambda x, y, ch: paint[(x, y)]
    path = Path(sensor)
    if path.suffix.lower() != ".json":
        raise InputError(
            source, "--sensor", f"expected one of {', '.join(SENSORS)}, not {quote(sensor)}"
        )
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(
            sensor, "", f"cannot read the label file ({exc.__class__.__name__})"
        ) from None
    table: dict[tuple[int, int], str] = {}
    if isinstance(data, list):
        for y, row in enumerate(data):
            for x, lab in enumerate(row if isinstance(row, list) else []):
                table[(x, y)] = str(lab)
    elif isinstance(data, dict):
        for key, lab in data.items():
            (cell,) = parse_cells([key], f"{sensor}: {key}")
            table[cell] = str(lab)
    else:
        raise InputError(sensor, "", 'expected an object {"x,y": label} or a list of rows')
    missing = [c for c in free if c not in table]
    if missing:
        x, y = missing[0]
        raise InputError(
            sensor, f"{x},{y}", f"no label for this free cell ({len(missing)} missing)"
        )
    return lambda x, y, ch: table[(x, y)]


def parse_map(
    text: str,
    source: str,
    *,
    starts: str | Sequence[str] = "auto",
    goal: Sequence[str] = (),
    sensor: str = "walls",
    slip: bool = False,
    harmful_walls: bool = False,
    seed: int = 0,
    name: str | None = None,
    parts_range: int | None = None,
    form: str | None = None,
) -> dict[str, Any]:
    """The p-graph of a map's text (see the module docstring for the forms and sensors).

    ``parts_range``: a cell's observation is every real part's reading there, ranges up
    to that many cells (:mod:`.parts`, for ``--catalogue-out``); ``colors:K`` adds a
    camera. ``form`` names the map's form in the description."""
    lines = text.splitlines()
    first = next((ln.strip() for ln in lines if ln.strip()), "")
    movingai = first.startswith("type ")
    rows = _movingai(lines, source) if movingai else _ascii(lines, source)
    grid = {(x, y): ch for y, row in enumerate(rows) for x, ch in enumerate(row)}
    goals = parse_cells(goal, "--goal") if goal else [c for c, ch in grid.items() if ch == "C"]
    if not goals:
        raise InputError(source, "--goal", "name the goal cells (x,y); this map marks none")
    for c in goals:
        if grid.get(c, "#") == "#":
            raise InputError(source, "--goal", f"cell {c[0]},{c[1]} is not a free cell of the map")
    digits = [c for c, ch in grid.items() if ch.isdigit()]
    if starts == "auto":
        starts = "all" if not digits else "marked"
    if starts in ("all", "marked"):
        chosen = digits if starts == "marked" else [c for c, ch in grid.items() if ch not in "#S"]
    else:
        chosen = parse_cells(starts, "--starts")
        for c in chosen:
            if grid.get(c, "#") in "#":
                raise InputError(source, "--starts", f"cell {c[0]},{c[1]} is not a free cell")
    chosen = [c for c in chosen if c not in goals]
    if not chosen:
        raise InputError(source, "--starts", "every start cell is a goal: nothing to solve")
    free = sorted((c for c, ch in grid.items() if ch != "#"), key=lambda c: (c[1], c[0]))
    label = _labeller(sensor, rows, free, source, seed)
    if parts_range is not None:
        from .parts import labeller

        if parts_range < 0:
            raise InputError(source, "--range", f"must be a whole number >= 0, not {parts_range}")
        if sensor not in ("walls", "walls4") and not sensor.startswith("colors:"):
            raise InputError(
                source,
                "--sensor",
                "--catalogue-out writes what real parts read: drop --sensor, or give "
                "colors:K for a floor-colour camera",
            )
        colour = (
            (lambda x, y, paint=label: paint(x, y, ".")) if sensor.startswith("colors:") else None
        )
        label = labeller(rows, goals, parts_range, colour)
        sensor = f"the parts' readings (ranges up to {parts_range} cells)" + (
            ", a floor-colour camera" if colour else ""
        )
    marked = [list(row) for row in rows]
    for x, y in chosen:
        marked[y][x] = "1"
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            if ch.isdigit() and (x, y) not in chosen:
                marked[y][x] = "."
            if (x, y) in goals:
                marked[y][x] = "C"
            elif ch == "C" and goal:
                marked[y][x] = "."
    form = form or ("MovingAI map" if movingai else "ASCII map")
    words = [
        f"Imported from {Path(source).name} ({form}, {len(free)} free cells).",
        f"Sensor: {sensor}.",
        f"Starts: {len(chosen)} cells; goal: {' '.join(f'{x},{y}' for x, y in goals)} (absorbing).",
        "Moves N E S W; into a wall " + ("crashes." if harmful_walls else "stays put."),
    ]
    if slip:
        words.append("A move may slide one cell further.")
    return grid_world(
        ["".join(r) for r in marked],
        label,
        name=name or Path(source).stem,
        harmful_walls=harmful_walls,
        slip=slip,
        description=" ".join(words),
    )


def read(path: str | Path, **options: Any) -> dict[str, Any]:
    """Read a map file into a SPEC section 1 document; options as :func:`parse_map`."""
    from . import read_source

    text, source = read_source(path)
    return parse_map(text, source, **options)
