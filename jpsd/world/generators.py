"""World generators: grid-world localisation problems and random p-graphs.

Both are deterministic given ``seed=`` and return plain SPEC section 1
documents (dicts), so they can be written to files or fed to
:func:`jpsd.world.model.world_from_dict`.

Examples
--------
>>> from jpsd.world.model import world_from_dict
>>> doc = grid_world(["1.C", "2.S"], label=lambda x, y, ch: "top" if y == 0 else "bottom")
>>> w = world_from_dict(doc)
>>> w.observations
('bottom', 'top')
>>> len(random_world(6, 3, seed=1)["observation_vertices"])  # 6 + goal + trap
8
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from typing import Any

MOVES = {"N": (0, -1), "E": (1, 0), "S": (0, 1), "W": (-1, 0)}


def grid_world(
    rows: Sequence[str],
    label: Callable[[int, int, str], str],
    *,
    name: str = "grid",
    actions: str = "NESW",
    harmful_walls: bool = True,
    description: str = "",
    slip: bool = False,
    fail: bool = False,
) -> dict[str, Any]:
    """A robot on a grid, unsure which start cell it is in.

    Map characters: ``.`` floor, ``#`` wall, ``S`` stairs (a dead end),
    ``C`` charger (the goal), a digit a start cell (floor). Outside the map is
    wall. Each floor cell ``(x, y)`` is an observation vertex emitting
    ``label(x, y, ch)``, followed by an action vertex with one edge per move.
    Moving into a wall crashes (a dead end) when ``harmful_walls``, else the
    robot stays put. At a charger every move keeps the robot there, so a belief
    that holds the charger and another cell can continue. With ``slip`` a move that
    succeeds may also slide one cell further, where that cell is free; with
    ``fail`` a move may also fail and leave the robot where it is. Either can
    repeat forever in the worst case, so no strong plan survives it; under
    ``--semantics almost-sure`` (SPEC section 11) they are chance.
    """
    h = len(rows)
    cells = {(x, y): ch for y, row in enumerate(rows) for x, ch in enumerate(row)}

    def at(x: int, y: int) -> str:
        return cells.get((x, y), "#") if 0 <= y < h else "#"

    obs_v: list[str] = []
    act_v: list[str] = []
    edges: list[dict[str, Any]] = []
    initial: list[str] = []
    goal: list[str] = []
    names: dict[tuple[int, int], str] = {}
    for (x, y), ch in sorted(cells.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        if ch == "#":
            continue
        names[(x, y)] = f"c{x}_{y}"
    need_crash = False
    for (x, y), v in names.items():
        ch = cells[(x, y)]
        obs_v.append(v)
        if ch == "S":  # falling down the stairs: a dead end
            continue
        a = f"t{x}_{y}"
        act_v.append(a)
        if ch == "C":
            goal.append(v)
            edges.append({"from": v, "to": a, "labels": [label(x, y, ch)]})
            edges.append({"from": a, "to": v, "labels": list(actions)})
            continue
        if ch.isdigit():
            initial.append(v)
        edges.append({"from": v, "to": a, "labels": [label(x, y, ch)]})
        for m in actions:
            dx, dy = MOVES[m]
            tgt = (x + dx, y + dy)
            if at(*tgt) == "#":
                if harmful_walls:
                    need_crash = True
                    edges.append({"from": a, "to": "crash", "labels": [m]})
                else:
                    edges.append({"from": a, "to": v, "labels": [m]})
            else:
                edges.append({"from": a, "to": names[tgt], "labels": [m]})
                far = (tgt[0] + dx, tgt[1] + dy)
                if slip and at(*far) != "#":
                    edges.append({"from": a, "to": names[far], "labels": [m]})
                if fail:
                    edges.append({"from": a, "to": v, "labels": [m]})
    if need_crash:
        obs_v.append("crash")
    return {
        "name": name,
        "description": description,
        "observation_vertices": obs_v,
        "action_vertices": act_v,
        "edges": edges,
        "initial": initial,
        "goal": goal,
    }


def random_world(
    n_obs_vertices: int,
    n_labels: int,
    *,
    seed: int | None = None,
    n_actions: int = 2,
    n_initial: int = 2,
    branching: float = 0.3,
    neighbors: bool = True,
    p_goal: float = 0.3,
    p_trap: float = 0.05,
) -> dict[str, Any]:
    """A random robot-like p-graph: every observation vertex emits one or two labels,
    its action vertex has ``n_actions`` actions, each possibly non-deterministic.

    One goal vertex and one trap, both dead ends; an action edge leads to the
    goal with probability ``p_goal``, to the trap with ``p_trap``, else to a
    random observation vertex. ``neighbors`` adds a path relation y0 - y1 - ...
    """
    rng = random.Random(seed)
    ys = [f"y{i}" for i in range(n_labels)]
    acts = [chr(ord("a") + i) for i in range(n_actions)]
    obs = [f"o{i}" for i in range(n_obs_vertices)]
    goal, trap = "G", "T"
    edges: list[dict[str, Any]] = []
    act_v = []
    for i, o in enumerate(obs):
        a = f"u{i}"
        act_v.append(a)
        k = 1 if rng.random() > branching else 2
        edges.append({"from": o, "to": a, "labels": rng.sample(ys, k)})
        for act in acts:
            for _ in range(1 if rng.random() > branching else 2):
                r = rng.random()
                t = goal if r < p_goal else trap if r < p_goal + p_trap else rng.choice(obs)
                edges.append({"from": a, "to": t, "labels": [act]})
    initial = rng.sample(obs, min(n_initial, len(obs)))
    doc: dict[str, Any] = {
        "name": f"random-{n_obs_vertices}-{n_labels}-{seed}",
        "observation_vertices": [*obs, goal, trap],
        "action_vertices": act_v,
        "edges": edges,
        "initial": initial,
        "goal": [goal],
        "observations": ys,
    }
    if neighbors:
        doc["neighbors"] = [[ys[i], ys[i + 1]] for i in range(n_labels - 1)]
    return doc


def _random_map(
    rng: random.Random, width: int, height: int, wall_density: float, n_stairs: int, need: int = 1
):
    """(cells, grid, the free cells after the charger): random walls, a charger, stairs.

    Walls are drawn again (from the same generator) until at least ``need`` cells are
    free, so a small map never comes out without a start or a charger; a draw that has
    them is the one returned, as it always was."""
    cells = [(x, y) for y in range(height) for x in range(width)]
    if len(cells) < need:
        raise ValueError(f"a {width}x{height} map has fewer than the {need} free cells it needs")
    while True:
        grid = {c: "." for c in cells}
        for c in cells:
            if rng.random() < wall_density:
                grid[c] = "#"
        free = [c for c in cells if grid[c] == "."]
        if len(free) >= need:
            break
    rng.shuffle(free)
    charger, *rest = free
    grid[charger] = "C"
    for c in rest[:n_stairs]:
        grid[c] = "S"
    return cells, grid, rest


def _painted(
    rng, grid, floor, n_colors, width, height, *, name, harmful_walls, description, fail=False
):
    """The world of a map: each floor cell one of ``n_colors`` colours (each used once at
    least, in ``floor`` order); ``description`` may name ``{rows}``."""
    colors = [f"k{i}" for i in range(n_colors)]
    paint = {c: colors[i] if i < n_colors else rng.choice(colors) for i, c in enumerate(floor)}
    rows = ["".join(grid[(x, y)] for x in range(width)) for y in range(height)]
    doc = grid_world(
        rows,
        lambda x, y, ch: paint[(x, y)],
        name=name,
        actions="NESW",
        harmful_walls=harmful_walls,
        description=description.format(rows=rows),
        fail=fail,
    )
    doc["observations"] = sorted({paint[c] for c in floor}, key=lambda s: int(s[1:]))
    return doc


def grid_localisation(
    n_colors: int,
    *,
    seed: int | None = None,
    width: int = 6,
    height: int = 5,
    n_starts: int = 3,
    n_stairs: int = 2,
    wall_density: float = 0.15,
) -> dict[str, Any]:
    """A seeded grid-world localisation problem with ``n_colors`` observations.

    Random interior walls, ``n_stairs`` stairs, one charger, ``n_starts`` start
    cells, every floor cell painted one of ``n_colors`` colours (each colour
    used at least once), walls harmful. Not guaranteed solvable: callers that
    need solvable worlds check the finest sensor and try the next seed.
    """
    rng = random.Random(seed)
    # (a charger, the stairs and at least one start)
    cells, grid, rest = _random_map(rng, width, height, wall_density, n_stairs, n_stairs + 2)
    starts = rest[n_stairs : n_stairs + n_starts]
    for i, c in enumerate(starts):
        grid[c] = str(i + 1)
    floor = [c for c in cells if grid[c] not in "#S"]
    return _painted(
        rng,
        grid,
        floor,
        n_colors,
        width,
        height,
        name=f"grid-{n_colors}-{seed}",
        harmful_walls=True,
        description="seeded grid localisation world, map {rows}",
    )


def global_localisation(
    n_colors: int,
    *,
    seed: int | None = None,
    width: int = 5,
    height: int = 5,
    n_stairs: int = 2,
    wall_density: float = 0.0,
    harmful_walls: bool = False,
    fail: bool = False,
) -> dict[str, Any]:
    """A robot that may start anywhere: every free cell that is not the charger or stairs.

    Global localisation, as in the classic POMDP benchmarks' uniform start.
    The charger and ``n_stairs`` stairs go on random floor cells; every floor
    cell is painted one of ``n_colors`` colours (each used at least once, so
    the map needs that many floor cells); walls are benign unless
    ``harmful_walls``. The all-sensors belief graph of such a world explodes
    (SPEC section 10) while any single sensor reaches a few hundred beliefs.
    ``fail``: each move may also fail and leave the robot where it is (no strong
    plan exists then; see :func:`grid_world`).

    >>> doc = global_localisation(8, seed=1, width=4, height=4)
    >>> len(doc["initial"]), len(doc["observations"])
    (13, 8)
    """
    rng = random.Random(seed)
    cells, grid, rest = _random_map(rng, width, height, wall_density, n_stairs)
    if len(rest) + 1 < n_colors + n_stairs:
        raise ValueError(f"{len(rest) + 1} free cells cannot show {n_colors} colours")
    for c in rest[n_stairs:]:
        grid[c] = "1"
    floor = [c for c in cells if grid[c] not in "#S"]
    rng.shuffle(floor)
    return _painted(
        rng,
        grid,
        floor,
        n_colors,
        width,
        height,
        name=f"global-{width}x{height}-{n_colors}-{seed}" + ("-fail" if fail else ""),
        harmful_walls=harmful_walls,
        description="global localisation (every free cell a start), map {rows}"
        + ("; every move may fail" if fail else ""),
        fail=fail,
    )
