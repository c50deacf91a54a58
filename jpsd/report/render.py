"""Pictures: the world, its belief graph, a witness plan, and a sensor.

Built as Graphviz DOT with the ``graphviz`` Python package and laid out by
Graphviz's ``dot`` program. If ``dot`` is not installed, the ``.dot`` source is
written instead and :func:`render_to_file` says so in its message.

Nothing here checks a sensor or runs a search: a plan picture draws the check result it
is given, a conflicts picture the essential distinctions it is given
(:mod:`jpsd.tasks.pictures` computes both, and chooses the cover).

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
from ..sensing.covers import Cover, normalize, to_labels
from ..sensing.words import plural
from ..world.model import World, require_plain
from .maps import (  # noqa: F401  (the map pictures, re-exported: render.grid_cells etc.)
    grid_cells,
    grid_doomed_dot,
    grid_dot,
    grid_plan_dot,
    grid_sensor_dot,
    plan_steps,
)
from .style import _FONT, _GOAL, _LOSE, _labels

MODES = ("world", "beliefs", "plan", "sensor", "conflicts")
#: a belief-graph picture past this many beliefs is refused: it cannot be read
MAX_DRAWN_BELIEFS = 400


def _digraph(name: str, title: str) -> graphviz.Digraph:
    g = graphviz.Digraph(name=name)
    g.attr(label=title, labelloc="t", fontsize="14", fontname="Helvetica", rankdir="LR")
    g.attr("node", **_FONT)
    g.attr("edge", fontname="Helvetica", fontsize="10")
    return g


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


def plan_dot(graph: BeliefGraph, res, semantics: str = "strong") -> graphviz.Digraph:
    """The witness plan over beliefs, or the failing trail if the cover does not suffice:
    ``res`` is the cover's check on ``graph`` (a ``CheckResult`` under ``semantics``).

    Under ``semantics="almost-sure"`` (SPEC section 11) the plan may loop: an edge back to
    a belief already drawn is a retry, and reaching the goal is with probability 1. A cover
    that suffices only with a randomised plan is drawn as the words that name its choices.
    """
    world = graph.world
    sure = semantics == "almost-sure"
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


def conflicts_dot(
    graph: BeliefGraph, cover: Sequence[int], essential: Sequence[int] = ()
) -> graphviz.Graph:
    """What a sensor must tell apart, as a graph over the observations.

    Observations sit on a circle in the order of Y (or of the world's
    ``neighbors`` chain or ring when it has one); a conflict pair is an edge,
    a larger conflict a shaded hub joined to its members, and the essential
    distinctions (no sufficient sensor may merge them) are thick red.
    Worlds without stipulations only (SPEC section 9).
    """
    import math

    from ..sensing.families import ConflictFamily
    from ..sensing.local import LocalSets

    world = graph.world
    require_plain(world, "--what conflicts")
    ls = LocalSets(graph)
    local = ConflictFamily.of(ls, ls.down_closure(cover))
    essential = set(essential)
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
    checked=None,
    essential: Sequence[int] = (),
) -> graphviz.Digraph | graphviz.Graph:
    """The picture ``what`` of ``world``: a plan needs ``checked`` (the cover's check on
    ``graph``), a conflicts picture ``graph`` and the ``essential`` distinctions, as
    :func:`jpsd.tasks.pictures.drawn` computes them (``**drawn(...)``)."""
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
    if graph is None or (what == "plan" and checked is None):
        raise ValueError(f"--what {what} draws what jpsd.tasks.pictures.drawn computes")
    if what == "plan":
        g = plan_dot(graph, checked, semantics)
        if g.engine != "neato":  # a plan on a grid carries its legend in the caption
            _legend(g, beliefs=True)
        return g
    if what == "conflicts":
        return conflicts_dot(graph, cover, essential)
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
    **drawn,
) -> tuple[str, bytes, str]:
    """The picture's bytes: ``(format written, data, why not fmt or "")``.

    Without Graphviz's ``dot`` program (or when it fails) the format is
    ``dot`` and the data is the DOT source, so nothing is lost.
    """
    g = build(world, what, cover=cover, graph=graph, semantics=semantics, **drawn)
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
    **drawn,
) -> str:
    """Write the picture; returns a one-line message saying what was written.

    The format follows the suffix (.svg, .png, .pdf, .dot). Without Graphviz's
    ``dot`` program the DOT source is written beside the target instead.
    """
    target = Path(target)
    fmt = target.suffix.lstrip(".").lower() or "svg"
    got, data, why = picture(
        world, what, fmt, cover=cover, graph=graph, semantics=semantics, **drawn
    )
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
