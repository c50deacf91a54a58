"""``jpsd report``: one self-contained HTML page about a world and its sensors.

The page opens with the answer in one sentence (the cheapest sensor, proved or not) and,
on a map, the map coloured by it; then the world, the upper covers in words (the first
few open, the rest folded under a count, and why the list stopped), the conflict
pictures of the first few, the essential distinctions and free merges, the cheapest
sensor with its proof, and a witness plan, folded. Past the all-sensors graph
(:func:`_oracle_page`) the plan is drawn on the map and the distinctions are over
partitions. Every picture is inline SVG: the page needs no other file and no network.
Without Graphviz's ``dot`` the pictures are left out and the page says so. Worlds with
stipulations get the table and the plan only (SPEC section 9). The shared parts are in
:mod:`jpsd.report.sections`, the pages of probability one in :mod:`jpsd.report.sure`.
"""

from __future__ import annotations

import html
from typing import Any

from ..runtime.run import Deadline
from ..sensing.beliefs import BeliefGraph
from ..sensing.words import labels, plural, set_words
from ..world.model import World
from .sections import (  # noqa: F401  (Budget and FOLD_COVERS: what callers and tests read)
    FOLD_COVERS,
    Budget,
    _cheapest_section,
    _covers_data,
    _covers_table,
    _head,
    _headline,
    _page,
    _parts_section,
    _plan_text,
    _short_page,
    _world_section,
    stop_words,
)
from .sure import SEMANTICS_BOTH, _almost_sure_page, _side_by_side_section, side_by_side  # noqa: F401


def build_report(
    world: World,
    *,
    limit: int = 20,
    pictures: int = 3,
    time_limit: float | None = None,
    constraints=None,
    custom=(),
    plan: int = 1,
    catalogue=None,
    semantics: str = "strong",
) -> tuple[str, dict[str, Any]]:
    """(the HTML page, the data it shows) — the data is what the tests hold the page to.

    ``catalogue`` (a list of :class:`~jpsd.search.design.Part`) adds a "which parts"
    section: the minimal sufficient sets, the cheapest highlighted, and up to
    five parts the lattice of every subset, coloured by sufficiency.
    ``semantics="almost-sure"`` (SPEC section 11) writes the page of partitions and
    parts instead: upper covers do not describe the answer there. ``semantics="both"``
    opens the page with the two side by side (:func:`side_by_side`), then goes on as
    under strong, or as under almost-sure where no sensor suffices in the worst case.
    """
    from ..search.engine import Enumeration
    from ..world.constraints import Constraints
    from . import render
    from .reporters import conflict_words, set_words

    cons = constraints or Constraints()
    plain = cons == Constraints() and not custom
    budget = Budget(time_limit, catalogue is not None)
    ys = world.observations
    if semantics == "both":
        return _both_page(world, budget, limit, pictures, time_limit, catalogue, plan, cons, custom)
    if semantics == "almost-sure":
        from ..world.model import require_plain

        require_plain(world, "report --semantics almost-sure")
        if not plain:
            from ..errors import InputError

            raise InputError("", "--semantics", "almost-sure reports take no cover constraints")
        return _almost_sure_page(world, budget, limit, catalogue)
    if not world.stipulations:  # the quick answers first: nothing can suffice
        from ..search.finest import finest

        fin = finest(world, time_limit)
        if fin is not None and not fin.sufficient:
            return _short_page(
                world,
                "No sensor suffices: even the finest sensor (every observation its own "
                "reading) fails.",
                fin.reason,
                {"instance": world.name, "observations": list(ys), "complete": True,
                 "covers": [], "hopeless": fin.reason, "budget": {}},
            )  # fmt: skip
        from ..search.finest import ALL_SENSORS_BELIEFS, upper_engine

        if upper_engine(world, finest=fin, constraints=cons, custom=custom) == "oracle":
            why = f"past {ALL_SENSORS_BELIEFS} beliefs"
            return _oracle_page(world, why, budget, limit)
    from ..sensing.beliefs import GraphTooLarge

    try:
        graph = BeliefGraph(world, deadline=budget.deadline.at)
    except GraphTooLarge as err:
        if world.stipulations or not plain:
            raise
        return _oracle_page(world, str(err), budget, limit)
    run = Enumeration(
        world, cons, graph=graph, limit=limit, time_limit=budget.left("covers"), custom=list(custom)
    )
    covers = list(run)
    data: dict[str, Any] = {
        "instance": world.name,
        "observations": list(ys),
        "complete": run.complete,
        "covers": _covers_data(covers, ys),
    }
    parts = [f"<h1>{html.escape(world.name)}: which sensors suffice</h1>"]
    if world.description:
        parts.append(f"<p>{html.escape(world.description)}</p>")
    parts.append(
        f"<p>{plural(len(ys), 'observation')}, {plural(len(graph), 'belief')}, "
        f"{plural(len(covers), 'upper cover')} shown"
        + ("" if run.complete else f" ({html.escape(stop_words(run.stop_reason, limit))})")
        + ".</p>"
    )
    if not run.complete:
        data["stopped"] = str(run.stop_reason)
    parts.append(_world_section(world))
    parts.append(_covers_table(covers, ys))
    if not plain:
        from .reporters import constraint_words

        parts.insert(2, f"<p>Under {html.escape(constraint_words(cons.as_dict()))}.</p>")
    if not world.stipulations and covers and plain:
        from ..search.distinguish import distinctions

        d = distinctions(world, graph=graph, why_limit=0, time_limit=budget.left("distinctions"))
        data["essential"] = [labels(k, ys) for k in d.essential]
        data["free"] = [labels(k, ys) for k in d.free]
        ess = conflict_words(d.essential, ys) if d.essential else "none"
        free = " ".join(set_words(m, ys) for m in d.free if m.bit_count() > 1) or "none"
        parts.append(
            "<h2>Over all upper covers</h2>"
            f"<p><b>Essential distinctions</b> (every sufficient sensor makes them): "
            f"{html.escape(ess)}</p><p><b>Free merges</b> (always safe): {html.escape(free)}</p>"
        )
        for i, c in enumerate(covers[:pictures], start=1):
            svg = render.inline_svg(
                lambda c=c: render.conflicts_dot(graph, c.local.local if c.local else c.cover)
            )
            if svg:
                parts.append(f"<h2>Conflicts of upper cover {i}</h2>{svg}")
        from ..search.optimizer import optimize

        best = optimize(world, graph=graph, time_limit=budget.left("cheapest"))
        parts.append(_cheapest_section(best, ys, data))
        parts.insert(1, _headline(world, best, ys))
    if catalogue:
        parts.append(_parts_section(world, catalogue, budget.left("parts"), data))
    if covers:
        k = min(max(plan, 1), len(covers))
        lines = _plan_text(covers[k - 1].plan)
        parts.append(
            f"<h2>A witness plan</h2><details><summary>the plan of upper cover {k}</summary>"
            f"<pre>{html.escape(lines)}</pre></details>"
        )
    data["budget"] = budget.report()
    if data["budget"]:
        parts.append(f'<p class="note">{html.escape(budget.words())}.</p>')
    return _page(world, parts), data


