"""Pictures: the world, its belief graph, a witness plan, and a sensor.

Built as Graphviz DOT with the ``graphviz`` Python package and laid out by
Graphviz's ``dot`` program. If ``dot`` is not installed, the ``.dot`` source is
written instead and :func:`render_to_file` says so in its message.

Conventions (all modes): observation vertices and beliefs are ellipses,
action vertices and beliefs are boxes; initial ones have a bold border and an
arrow from a small dot; goals are green (double border), losing beliefs red.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Sequence
from html import escape
from pathlib import Path

import graphviz

from ..errors import InputError
from ..sensing.beliefs import GOAL, LOSE, BeliefGraph
from ..sensing.checker import check
from ..sensing.covers import Cover, normalize, to_labels
from ..sensing.words import plural
from ..world.model import World, require_plain

MODES = ("world", "beliefs", "plan", "sensor", "conflicts")
#: a belief-graph picture past this many beliefs is refused: it cannot be read
MAX_DRAWN_BELIEFS = 400
_GOAL = {"color": "#1b7f3b", "fillcolor": "#d9f2e1", "style": "filled"}
_LOSE = {"color": "#b22222", "fillcolor": "#f8dada", "style": "filled"}
_FONT = {"fontname": "Helvetica", "fontsize": "11"}


def _digraph(name: str, title: str) -> graphviz.Digraph:
    g = graphviz.Digraph(name=name)
    g.attr(label=title, labelloc="t", fontsize="14", fontname="Helvetica", rankdir="LR")
    g.attr("node", **_FONT)
    g.attr("edge", fontname="Helvetica", fontsize="10")
    return g


def _labels(labels, limit: int = 4) -> str:
    labels = list(labels)
    if len(labels) > limit:
        return ",".join(labels[:limit]) + f",… ({len(labels)})"
    return ",".join(labels)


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


def world_dot(world: World) -> graphviz.Digraph:
    pos = grid_cells(world)
    if pos is not None:
        return grid_dot(world, pos)
    g = _digraph(world.name, f"world {world.name}: p-graph")
    obs = set(world.observation_vertices)
    for v in world.vertices:
        attrs: dict[str, str] = {"shape": "ellipse" if v in obs else "box"}
        if v in world.goal:
            attrs.update(_GOAL, peripheries="2")
        if v in world.initial:
            attrs["penwidth"] = "2.5"
            g.node(f"__init_{v}", label="", shape="point", width="0.08")
            g.edge(f"__init_{v}", v)
        g.node(v, label=v, **attrs)
    for v in world.vertices:
        for labs, t in world.out_edges[v]:
            style = {} if v in obs else {"style": "dashed"}
            g.edge(v, t, label=_labels(sorted(labs)), **style)
    g.jpsd_nodes = len(world.vertices)  # type: ignore[attr-defined]  # picture()'s bound
    g.jpsd_kind = "world"  # type: ignore[attr-defined]
    return g


def beliefs_dot(graph: BeliefGraph) -> graphviz.Digraph:
    if len(graph) > MAX_DRAWN_BELIEFS:
        raise InputError(
            graph.world.source,
            "--what",
            f"beliefs: {len(graph)} beliefs, more than {MAX_DRAWN_BELIEFS} is not readable "
            "as a picture",
        )
    g = _digraph(graph.world.name, f"{graph.world.name}: belief graph ({len(graph)} beliefs)")
    for b in graph.beliefs:
        attrs: dict[str, str] = {"shape": "ellipse" if b.is_obs else "box"}
        if b.status == GOAL:
            attrs.update(_GOAL)
        elif b.status == LOSE:
            attrs.update(_LOSE, tooltip=b.reason)
        if b.id == graph.initial:
            attrs["penwidth"] = "2.5"
        g.node(str(b.id), label=graph.brief(b.id), **attrs)
    for b in graph.beliefs:
        if b.is_obs:
            by_target: dict[int, list[str]] = {}
            for s, t in b.readings.items():
                by_target.setdefault(t, []).append("{" + ",".join(graph.labels_of(s)) + "}")
            for t, ss in by_target.items():
                g.edge(str(b.id), str(t), label=_labels(ss, 3))
        else:
            by_act: dict[int, list[str]] = {}
            for acts, t in b.actions:
                by_act.setdefault(t, []).append("+".join(acts))
            for t, aa in by_act.items():
                g.edge(str(b.id), str(t), label=_labels(aa, 3), style="dashed")
    return g


def plan_dot(
    graph: BeliefGraph, cover: Sequence[int], semantics: str = "strong"
) -> graphviz.Digraph:
    """The witness plan over beliefs, or the failing trail if the cover does not suffice.

    Under ``semantics="almost-sure"`` (SPEC section 11) the plan may loop: an edge back to
    a belief already drawn is a retry, and reaching the goal is with probability 1. A cover
    that suffices only with a randomised plan is drawn as the words that name its choices.
    """
    world = graph.world
    sure = semantics == "almost-sure"
    if sure:
        from ..sensing.almostsure import check_almost_sure

        res = check_almost_sure(graph, cover)
    else:
        res = check(graph, cover)
    sets = " ".join("{" + ",".join(s) + "}" for s in to_labels(res.cover, world.observations))
    if len(sets) > 80:
        sets = f"of {len(res.cover)} sets"
    odds = " with probability 1" if sure else ""
    if not res.sufficient or res.plan is None:
        title = f"does NOT suffice{odds}" if not res.sufficient else f"suffices{odds}"
        pos = grid_cells(world)
        dyn = graph.dyn
        doomed = dyn.doomed_surely if sure else dyn.doomed
        if pos is not None and not res.sufficient and dyn.initial & doomed:
            return grid_doomed_dot(dyn, pos, doomed, sure, f"{world.name}: {title}")
        g = _digraph(world.name, f"{world.name}: cover {sets} {title}")
        g.attr(rankdir="TB")
        prev = None
        for i, line in enumerate(res.reason.splitlines()):
            g.node(f"r{i}", label=line, shape="note", **(_LOSE if "losing" in line else {}))
            if prev:
                g.edge(prev, f"r{i}")
            prev = f"r{i}"
        return g
    plan = res.plan
    pos = None if sure else grid_cells(world)
    if pos is not None:
        return grid_plan_dot(plan, pos, f"{world.name}: plan for cover {sets}")
    g = _digraph(world.name, f"{world.name}: plan for cover {sets}{odds}")
    g.jpsd_nodes = len(plan.steps)  # type: ignore[attr-defined]  # for picture()'s size bound
    for b, step in plan.steps.items():
        node = graph[b]
        attrs: dict[str, str] = {"shape": "ellipse" if node.is_obs else "box"}
        if step[0] == "goal":
            attrs.update(_GOAL)
        if b == graph.initial:
            attrs["penwidth"] = "2.5"
        g.node(str(b), label=graph.brief(b), **attrs)
    for b, step in plan.steps.items():
        if step[0] == "action":
            g.edge(str(b), str(step[2]), label="do " + "+".join(step[1]), style="dashed")
        elif step[0] == "inside":  # it lies inside that belief and plays its plan
            g.edge(str(b), str(step[1]), label="inside: as there", style="dotted")
        elif step[0] == "observation":
            for s, t, idx in step[1]:
                which = ",".join(map(str, idx)) if len(idx) <= 4 else f"{len(idx)} readings"
                g.edge(str(b), str(t), label=f"sees {{{_labels(graph.labels_of(s))}}} [{which}]")
    return g


#: above this many readings a sensor picture shows a summary instead of every row
MAX_SENSOR_ROWS = 64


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


def sensor_dot(world: World, cover: Sequence[int]) -> graphviz.Digraph:
    """Readings × observations grid: a filled cell means the reading can show it. A
    partition on a grid world: the map coloured by the readings (:func:`grid_sensor_dot`).

    Past :data:`MAX_SENSOR_ROWS` readings the grid shows the largest readings
    (every subset of one is a reading too, for a down-closed sensor) and the
    caption says what the sensor must tell apart.
    """
    from ..sensing.covers import maximal_members, minimal_nonmembers
    from .reporters import conflict_words

    c = normalize(cover)
    pos = grid_cells(world)
    if pos is not None and sum(g.bit_count() for g in c) == len(world.observations):
        return grid_sensor_dot(world, c, pos)  # a partition: one colour per cell says it all
    ys = world.observations
    overlap = any(a & b for i, a in enumerate(c) for b in c[i + 1 :])
    kind = "an overlapping cover" if overlap else "a partition"
    rows_of, note = c, ""
    if len(c) > MAX_SENSOR_ROWS:
        tops = maximal_members(c)
        ks = minimal_nonmembers(c)
        rows_of = tops[:MAX_SENSOR_ROWS]
        note = f"\nthe {len(rows_of)} largest readings shown; every subset of one is a reading"
        if len(tops) > MAX_SENSOR_ROWS:
            note = f"\nthe first {MAX_SENSOR_ROWS} of {len(tops)} largest readings shown"
        if ks:
            note += "\nmust " + conflict_words(ks, ys, most=6)
    g = graphviz.Digraph(name="sensor")
    g.attr(
        label=f"{world.name}: sensor with {plural(len(c), 'reading')} ({kind}){note}",
        labelloc="t",
        fontname="Helvetica",
    )
    sets = to_labels(rows_of, ys)
    rows = ["<TR><TD></TD>" + "".join(f"<TD><B>{escape(y)}</B></TD>" for y in ys) + "</TR>"]
    for i, s_ in enumerate(sets, start=1):
        cells = "".join(
            f'<TD BGCOLOR="{"#2f6db5" if y in s_ else "white"}" WIDTH="18"> </TD>' for y in ys
        )
        name = f"reading {i}" if rows_of is c else f"largest {i}"
        rows.append(f'<TR><TD ALIGN="RIGHT">{name}</TD>{cells}</TR>')
    table = '<<TABLE BORDER="0" CELLBORDER="1" CELLSPACING="0">' + "".join(rows) + "</TABLE>>"
    g.node("grid", label=table, shape="plaintext", fontname="Helvetica", fontsize="11")
    return g


def _legend(g: graphviz.Digraph, beliefs: bool) -> None:
    """What the shapes and colours mean, in a corner of the picture."""
    what = "belief" if beliefs else "vertex"
    with g.subgraph(name="cluster_legend") as k:
        k.attr(label="legend", fontsize="10", style="dashed", color="gray")
        k.node("__lg_obs", f"observation {what}", shape="ellipse", fontsize="9")
        k.node("__lg_act", f"action {what}", shape="box", fontsize="9")
        k.node("__lg_init", "initial", shape="ellipse", penwidth="2.5", fontsize="9")
        k.node("__lg_goal", "goal", shape="ellipse", peripheries="2", fontsize="9", **_GOAL)
        if beliefs:
            k.node("__lg_lose", "losing", shape="ellipse", fontsize="9", **_LOSE)
        k.edge("__lg_obs", "__lg_act", label="observation", fontsize="8")
        k.edge("__lg_act", "__lg_obs", label="action", style="dashed", fontsize="8")


def conflicts_dot(graph: BeliefGraph, cover: Sequence[int]) -> graphviz.Graph:
    """What a sensor must tell apart, as a graph over the observations.

    Observations sit on a circle in the order of Y (or of the world's
    ``neighbors`` chain or ring when it has one); a conflict pair is an edge,
    a larger conflict a shaded hub joined to its members, and the essential
    distinctions (no sufficient sensor may merge them) are thick red.
    Worlds without stipulations only (SPEC section 9).
    """
    import math

    from ..search.distinguish import essential_distinctions
    from ..sensing.local import LocalCover, LocalSets

    world = graph.world
    require_plain(world, "--what conflicts")
    ls = LocalSets(graph)
    local = LocalCover.of(ls, ls.down_closure(cover))
    essential = set(essential_distinctions(graph, ls))
    ys = list(world.observations)
    order_ = _neighbor_order(ys, world.neighbors) or ys
    n = len(order_)
    radius = max(1.5, 0.28 * n)
    involved = 0
    for k in local.conflicts:
        involved |= k
    g = graphviz.Graph(name="conflicts", engine="neato")
    g.attr(
        label=f"{world.name}: what the sensor must tell apart "
        f"({len(local.conflicts)} {'conflict' if len(local.conflicts) == 1 else 'conflicts'}; "
        "red: essential for every sufficient sensor)",
        labelloc="t",
        fontname="Helvetica",
        fontsize="14",
    )
    g.attr("node", shape="ellipse", **_FONT)
    for i, y in enumerate(order_):
        a = 2 * math.pi * i / max(n, 1)
        quiet = {} if involved >> ys.index(y) & 1 else {"color": "gray", "fontcolor": "gray"}
        g.node(y, y, pos=f"{radius * math.cos(a):.2f},{radius * math.sin(a):.2f}!", **quiet)
    for j, k in enumerate(local.conflicts):
        members = [ys[i] for i in range(len(ys)) if k >> i & 1]
        red = {"color": "#b22222", "penwidth": "3"} if k in essential else {"color": "#2f6db5"}
        if len(members) == 2:
            g.edge(members[0], members[1], **red)
            continue
        hub = f"__k{j}"
        g.node(hub, "", shape="circle", width="0.18", style="filled", fillcolor="#cccccc")
        for y in members:
            g.edge(hub, y, style="dashed", **red)
    return g


def _neighbor_order(ys: list[str], neighbors) -> list[str] | None:
    """The observations along the neighbour relation when it is one chain or ring."""
    adj: dict[str, set[str]] = {y: set() for y in ys}
    for pair in neighbors:
        a, b = sorted(pair) if len(pair) == 2 else (next(iter(pair)),) * 2
        if a != b:
            adj[a].add(b)
            adj[b].add(a)
    if not neighbors or any(len(v) > 2 for v in adj.values()):
        return None
    ends = [y for y in ys if len(adj[y]) <= 1]
    start = ends[0] if ends else ys[0]
    out, prev, cur = [start], None, start
    while True:
        # in the order of Y, not of a set: the picture must not depend on the hash seed
        nxt = [z for z in ys if z in adj[cur] and z != prev and z not in out]
        if not nxt:
            break
        prev, cur = cur, nxt[0]
        out.append(cur)
    return out if len(out) == len(ys) else None


def dot_available() -> bool:
    return shutil.which("dot") is not None


def build(
    world: World,
    what: str,
    *,
    cover: Cover | None = None,
    graph: BeliefGraph | None = None,
    semantics: str = "strong",
) -> graphviz.Digraph | graphviz.Graph:
    if what not in MODES:
        raise InputError("", "--what", f"must be one of {', '.join(MODES)}, got {what!r}")
    if what == "world":
        g = world_dot(world)
        if g.engine != "neato":  # a grid carries its legend in the caption
            _legend(g, beliefs=False)
        return g
    if what == "beliefs":
        g = beliefs_dot(graph or BeliefGraph(world))
        _legend(g, beliefs=True)
        return g
    if cover is None:
        raise InputError(world.source, "--cover", f"--what {what} needs a cover")
    if what == "sensor":
        return sensor_dot(world, cover)
    graph = graph or BeliefGraph(world)
    if what == "plan":
        g = plan_dot(graph, cover, semantics)
        if g.engine != "neato":  # a plan on a grid carries its legend in the caption
            _legend(g, beliefs=True)
        return g
    if what == "conflicts":
        return conflicts_dot(graph, cover)
    return sensor_dot(world, cover)


#: plans with more beliefs than this are written as DOT source, not laid out
READABLE_NODES = 300


def picture(
    world: World,
    what: str,
    fmt: str = "svg",
    *,
    cover: Cover | None = None,
    graph: BeliefGraph | None = None,
    semantics: str = "strong",
) -> tuple[str, bytes, str]:
    """The picture's bytes: ``(format written, data, why not fmt or "")``.

    Without Graphviz's ``dot`` program (or when it fails) the format is
    ``dot`` and the data is the DOT source, so nothing is lost.
    """
    g = build(world, what, cover=cover, graph=graph, semantics=semantics)
    if fmt == "dot":
        return "dot", g.source.encode(), ""
    nodes = getattr(g, "jpsd_nodes", 0)
    if nodes > READABLE_NODES:  # Graphviz takes minutes there, and nobody reads the result
        if getattr(g, "jpsd_kind", "plan") == "world":
            why = (
                f"the world has {nodes} vertices, past the {READABLE_NODES} a picture shows "
                "readably, so Graphviz is not run (a map world is drawn as its map; "
                "--what sensor draws what a sensor tells apart)"
            )
        else:
            why = (
                f"the plan has {nodes} beliefs, past the {READABLE_NODES} a picture shows "
                "readably, so Graphviz is not run (--cover with a coarser sensor, e.g. the "
                "cheapest, draws a smaller plan)"
            )
        return "dot", g.source.encode(), why
    if not dot_available():
        return "dot", g.source.encode(), "Graphviz 'dot' not found"
    try:
        return fmt, g.pipe(format=fmt), ""
    except (graphviz.ExecutableNotFound, graphviz.CalledProcessError) as err:
        first = str(err).splitlines()[0][:200]
        return "dot", g.source.encode(), f"Graphviz failed ({first})"


def picture_message(target: Path, written: Path, why: str) -> str:
    """One line saying what was written, and why not the target when it was not."""
    if written == target:
        return f"wrote {target}"
    if why.endswith("not found"):
        return f"{why}: wrote {written} instead of {target} (install graphviz)"
    return f"{why}: wrote {written} instead of {target}"


def render_to_file(
    world: World,
    what: str,
    target: str | Path,
    *,
    cover: Cover | None = None,
    graph: BeliefGraph | None = None,
    semantics: str = "strong",
) -> str:
    """Write the picture; returns a one-line message saying what was written.

    The format follows the suffix (.svg, .png, .pdf, .dot). Without Graphviz's
    ``dot`` program the DOT source is written beside the target instead.
    """
    target = Path(target)
    fmt = target.suffix.lstrip(".").lower() or "svg"
    got, data, why = picture(world, what, fmt, cover=cover, graph=graph, semantics=semantics)
    written = target if got == fmt else target.with_suffix(".dot")
    target.parent.mkdir(parents=True, exist_ok=True)
    written.write_bytes(data)
    return picture_message(target, written, why)


def inline_svg(build) -> str:
    """Inline SVG of a Graphviz picture, or '' when dot is missing."""
    if not dot_available():
        return ""
    svg = build().pipe(format="svg").decode("utf-8")
    svg = re.sub(r"^<\?xml[^>]*>\s*", "", svg)
    return re.sub(r"<!DOCTYPE[^>]*>\s*", "", svg)


def world_svg(world: World) -> str | None:
    """The world's picture as inline SVG, for a notebook (None without Graphviz)."""
    return inline_svg(lambda: build(world, "world")) or None
