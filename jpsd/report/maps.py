"""Pictures on the map: a grid world drawn as its grid (:mod:`jpsd.report.render`'s map
modes).

A world is a grid when its vertices are named ``c{x}_{y}`` (observation cells) and
``t{x}_{y}`` (their action vertices); each cell is drawn at its coordinates, so a layout
is linear in the cells. Here: the world, a witness plan (fill: the reading a cell gives;
arrows: the plan's moves, numbered by the step that first makes them), a sensor (the map
coloured by its readings), and no sensor sufficing (the doomed cells and the worst case's
walk).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import graphviz

from ..sensing.covers import normalize
from ..sensing.words import plural
from ..world.model import World
from .style import _FONT, _GOAL, _LOSE, _labels

_CELL = re.compile(r"^[ct](\d+)_(\d+)$")


def grid_cells(world: World) -> dict[str, tuple[int, int]] | None:
    """Cell coordinates when the world is a grid (``c{x}_{y}`` / ``t{x}_{y}`` names)."""
    pos = {}
    for v in world.vertices:
        m = _CELL.match(v)
        if m:
            pos[v] = (int(m.group(1)), int(m.group(2)))
        elif world.out_edges[v]:  # only dead ends (a crash vertex) may be named otherwise
            return None
    cells = [v for v in pos if v.startswith("c")]
    return pos if len(cells) >= 2 else None


def _cell(world: World, v: str, pos: str, fill: str | None = None) -> dict[str, str]:
    """One grid cell's box: at ``pos``, filled (``fill``), green if a goal, red if a dead
    end, bold if a possible start."""
    attrs = {"pos": pos} if fill is None else {"pos": pos, "fillcolor": fill, "style": "filled"}
    if v in world.goal:
        attrs.update(_GOAL, peripheries="2")
    elif not world.out_edges[v]:
        attrs.update(_LOSE)
    if v in world.initial:
        attrs["penwidth"] = "3"
    return attrs


def grid_dot(world: World, pos: dict[str, tuple[int, int]]) -> graphviz.Digraph:
    """A grid world drawn as its grid: one box per cell, at its coordinates."""
    g = graphviz.Digraph(name=world.name, engine="neato")
    g.attr(label=f"world {world.name}: grid", labelloc="t", fontname="Helvetica", fontsize="14")
    longest = max(
        (len(lab) for v in pos for labs, _ in world.out_edges[v] for lab in labs), default=4
    )
    w = max(1.1, 0.09 * max(longest, len("c00_00 (start)")))  # inches, from the longest label
    g.attr("node", shape="box", fixedsize="true", width=f"{w:.2f}", height="0.75", **_FONT)
    for v, (x, y) in pos.items():
        if not v.startswith("c"):
            continue
        seen = sorted({lab for labs, _ in world.out_edges[v] for lab in labs})
        attrs = _cell(world, v, f"{(w + 0.2) * x:.2f},{-1.0 * y}!")
        tag = " (start)" if v in world.initial else " (goal)" if v in world.goal else ""
        text = f"{v}{tag}\n{_labels(seen, 2)}" if seen else f"{v}{tag}\ndead end"
        g.node(v, label=text, **attrs)
    g.attr(
        label=f"world {world.name}: grid (bold: possible starts, green: goal, red: dead end;"
        " the label is what the robot observes there)"
    )
    return g


#: fill colours of the readings on a grid picture (reading i takes colour i mod len)
_READING_COLOURS = ("#fde2b6", "#cfe3f7", "#e0d4f2", "#d6efc7", "#f7d0dc", "#fff3b0",
                    "#c9ede8", "#eadbc8", "#dcdcdc", "#f5c7a9")  # fmt: skip


def grid_plan_dot(plan, pos: dict[str, tuple[int, int]], title: str) -> graphviz.Digraph:
    """A plan on a grid world, drawn on the map: each cell filled by the reading it gives
    (its number in the cover; several where readings overlap), and an arrow for every
    move the plan makes from a cell in some belief (the plan is over beliefs, so a cell
    may carry several)."""
    graph = plan.graph
    world = graph.world
    ys = world.observations
    shows = {v: {lab for labs, _ in world.out_edges[v] for lab in labs} for v in pos}
    readings = {
        v: [i for i, m in enumerate(plan.cover, start=1) if any(m >> ys.index(y) & 1 for y in sy)]
        for v, sy in shows.items()
        if sy and all(y in ys for y in sy)
    }
    cell_of = {v: f"c{x}_{y}" for v, (x, y) in pos.items()}
    depth = plan_steps(plan)
    moves: dict[tuple[str, str], set[str]] = {}
    first: dict[tuple[str, str], int] = {}  # the earliest step that makes the move
    for b, step in plan.steps.items():
        if step[0] != "action":
            continue
        for v in graph.names(b):
            for labs, t in world.out_edges[v]:
                if set(labs) & set(step[1]) and t in cell_of and cell_of[t] != cell_of.get(v):
                    key = (cell_of[v], cell_of[t])
                    moves.setdefault(key, set()).update(set(labs) & set(step[1]))
                    first[key] = min(first.get(key, depth.get(b, 0)), depth.get(b, 0))
    g = graphviz.Digraph(name=world.name, engine="neato")
    g.attr(
        label=f"{title} (fill: the reading a cell gives; arrows: the moves the plan makes "
        "there, numbered by the step that first makes them; bold: possible starts, green: goal)",
        labelloc="t", fontname="Helvetica", fontsize="14", overlap="true", splines="true",
    )  # fmt: skip
    text = {}
    for v in pos:
        if v.startswith("c"):
            rs = readings.get(v, [])
            seen = _labels(sorted(shows[v]), 2) if shows[v] else "dead end"
            which = ",".join(map(str, rs[:3])) + ("…" if len(rs) > 3 else "")
            text[v] = f"{v}: {seen}" + (f"\nreading {which}" if rs else "")
    longest = max((len(line) for t in text.values() for line in t.split("\n")), default=10)
    w = max(1.1, 0.09 * longest)  # inches: the longest label fits its box
    g.attr("node", shape="box", fixedsize="true", width=f"{w:.2f}", height="0.75", **_FONT)
    g.attr("edge", fontname="Helvetica", fontsize="9", color="#444444")
    for v, label in text.items():
        x, y = pos[v]
        rs = readings.get(v, [])
        fill = _READING_COLOURS[(rs[0] - 1) % len(_READING_COLOURS)] if rs else "white"
        attrs = _cell(world, v, f"{(w + 0.4) * x:.2f},{-1.1 * y:.2f}!", fill)
        g.node(v, label=label, **attrs)
    # in step order, so a cell's arrows read as the route does
    for (a, b), labs in sorted(moves.items(), key=lambda kv: (first[kv[0]], kv[0])):
        g.edge(a, b, label=f"{first[(a, b)]}: " + "+".join(sorted(labs)))
    # no size bound: the cells are pinned where the map has them, so the layout is linear
    return g


def grid_doomed_dot(dyn, pos, doomed: int, sure: bool, title: str) -> graphviz.Digraph:
    """No sensor suffices on a map: the doomed cells marked (even a robot that knows its
    cell cannot force the goal there, or with probability one cannot reach it), and in
    the worst case the walk the world answers a robot with from the first doomed start,
    its moves numbered."""
    from ..sensing.dynamics import bits, natural

    world = dyn.world
    names = dyn.vertex_names
    cell_of = {v: f"c{x}_{y}" for v, (x, y) in pos.items()}
    bad = {cell_of[names[i]] for i in bits(doomed) if names[i] in cell_of}
    starts = [v for v in world.initial if (doomed >> dyn.vindex[v]) & 1]
    walk: list[tuple[str, str, str]] = []
    if not sure and starts:  # the walk of the doomed reason: its first doomed start
        first = min(starts, key=natural)
        for kind, u, lab, _, nxt in dyn.doomed_steps(dyn.vindex[first], most=60):
            if kind == "action":
                a, b = cell_of.get(names[u]), cell_of.get(names[nxt])
                if a and b:
                    walk.append((a, b, lab))
    n_bad = sum(1 for v in starts if cell_of.get(v))
    what = ("cannot reach the goal with probability 1 even knowing its cell" if sure
            else "cannot force the goal even knowing its cell")  # fmt: skip
    g = graphviz.Digraph(name=world.name, engine="neato")
    g.attr(
        label=f"{title}: {n_bad} of {len(world.initial)} starts are doomed (red: a robot "
        f"there {what}; bold: possible starts, green: goal"
        + ("; arrows: the worst case's walk from the first doomed start, by step)" if walk
           else ")"),
        labelloc="t", fontname="Helvetica", fontsize="14", overlap="true", splines="true",
    )  # fmt: skip
    g.attr("node", shape="box", fixedsize="true", width="1.1", height="0.75", **_FONT)
    g.attr("edge", fontname="Helvetica", fontsize="9", color="#b22222", penwidth="2")
    for v, (x, y) in pos.items():
        if not v.startswith("c"):
            continue
        attrs = _cell(world, v, f"{1.5 * x:.2f},{-1.1 * y:.2f}!",
                      "#f4b6b6" if v in bad else "white")  # fmt: skip
        tag = "doomed" if v in bad else ""
        g.node(v, label=f"{v}\n{tag}" if tag else v, **attrs)
    for i, (a, b, lab) in enumerate(walk, start=1):
        g.edge(a, b, label=f"{i}: {lab}")
    return g


def plan_steps(plan) -> dict[int, int]:
    """Per action belief of a plan, its step: the fewest moves from the start before it
    (1 for the first move), breadth first over the plan's beliefs."""
    out: dict[int, int] = {}
    seen, frontier, moves = {plan.initial}, [plan.initial], 0
    while frontier:
        nxt = []
        for b in frontier:
            step = plan.steps.get(b)
            if step is None or step[0] == "goal":
                continue
            if step[0] == "action":
                out[b] = moves + 1
                targets = [step[2]]
            elif step[0] == "inside":
                targets = [step[1]]
            else:
                targets = [t for _, t, _ in step[1]]
            for t in targets:
                if t not in seen:
                    seen.add(t)
                    (nxt if step[0] == "action" else frontier).append(t)
        frontier, moves = nxt, moves + 1
    return out


