"""The parts of a report page that every page shares: the style, the time budget, the
headline, the cheapest sensor, the plan, the covers table (folded), the world, the parts.

:mod:`jpsd.report.html` (the strong pages) and :mod:`jpsd.report.sure` (probability one)
put them together; nothing here runs a search.
"""

from __future__ import annotations

import html
from typing import Any

from ..sensing.words import labels, plural
from ..world.model import World

_STYLE = """
body { font-family: Helvetica, Arial, sans-serif; margin: 2em; max-width: 75em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0; }
tr.best td { background: #d9f2e1; font-weight: bold; }
td, th { border: 1px solid #bbb; padding: 0.3em 0.6em; vertical-align: top; text-align: left; }
td { overflow-wrap: anywhere; max-width: 40em; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; }
th { background: #eee; } .note { color: #666; } svg { max-width: 100%; height: auto; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; }
.headline { font-size: 1.2em; background: #eef6ee; padding: 0.6em; border-left: 4px solid #1b7f3b; }
"""


def budget_note(f, data: dict[str, Any]) -> list[str]:
    """The page's last line: how ``--time-limit`` was shared (``data["budget"]`` the
    timings ``f`` took when its last phase ended)."""
    data["budget"] = f.budget
    return [f'<p class="note">{html.escape(f.budget_words)}.</p>'] if f.budget else []


def _page(world: World, parts: list[str]) -> str:
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>jpsd report: {html.escape(world.name)}</title><style>{_STYLE}</style></head>"
        "<body>" + "\n".join(parts) + "</body></html>\n"
    )


def _head(world: World) -> list[str]:

    parts = [f"<h1>{html.escape(world.name)}: which sensors suffice</h1>"]
    if world.description:
        parts.append(f"<p>{html.escape(world.description)}</p>")
    parts.append(_world_section(world))
    return parts


#: a world that is not a map is drawn on the page up to this many vertices and while its
#: picture is at most WORLD_PICTURE_RATIO times as wide as high; else a table of its
#: states by observation (a 37-state PRISM model's picture is a hairline on the page)
WORLD_PICTURE_VERTICES = 150
WORLD_PICTURE_RATIO = 5.0


def _svg_ratio(svg: str) -> float:
    """An SVG's width over its height (1 when it does not say)."""
    import re

    m = re.search(r'viewBox="[-\d.]+ [-\d.]+ ([\d.]+) ([\d.]+)"', svg)
    return float(m.group(1)) / max(float(m.group(2)), 1.0) if m else 1.0


def _world_section(world: World) -> str:
    """The world: its picture (a map as its grid), or where that would not read (see
    :data:`WORLD_PICTURE_RATIO`) its states counted by observation."""
    from ..sensing.dynamics import brief_names, natural
    from . import render

    grid = render.grid_cells(world) is not None
    pic = ""
    if grid or len(world.vertices) <= WORLD_PICTURE_VERTICES:
        pic = render.inline_svg(lambda: render.build(world, "world"))
    if not grid and (len(world.vertices) > WORLD_PICTURE_VERTICES
                     or pic and _svg_ratio(pic) > WORLD_PICTURE_RATIO):  # fmt: skip
        by_y: dict[str, list[str]] = {}
        for v in world.observation_vertices:
            for labs, _ in world.out_edges[v]:
                for y in labs:
                    by_y.setdefault(y, []).append(v)
        rows = "".join(
            f"<tr><td>{html.escape(y)}</td><td>{len(set(vs))}</td>"
            f"<td>{html.escape(brief_names(sorted(set(vs), key=natural)))}</td></tr>"
            for y, vs in sorted(by_y.items(), key=lambda kv: natural(kv[0]))
        )
        n_obs = plural(len(world.observation_vertices), "observation vertex",
                       "observation vertices")  # fmt: skip
        n_act = plural(len(world.action_vertices), "action vertex", "action vertices")
        return (
            "<h2>The world</h2>"
            f"<p>{n_obs} and {n_act}: too many "
            "to draw on a page (<code>jpsd render WORLD --what world -o world.dot</code> writes "
            "the graph). Its states by what the robot observes there:</p>"
            '<table id="states"><tr><th>observation</th><th>states</th><th>which</th></tr>'
            + rows + "</table>"
        )  # fmt: skip
    if not pic:
        return '<p class="note">Graphviz is not installed: no pictures.</p>'
    return "<h2>The world</h2>" + pic