#: the seconds the oracle page's distinctions get without a --time-limit (the essential
#: pairs take about one check each; the free merges list every coarsest partition, which
#: a large map may not finish: then none is claimed)
DISTINCTIONS_SECONDS = 5.0


def _oracle_page(world: World, why: str, budget: Budget, limit: int):
    """The page where the all-sensors graph is too large: the answer first (the cheapest
    sensor with its proof, on the map where there is one, and its plan), then what every
    sufficient partition tells apart, then the upper covers the oracle engine finds (lazy
    local sets, :mod:`jpsd.search.lazycovers`), the first few open and the rest folded."""
    from ..search.distinguish import partition_distinctions
    from ..search.lazycovers import LazyEnumeration
    from ..search.optimizer import optimize
    from ..sensing.certify import certified_check
    from ..sensing.words import conflict_words
    from . import render

    ys = world.observations
    run = LazyEnumeration(world, limit=limit, time_limit=budget.left("covers"))
    covers = list(run)
    share = budget.left("distinctions")
    d = partition_distinctions(world, why_limit=0, deadline=Deadline.within(
        DISTINCTIONS_SECONDS if share is None else share))  # fmt: skip
    best = optimize(world, engine="oracle", time_limit=budget.left("cheapest"))
    data: dict[str, Any] = {
        "instance": world.name, "observations": list(ys), "complete": run.complete,
        "stopped": None if run.complete else str(run.stop_reason),
        "covers": _covers_data(covers, ys),
        "all_sensors": why,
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
        # optimize re-checked its answer and kept the plan; only a re-check it had no time
        # for is made here
        plan = best.plan or certified_check(world, best.cover, expect=True)[0].plan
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
    stopped = "" if run.complete else f" ({stop_words(str(run.stop_reason), limit)})"
    parts.append(
        f"<p>{plural(len(ys), 'observation')}; the all-sensors belief graph is too large "
        f"here ({html.escape(why)}), so the upper covers come from the oracle engine, one "
        f"sensor's own beliefs at a time: {plural(len(covers), 'upper cover')}"
        f"{html.escape(stopped)}.</p>"
    )
    none = (
        "None yet: the list was still open when its share of the time ended. The cheapest "
        "sensor above answers at this size, and so does jpsd enumerate --partition "
        "--coarsest (the deterministic sensors)."
    )
    ks = None if run.complete else run.setting.unfinished
    if ks is not None:
        none += (
            " A sufficient sensor was reached on the way to one, when the time ended: it "
            f"must {conflict_words(ks, ys, most=6)} (a coarser one may suffice too)."
        )
        data["unfinished"] = run.unfinished
    parts.append(_covers_table(covers, ys, "" if run.complete else none))
    parts.append(_world_section(world))
    data["budget"] = budget.report()
    if data["budget"]:
        parts.append(f'<p class="note">{html.escape(budget.words())}.</p>')
    return _page(world, parts), data


def _both_page(world, budget, limit, pictures, time_limit, catalogue, plan, cons, custom):
    """``report --semantics both``: the side-by-side table first, then the page of the
    semantics under which something suffices (strong first)."""
    both = side_by_side(world, budget.deadline.share(0.3))
    main = "almost-sure" if both["strong"]["finest"] is False else "strong"
    left = budget.deadline.left()
    page, data = build_report(
        world, limit=limit, pictures=pictures, time_limit=left, constraints=cons,
        custom=custom, plan=plan, catalogue=catalogue, semantics=main,
    )  # fmt: skip
    data["both"] = both
    data["semantics"] = main
    at = page.index("<h2>The world</h2>") if "<h2>The world</h2>" in page else page.index("</h1>")
    page = page[:at] + _side_by_side_section(both) + page[at:]
    return page, data
