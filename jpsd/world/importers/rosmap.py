"""ROS occupancy grids (``map_server`` / ``map_saver``, ROS 1 and ROS 2 Nav2), read into
a grid world.

A map is a YAML file naming an image (PGM or PNG, greyscale) with its ``resolution``
(metres per pixel), ``origin`` (the map frame's coordinates of the image's lower-left
pixel; the yaw is ignored, as most of ROS does), ``negate``, ``occupied_thresh`` and
``free_thresh``. As ``map_server`` reads a pixel of value v: its occupancy is
``p = (255 - v) / 255`` (``p = v / 255`` with ``negate: 1``); it is occupied when
``p > occupied_thresh``, free when ``p < free_thresh``, and unknown otherwise.

**The coarsening rule.** The robot moves on cells of ``cell`` metres (a whole number of
pixels, the nearest to it): a cell is free when every pixel in it is free; unknown pixels
count as walls, and so do pixels beyond the image's edge in the last row or column of
cells. Cells are ``x,y`` as in ``import grid``: column, then row, from 0 at the top left
of the image. The world is then exactly ``import grid``'s for that floor plan.

Pillow reads the image (a dependency: PGM and PNG, 8 and 16 bits, are its everyday
formats, and writing a PNM/PNG reader by hand is where such tools go wrong).

>>> to_cells("3.0,1.5", origin=(-1.0, -1.0), resolution=0.5, height=10, k=2)
(4, 2)
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ...errors import InputError, quote

#: the cell size without --cell: a small robot's footprint
DEFAULT_CELL = 0.5
_GREY = ("1", "L", "I;16", "I;16B", "I;16L", "I", "LA", "La")


def _number(doc: dict, key: str, source: str, default: float | None = None) -> float:
    value = doc.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(source, key, f"must be a number, got {quote(value)}")
    return float(value)


def read_yaml(path: Path) -> dict[str, Any]:
    """The map's YAML, checked field by field (one InputError naming the field)."""
    import yaml

    source = str(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise InputError(source, "", f"cannot read the file ({exc.__class__.__name__})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        raise InputError(source, where, "not valid YAML") from None
    if not isinstance(doc, dict):
        raise InputError(source, "", "a ROS map YAML is a mapping (image, resolution, origin, ...)")
    if not isinstance(doc.get("image"), str) or not doc["image"]:
        raise InputError(source, "image", "name the map's image file (PGM or PNG)")
    res = _number(doc, "resolution", source)
    if res <= 0:
        raise InputError(source, "resolution", f"must be > 0 metres per pixel, got {res:g}")
    origin = doc.get("origin", [0.0, 0.0, 0.0])
    numbers = isinstance(origin, list) and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in origin
    )
    if not numbers or len(origin) not in (2, 3):
        raise InputError(source, "origin", f"must be [x, y, yaw] in metres, got {quote(origin)}")
    for key, default in (("occupied_thresh", 0.65), ("free_thresh", 0.196)):
        t = _number(doc, key, source, default)
        if not 0 <= t <= 1:
            raise InputError(source, key, f"must be in [0, 1], got {t:g}")
    if doc.get("free_thresh", 0.196) >= doc.get("occupied_thresh", 0.65):
        raise InputError(source, "free_thresh", "must be below occupied_thresh")
    if doc.get("negate", 0) not in (0, 1, True, False):
        raise InputError(source, "negate", f"must be 0 or 1, got {quote(doc.get('negate'))}")
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise InputError(source, "mode", f"must be trinary, scale or raw, got {quote(mode)}")
    return doc


def free_pixels(doc: dict[str, Any], image: Path, source: str) -> list[list[bool]]:
    """Per pixel row (top first), whether each pixel is free by the map's thresholds."""
    from PIL import Image, UnidentifiedImageError

    if not image.is_file():
        raise InputError(source, "image", f"no such image file: {image}")
    try:
        img = Image.open(image)
        img.load()
    except (OSError, UnidentifiedImageError):
        raise InputError(str(image), "", "not an image Pillow can read (PGM or PNG)") from None
    if img.mode not in _GREY:
        raise InputError(
            str(image), "mode", f"the image is {img.mode}, not greyscale: save it as 8-bit grey"
        )
    if img.mode in ("LA", "La"):
        img = img.getchannel("L")
    top = 65535.0 if img.mode.startswith("I") else (1.0 if img.mode == "1" else 255.0)
    w, h = img.size
    flat = getattr(img, "get_flattened_data", None) or img.getdata  # Pillow 12 renamed it
    data = list(flat())
    negate = bool(doc.get("negate", 0))
    free_t = float(doc.get("free_thresh", 0.196))
    rows = []
    for y in range(h):
        row = data[y * w : (y + 1) * w]
        rows.append([(v / top if negate else (top - v) / top) < free_t for v in row])
    return rows


def coarsen(pixels: list[list[bool]], k: int) -> list[str]:
    """The floor plan of cells of ``k`` x ``k`` pixels: ``.`` where every pixel is free,
    ``#`` otherwise (a cell reaching past the image's edge is a wall)."""
    h = len(pixels)
    w = len(pixels[0]) if h else 0
    rows = []
    for cy in range(math.ceil(h / k)):
        line = []
        for cx in range(math.ceil(w / k)):
            ys, xs = range(cy * k, (cy + 1) * k), range(cx * k, (cx + 1) * k)
            ok = ys.stop <= h and xs.stop <= w and all(pixels[y][x] for y in ys for x in xs)
            line.append("." if ok else "#")
        rows.append("".join(line))
    return rows


def to_cells(
    item: str, *, origin: tuple[float, float], resolution: float, height: int, k: int
) -> tuple[int, int]:
    """A ``--goal`` / ``--starts`` item as a cell: ``x,y`` in whole numbers is a cell;
    with a decimal point or an ``m`` (``3.0,1.5`` or ``3m,1.5m``) it is metres in the map
    frame."""
    xs, _, ys = item.partition(",")
    metres = any("." in v or v.strip().endswith("m") for v in (xs, ys))
    try:
        if not metres:
            return int(xs), int(ys)
        mx, my = (float(v.strip().removesuffix("m")) for v in (xs, ys))
    except ValueError:
        raise InputError(
            "", "--goal/--starts", f"expected x,y or metres X,Y, not {quote(item)}"
        ) from None
    px = math.floor((mx - origin[0]) / resolution)
    py = height - 1 - math.floor((my - origin[1]) / resolution)  # image rows run down
    return px // k, py // k


def read(
    path: str | Path,
    *,
    cell: float | None = None,
    goal: list[str] | tuple[str, ...] = (),
    starts: str | list[str] = "all",
    **options: Any,
) -> dict[str, Any]:
    """A SPEC section 1 document from a ROS map YAML; ``options`` as
    :func:`~jpsd.world.importers.grid.parse_map` (moves, ``slip``, ``harmful_walls``,
    ``sensor``, ``parts_range``)."""
    from ...runtime.resources import resolve
    from .grid import parse_map

    path = Path(resolve(path))
    source = str(path)
    doc = read_yaml(path)
    image = (path.parent / doc["image"]).resolve()
    pixels = free_pixels(doc, image, source)
    h = len(pixels)
    w = len(pixels[0]) if h else 0
    res = float(doc["resolution"])
    size = DEFAULT_CELL if cell is None else cell
    if size <= 0 or size < res * (1 - 1e-9):
        raise InputError(source, "--cell", f"{size:g} m is smaller than a pixel ({res:g} m)")
    k = max(1, round(size / res))
    rows = coarsen(pixels, k)
    if not any("." in r for r in rows):
        raise InputError(
            source, "--cell", f"no cell of {k * res:g} m is free: try a smaller --cell"
        )
    origin = (float(doc.get("origin", [0, 0])[0]), float(doc.get("origin", [0, 0])[1]))

    def cells(items, flag: str) -> list[str]:
        out = []
        for it in items:
            for part in it.replace(";", " ").split():
                x, y = to_cells(part, origin=origin, resolution=res, height=h, k=k)
                if not (0 <= y < len(rows) and 0 <= x < len(rows[0])):
                    raise InputError(source, flag, f"{part} is outside the map")
                if rows[y][x] != ".":
                    raise InputError(source, flag, f"{part} (cell {x},{y}) is in a wall")
                out.append(f"{x},{y}")
        return out

    if not goal:
        raise InputError(source, "--goal", "name the goal: metres X,Y (3.0,1.5) or a cell x,y")
    goals = cells(goal, "--goal")
    chosen = starts if starts in ("all", "auto") else cells(starts, "--starts")
    form = (
        f"ROS map, {w}x{h} px at {res:g} m; cells of {k * res:g} m ({k} px): "
        f"{len(rows[0])}x{len(rows)} cells"
    )
    return parse_map("\n".join(rows), source, goal=goals, starts=chosen, form=form, **options)