def _cheapest_section(best, ys, data: dict[str, Any]) -> str:
    """The cheapest sufficient sensor, its proof, in words (and into ``data``)."""
    from .reporters import set_words

    if best.cover is None:  # said, not dropped: the section did not fit, or nothing suffices
        data["cheapest"] = {"cost": None, "optimal": best.optimal, "proof": best.proof}
        return (
            "<h2>The cheapest sufficient sensor</h2>"
            f'<p class="note">Not found: {html.escape(best.proof or "no answer")} '
            "(<code>jpsd optimize</code> with a longer <code>--time-limit</code> goes on).</p>"
        )
    data["cheapest"] = {"cost": best.cost, "optimal": best.optimal, "sets": best.sets}
    return (
        "<h2>The cheapest sufficient sensor</h2>"
        f"<p>{plural(best.cost, 'reading')} ({'proved optimal' if best.optimal else 'not proved'}"
        f": {html.escape(best.proof)}): "
        + html.escape("  ".join(set_words(m, ys) for m in best.cover))
        + "</p>"
    )


def _headline(world: World, best, ys) -> str:
    """The answer in one sentence at the top of the page, and on a map the map coloured
    by that sensor (issue 51: the answer first, then the pictures and the lists)."""
    from . import render
    from .reporters import set_words

    if best.cover is None:
        text = f"No sufficient sensor found yet ({best.proof or 'no answer'})."
    elif len(best.cover) == 1 and best.optimal:
        text = "No sensor needed: the robot reaches its goal with one reading for everything."
    else:
        proved = "proved optimal" if best.optimal else "not proved optimal"
        sets = "  ".join(set_words(m, ys) for m in best.cover)
        text = f"{plural(len(best.cover), 'reading')} suffice ({proved}): {sets}"
    out = f'<p class="headline"><b>{html.escape(text)}</b></p>'
    if best.cover is not None and render.grid_cells(world) is not None:
        pic = render.inline_svg(lambda: render.sensor_dot(world, best.cover))
        if pic:
            out += "<h2>That sensor on the map</h2>" + pic
    return out


#: a plan on a page is cut after this many lines (a long corridor's runs to thousands)
PLAN_LINES = 1000


def _plan_text(plan) -> str:
    """A plan as indented text, cut at :data:`PLAN_LINES` with a line that says so."""
    if plan is None:
        return ""
    lines = plan.lines()
    if len(lines) > PLAN_LINES:
        more = len(lines) - PLAN_LINES
        lines = [*lines[:PLAN_LINES], f"... {more} more lines: jpsd check --cover prints them all"]
    return "\n".join(lines)


def _covers_data(covers, ys) -> list[dict[str, Any]]:
    """The upper covers as the page's data: each one's conflicts in labels, its properties."""
    return [{"conflicts": [labels(k, ys) for k in c.conflicts], "properties": c.properties}
            for c in covers]  # fmt: skip


#: upper covers shown open in the table; the rest are folded under one line with their count
FOLD_COVERS = 5
#: distinctions a table cell names (the JSON data keeps them all)
CELL_CONFLICTS = 12


def stop_words(reason: str, limit: int | None = None) -> str:
    """Why a list stopped, in words a user acts on."""
    if reason == "limit":
        return f"the first {limit or ''} shown (--limit); more may exist".replace("  ", " ")
    if reason == "time limit":
        return "the time limit ended it (a longer --time-limit goes on)"
    if reason == "belief bound":
        return "some sensor's own beliefs passed --max-beliefs (undecided)"
    if reason == "memory":
        return "the memory bound (--max-memory) ended it"
    return reason


def _covers_table(covers, ys, empty: str = "") -> str:
    """The upper covers, each in words: what it must tell apart, and its sizes; ``empty``
    is the table's one row when there are none (why, and what answers instead). Past
    :data:`FOLD_COVERS` the rest are folded under a line that counts them."""
    from .reporters import conflict_words, human_count

    rows = [f'<tr><td colspan="5" class="note">{html.escape(empty)}</td></tr>'] if (
        empty and not covers) else []  # fmt: skip
    for i, c in enumerate(covers, start=1):
        words = (conflict_words(c.conflicts, ys, most=CELL_CONFLICTS) if c.conflicts
                 else "no distinction needed")  # fmt: skip
        if getattr(c, "note", ""):
            words += f" ({c.note})"
        p = c.properties
        rows.append(
            f"<tr><td>{i}</td><td>{html.escape(words)}</td>"
            f"<td>{html.escape(human_count(p.get('outputs')))}</td>"
            f"<td>{p.get('max_overlap')}</td><td>{'yes' if p.get('partition') else 'no'}</td></tr>"
        )
    head = ('<tr><th>#</th><th>must</th><th>sets</th>'
            "<th>max overlap</th><th>partition</th></tr>")  # fmt: skip
    shown, folded = rows[:FOLD_COVERS], rows[FOLD_COVERS:]
    out = (
        "<h2>Upper covers: what each weakest sufficient sensor must tell apart</h2>"
        f'<table id="covers">{head}' + "".join(shown) + "</table>"
    )
    if folded:
        out += (
            f"<details><summary>{plural(len(folded), 'more upper cover')}</summary>"
            f'<table id="covers-more">{head}' + "".join(folded) + "</table></details>"
        )
    return out


