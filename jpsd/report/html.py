"""``jpsd report``: one self-contained HTML page about a world and its sensors, drawn
from the :class:`~jpsd.report.findings.Findings` that :mod:`jpsd.tasks.page` computed.

The page opens with the answer in one sentence (the cheapest sensor, proved or not) and,
on a map, the map coloured by it; then the world, the upper covers in words (the first
few open, the rest folded under a count, and why the list stopped), the conflict
pictures of the first few, the essential distinctions and free merges, the cheapest
sensor with its proof, and a witness plan, folded. Past the all-sensors graph
(:func:`oracle_page`) the plan is drawn on the map and the distinctions are over
partitions. Every picture is inline SVG: the page needs no other file and no network.
Without Graphviz's ``dot`` the pictures are left out and the page says so. Worlds with
stipulations get the table and the plan only (SPEC section 9). The shared parts are in
:mod:`jpsd.report.sections`, the pages of probability one in :mod:`jpsd.report.sure`.
Nothing here runs a search.
"""

from __future__ import annotations

import html
from typing import Any

from ..sensing.words import labels, plural, set_words
from ..world.model import World
from .findings import Findings
from .sections import (
    _cheapest_section,
    _covers_data,
    _covers_table,
    _headline,
    _page,
    _parts_section,
    _plan_text,
    _world_section,
    budget_note,
    stop_words,
)


def strong_page(world: World, f: Findings) -> tuple[str, dict[str, Any]]:
    """(the HTML page, the data it shows) of the all-sensors graph's upper covers — the
    data is what the tests hold the page to."""
    from . import render
    from .reporters import conflict_words

    ys = world.observations
    covers, graph = f.found, f.graph
    data: dict[str, Any] = {
        "instance": world.name,
        "observations": list(ys),
        "complete": f.complete,
        "covers": _covers_data(covers, ys),
    }
    parts = [f"<h1>{html.escape(world.name)}: which sensors suffice</h1>"]
    if world.description:
        parts.append(f"<p>{html.escape(world.description)}</p>")
    parts.append(
        f"<p>{plural(len(ys), 'observation')}, {plural(len(graph), 'belief')}, "
        f"{plural(len(covers), 'upper cover')} shown"
        + ("" if f.complete else f" ({html.escape(stop_words(f.stop_reason, f.limit))})")
        + ".</p>"
    )
    if not f.complete:
        data["stopped"] = str(f.stop_reason)
    parts.append(_world_section(world))
    parts.append(_covers_table(covers, ys))
    if f.constraints is not None:
        from .reporters import constraint_words

        parts.insert(2, f"<p>Under {html.escape(constraint_words(f.constraints))}.</p>")
    d = f.distinctions
    if d is not None:
        data["essential"] = [labels(k, ys) for k in d.essential]
        data["free"] = [labels(k, ys) for k in d.free]
        ess = conflict_words(d.essential, ys) if d.essential else "none"
        free = " ".join(set_words(m, ys) for m in d.free if m.bit_count() > 1) or "none"
        parts.append(
            "<h2>Over all upper covers</h2>"
            f"<p><b>Essential distinctions</b> (every sufficient sensor makes them): "
            f"{html.escape(ess)}</p><p><b>Free merges</b> (always safe): {html.escape(free)}</p>"
        )
        for i, c in enumerate(covers[: f.pictures], start=1):
            svg = render.inline_svg(
                lambda c=c: render.conflicts_dot(
                    graph, c.local.local if c.local else c.cover, d.essential
                )
            )
            if svg:
                parts.append(f"<h2>Conflicts of upper cover {i}</h2>{svg}")
    if f.best is not None:
        parts.append(_cheapest_section(f.best, ys, data))
        parts.insert(1, _headline(world, f.best, ys))
    if f.design is not None:
        parts.append(_parts_section(f.design, data))
    if covers:
        k = min(max(f.plan_of, 1), len(covers))
        lines = _plan_text(covers[k - 1].plan)
        parts.append(
            f"<h2>A witness plan</h2><details><summary>the plan of upper cover {k}</summary>"
            f"<pre>{html.escape(lines)}</pre></details>"
        )
    parts += budget_note(f, data)
    return _page(world, parts), data