def grid_sensor_dot(world: World, cover: Sequence[int], pos) -> graphviz.Digraph:
    """A sensor on a grid world, drawn on the map: each cell filled by the reading it
    gives (the first, where readings overlap), with the reading's number."""
    c = normalize(cover)
    ys = world.observations
    g = graphviz.Digraph(name=world.name, engine="neato")
    g.attr(
        label=f"{world.name}: the sensor's {plural(len(c), 'reading')} on the map (fill and "
        "number: "
        "the reading a cell gives; bold: possible starts, green: goal)",
        labelloc="t", fontname="Helvetica", fontsize="14",
    )  # fmt: skip
    g.attr("node", shape="box", fixedsize="true", width="0.6", height="0.6", **_FONT)
    for v, (x, y) in pos.items():
        if not v.startswith("c"):
            continue
        shows = {lab for labs, _ in world.out_edges[v] for lab in labs if lab in ys}
        rs = [i for i, m in enumerate(c, start=1) if any(m >> ys.index(lab) & 1 for lab in shows)]
        fill = _READING_COLOURS[(rs[0] - 1) % len(_READING_COLOURS)] if rs else "white"
        attrs = _cell(world, v, f"{0.7 * x:.2f},{-0.7 * y:.2f}!", fill)
        g.node(v, label=",".join(map(str, rs[:2])) + ("…" if len(rs) > 2 else ""), **attrs)
    return g