#: the subset lattice of a catalogue is drawn up to this many parts (2^5 = 32 nodes)
LATTICE_PARTS = 5


def lattice_parts(catalogue) -> int:
    """How many parts the page's subset lattice may have: :data:`LATTICE_PARTS` where it
    is drawn (a small catalogue and Graphviz), else 0 (none is decided)."""
    from . import render

    return LATTICE_PARTS if len(catalogue) <= LATTICE_PARTS and render.dot_available() else 0


def _parts_section(d, data: dict[str, Any]) -> str:
    """The "which parts" section of :func:`~jpsd.search.design.design`'s answer ``d``:
    minimal sets (cheapest marked) and the subset lattice it decided, drawn."""
    from . import render

    data["design"] = d.to_json()
    draw = bool(d.lattice) and render.dot_available()
    out = ["<h2>Which parts to buy</h2>"]
    if d.hopeless:
        return out[0] + "<p>No combination of the parts suffices.</p>"
    cheap = d.cheapest.components if d.cheapest else None
    rows = "".join(
        f"<tr{' class=best' if c.components == cheap else ''}><td>"
        f"{html.escape(', '.join(c.components) or 'no parts at all')}</td><td>{c.cost:g}</td></tr>"
        for c in d.minimal
    )
    out.append(f"<table><tr><th>minimal set of parts</th><th>cost</th></tr>{rows}</table>")
    if d.cheapest is not None:
        how = "proved optimal" if d.cheapest.optimal else "not proved optimal"
        out.append(f"<p>Cheapest: <b>{html.escape(', '.join(cheap) or 'none')}</b> ({how}).</p>")
    if draw and d.lattice:
        import graphviz

        g = graphviz.Digraph("parts", graph_attr={"rankdir": "BT"})
        minimal = {frozenset(c.components) for c in d.minimal}
        subsets = [frozenset(names) for names in d.lattice]
        for s in subsets:
            ok = d.lattice[tuple(sorted(s))]
            style = {"style": "filled", "fillcolor": "#d9f2e1" if ok else "#f8dada"}
            if s in minimal:
                style["penwidth"] = "3"
            if cheap is not None and s == frozenset(cheap):
                style["color"] = "#1b7f3b"
            g.node("|".join(sorted(s)) or "none", ", ".join(sorted(s)) or "no parts", **style)
        for s in subsets:
            for t in subsets:
                if s < t and len(t) == len(s) + 1:
                    g.edge("|".join(sorted(s)) or "none", "|".join(sorted(t)) or "none")
        out.append(
            "<p>Every subset of the parts, from none (bottom) to all: green suffices, red does "
            "not; thick borders are the minimal sets, the cheapest has a green border.</p>"
            + render.inline_svg(lambda: g)
        )
    return "".join(out)


def _short_page(world: World, headline: str, why: str, data: dict[str, Any]):
    """The page when the answer is one sentence (nothing suffices), and why."""
    from ..sensing.dynamics import Dynamics
    from . import render

    parts = [f"<h1>{html.escape(world.name)}: which sensors suffice</h1>",
             f'<p class="headline"><b>{html.escape(headline)}</b></p>']  # fmt: skip
    pos = render.grid_cells(world)
    dyn = Dynamics(world)
    if pos is not None and dyn.initial & dyn.doomed:  # the doomed cells, on the map
        pic = render.inline_svg(
            lambda: render.grid_doomed_dot(dyn, pos, dyn.doomed, False, world.name)
        )
        if pic:
            parts.append("<h2>Where the robot is doomed</h2>" + pic)
    parts.append(f"<pre>{html.escape(why)}</pre>")
    parts += _head(world)[1:]
    return _page(world, parts), data