def oracle_page(world: World, f: Findings) -> tuple[str, dict[str, Any]]:
    """The page where the all-sensors graph is too large: the answer first (the cheapest
    sensor with its proof, on the map where there is one, and its plan), then what every
    sufficient partition tells apart, then the upper covers the oracle engine found (lazy
    local sets, :mod:`jpsd.search.lazycovers`), the first few open and the rest folded."""
    from ..sensing.words import conflict_words
    from . import render

    ys = world.observations
    covers, d, best = f.found, f.distinctions, f.best
    data: dict[str, Any] = {
        "instance": world.name, "observations": list(ys), "complete": f.complete,
        "stopped": None if f.complete else str(f.stop_reason),
        "covers": _covers_data(covers, ys),
        "all_sensors": f.why,
        "essential": [labels(k, ys) for k in d.essential],
        "free": [labels(k, ys) for k in d.free],
        "distinctions_complete": d.complete,
    }  # fmt: skip
    parts = [f"<h1>{html.escape(world.name)}: which sensors suffice</h1>",
             _headline(world, best, ys)]  # fmt: skip
    if world.description:
        parts.append(f"<p>{html.escape(world.description)}</p>")
    parts.append(_cheapest_section(best, ys, data))
    if best.cover is not None:
        plan = f.plan
        parts.append("<h2>A witness plan: the cheapest sensor's</h2>")
        pos = render.grid_cells(world)
        if pos is not None and plan is not None:
            title = f"{world.name}: the cheapest sensor's plan"
            pic = render.inline_svg(lambda: render.grid_plan_dot(plan, pos, title))
            if pic:
                parts.append("<h3>Its plan on the map</h3>" + pic)
        lines = _plan_text(plan)
        parts.append(
            "<details><summary>the plan of the cheapest sensor, as text</summary>"
            f"<pre>{html.escape(lines)}</pre></details>"
        )
    ess = conflict_words(d.essential, ys, most=12) if d.essential else "none"
    free = " ".join(set_words(m, ys) for m in d.free if m.bit_count() > 1) or "none"
    open_ = "" if d.complete else " (the time ended the listing: no free merge is claimed)"
    parts.append(
        "<h2>Distinctions over every sufficient partition</h2>"
        f"<p><b>Essential</b> (every sufficient sensor makes them): {html.escape(ess)}</p>"
        f"<p><b>Free merges</b> (every coarsest sufficient partition makes them): "
        f"{html.escape(free)}{html.escape(open_)}</p>"
    )
    stopped = "" if f.complete else f" ({stop_words(str(f.stop_reason), f.limit)})"
    parts.append(
        f"<p>{plural(len(ys), 'observation')}; the all-sensors belief graph is too large "
        f"here ({html.escape(f.why)}), so the upper covers come from the oracle engine, one "
        f"sensor's own beliefs at a time: {plural(len(covers), 'upper cover')}"
        f"{html.escape(stopped)}.</p>"
    )
    none = (
        "None yet: the list was still open when its share of the time ended. The cheapest "
        "sensor above answers at this size, and so does jpsd enumerate --partition "
        "--coarsest (the deterministic sensors)."
    )
    if f.unfinished_conflicts is not None:
        none += (
            " A sufficient sensor was reached on the way to one, when the time ended: it "
            f"must {conflict_words(f.unfinished_conflicts, ys, most=6)} (a coarser one may "
            "suffice too)."
        )
        data["unfinished"] = f.unfinished
    parts.append(_covers_table(covers, ys, "" if f.complete else none))
    parts.append(_world_section(world))
    parts += budget_note(f, data)
    return _page(world, parts), data
