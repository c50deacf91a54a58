"""Real sensors for map worlds: what each part reads in every cell, and their catalogue.

With ``jpsd import grid|rosmap --catalogue-out PARTS.yaml`` a cell's observation is what
every part below reads there, one ``name=value`` field each, joined by ``/``:

- ``bN bE bS bW``: a bump (contact) sensor per side: ``wall`` or ``free``;
- ``rN rE rS rW``: a range finder per direction: the free cells before the wall, ``0`` to
  ``K`` (``--range K``), or ``beyond``;
- ``goal``: a goal beacon: ``yes`` at a goal cell, else ``no``;
- ``color``: a floor-colour camera, where the map has a colour layer (``--sensor
  colors:K``).

The catalogue (:func:`catalogue`) has one part per field, and a 4-beam lidar whose reading
is the four ranges together. ``jpsd design`` takes the product of a set of parts'
readings, so the robot with a lidar and a beacon sees both; every part's reading is a
function of the cell's observation, which is why the observation holds them all.

>>> rows = ["...", ".#.", "..."]
>>> label = labeller(rows, goals=[(2, 2)], reach=2)
>>> label(0, 0, ".")
'bN=wall/bE=free/bS=free/bW=wall/rN=0/rE=2/rS=2/rW=0/goal=no'
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from ...errors import InputError

SIDES = {"N": (0, -1), "E": (1, 0), "S": (0, 1), "W": (-1, 0)}
#: the cost each kind of part gets before the user edits it (a price rank, not dollars)
COSTS = {"bump": 1, "range": 2, "lidar": 5, "goal": 1, "camera": 3}


def labeller(
    rows: Sequence[str],
    goals: Sequence[tuple[int, int]],
    reach: int,
    colour: Callable[[int, int], str] | None = None,
) -> Callable[[int, int, str], str]:
    """A cell's observation: every part's reading there (see the module docstring)."""
    goal_set = set(goals)

    def wall(x: int, y: int) -> bool:
        return not (0 <= y < len(rows) and 0 <= x < len(rows[y])) or rows[y][x] == "#"

    def label(x: int, y: int, ch: str) -> str:
        fields = [f"b{s}={'wall' if wall(x + dx, y + dy) else 'free'}"
                  for s, (dx, dy) in SIDES.items()]  # fmt: skip
        for s, (dx, dy) in SIDES.items():
            d = 0
            while d <= reach and not wall(x + dx * (d + 1), y + dy * (d + 1)):
                d += 1
            fields.append(f"r{s}={d if d <= reach else 'beyond'}")
        fields.append(f"goal={'yes' if (x, y) in goal_set else 'no'}")
        if colour is not None:
            fields.append(f"color={colour(x, y)}")
        return "/".join(fields)

    return label


def catalogue(observations: Sequence[str], costs: Sequence[str] = ()) -> dict[str, Any]:
    """The parts of a map world whose observations :func:`labeller` wrote: one part per
    field, and the lidar (the four ranges together). ``costs``: ``PART=C`` overrides."""
    if not observations:
        raise InputError("", "--catalogue-out", "the world has no observations")
    names = [w.split("=", 1)[0] for w in observations[0].split("/")]
    if names[:8] != ["bN", "bE", "bS", "bW", "rN", "rE", "rS", "rW"]:
        raise InputError("", "--catalogue-out", "the observations are not the parts' readings")
    field = {n: i for i, n in enumerate(names)}
    parts: dict[str, dict[str, Any]] = {}
    for s in SIDES:
        parts[f"bump_{s}"] = {"cost": COSTS["bump"], "field": field[f"b{s}"]}
    for s in SIDES:
        parts[f"range_{s}"] = {"cost": COSTS["range"], "field": field[f"r{s}"]}
    lidar: dict[str, list[str]] = {}
    for y in observations:
        values = [w.split("=", 1)[1] for w in y.split("/")]
        key = ",".join(values[field[f"r{s}"]] for s in SIDES)
        lidar.setdefault(key, []).append(y)
    parts["lidar"] = {"cost": COSTS["lidar"], "readings": lidar}
    parts["goal_beacon"] = {"cost": COSTS["goal"], "field": field["goal"]}
    if "color" in field:
        parts["camera"] = {"cost": COSTS["camera"], "field": field["color"]}
    for name, c in parse_costs(costs, list(parts), "PART").items():
        parts[name]["cost"] = c
    return {"separator": "/", "components": parts}


def parse_costs(costs: Sequence[str], names: Sequence[str], what: str) -> dict[str, float]:
    """``--cost NAME=C`` items as {name: cost}; one InputError naming a bad item."""
    price = {}
    for item in costs:
        name, sep, c = item.partition("=")
        if not sep or name not in names:
            raise InputError(
                "", "--cost", f"expected {what}=COST for one of {', '.join(names)}, not {item!r}"
            )
        try:
            price[name] = float(c)
        except ValueError:
            raise InputError("", "--cost", f"{c!r} is not a number") from None
    return price
