"""``jpsd report``: one self-contained HTML page about a world and its sensors.

The page holds the world picture, a table of upper covers with their
conflicts in words, their sizes and properties, the conflict picture of the
first few, the essential distinctions and free merges, the cheapest sensor
(with its proof), and the witness plan of the first upper cover, folded.
Every picture is inline SVG: the page needs no other file and no network.
Without Graphviz's ``dot`` the pictures are left out and the page says so.
Worlds with stipulations get the table and the plan only (SPEC section 9).
"""

from __future__ import annotations

import html
import time
from typing import Any

from ..runtime.run import Deadline
from ..sensing.beliefs import BeliefGraph
from ..sensing.words import labels, plural, set_words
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


class Budget:
    """``--time-limit`` split between the report's phases: each gets its share of what the
    earlier ones left (covers 5, distinctions 2, cheapest 2, parts 1), so the whole page
    stays within the limit and a fast phase hands its time on."""

    SHARES = {"covers": 5, "distinctions": 2, "cheapest": 2, "parts": 1}

    def __init__(self, time_limit: float | None, parts: bool) -> None:
        self.time_limit = time_limit
        self.deadline = Deadline.within(time_limit)
        self.phases = [p for p in self.SHARES if parts or p != "parts"]
        self.allowed: dict[str, float] = {}
        self.started: dict[str, float] = {}

    def left(self, phase: str) -> float | None:
        """The seconds ``phase`` may use, from now."""
        if self.deadline.at is None:
            return None
        rest = self.phases[self.phases.index(phase) :]
        fraction = self.SHARES[phase] / sum(self.SHARES[p] for p in rest)
        share = self.deadline.share(fraction, at_least=0.01).left(at_least=0.01)
        self.allowed[phase], self.started[phase] = round(share, 2), time.monotonic()
        return share

    def report(self) -> dict[str, dict[str, float]]:
        """Per phase that ran: the seconds it was allowed and the seconds it used."""
        starts = [*self.started.values(), time.monotonic()]
        return {
            p: {"allowed": a, "used": round(starts[i + 1] - starts[i], 2)}
            for i, (p, a) in enumerate(self.allowed.items())
        }

    def words(self) -> str:
        """The rule, not the timings, so that the same run writes the same page."""
        total = sum(self.SHARES[p] for p in self.phases)
        shares = ", ".join(f"{p} {self.SHARES[p]}/{total}" for p in self.phases)
        return (
            f"The time limit is shared by the phases: {shares} of what is left when each "
            "starts (unused time passes on)"
        )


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
        from ..search.finest import ALL_SENSORS_BELIEFS, choose_engine

        if plain and choose_engine(world, "auto", fin, task="upper") == "oracle":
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
    page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>jpsd report: {html.escape(world.name)}</title><style>{_STYLE}</style></head>"
        "<body>" + "\n".join(parts) + "</body></html>\n"
    )
    return page, data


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
#: the seconds the oracle page's distinctions get without a --time-limit (the essential
#: pairs take about one check each; the free merges list every coarsest partition, which
#: a large map may not finish: then none is claimed)
DISTINCTIONS_SECONDS = 5.0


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
        res = certified_check(world, best.cover, expect=True)[0]
        pos = render.grid_cells(world)
        if pos is not None and res.plan is not None:
            title = f"{world.name}: the cheapest sensor's plan"
            pic = render.inline_svg(lambda: render.grid_plan_dot(res.plan, pos, title))
            if pic:
                parts.append("<h2>Its plan on the map</h2>" + pic)
        lines = _plan_text(res.plan)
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


#: the subset lattice of a catalogue is drawn up to this many parts (2^5 = 32 nodes)
LATTICE_PARTS = 5


def side_by_side(world: World, deadline: Deadline) -> dict[str, Any]:
    """Strong beside almost-sure on partitions, each on the oracle engine: does the finest
    sensor suffice, the fewest readings (proved or not), and what every sufficient
    partition tells apart. Strong implies almost-sure, so the almost-sure essentials are
    among the strong ones; ``only_worst_case`` lists the rest: the distinctions only the
    worst case needs (a robot that may retry can do without them)."""
    from ..search.distinguish import partition_distinctions
    from ..search.finest import finest
    from ..search.optimizer import optimize
    from ..world.model import require_plain

    require_plain(world, "report --semantics both")
    ys = world.observations
    out: dict[str, Any] = {}
    for k, sem in enumerate(SEMANTICS_BOTH):
        share = deadline.share(1 / (len(SEMANTICS_BOTH) - k), at_least=0.01)
        fin = finest(world, share.left(at_least=0.01), sem)
        # None: the finest sensor's check passed its share of the time (unknown)
        row: dict[str, Any] = {"finest": None if fin is None else fin.sufficient}
        if row["finest"]:
            d = partition_distinctions(world, deadline=share.share(0.5), why_limit=0, semantics=sem)
            row["essential"] = [labels(m, ys) for m in d.essential]
            row["essential_complete"] = d.complete
            best = optimize(world, engine="oracle", time_limit=share.left(at_least=0.01),
                            semantics=sem)  # fmt: skip
            row["cheapest"] = best.cost
            row["optimal"] = best.optimal
        elif fin is not None:
            row["why"] = fin.reason
        out[sem] = row
    strong, sure = out["strong"], out["almost-sure"]
    if strong["finest"] and sure["finest"]:
        kept = {tuple(p) for p in sure["essential"]}
        out["only_worst_case"] = [p for p in strong["essential"] if tuple(p) not in kept]
    return out


#: the two semantics ``report --semantics both`` puts side by side
SEMANTICS_BOTH = ("strong", "almost-sure")


def _side_by_side_section(both: dict[str, Any]) -> str:
    def cell(row: dict[str, Any], key: str) -> str:
        if row["finest"] is None:
            return "unknown (time limit)" if key == "finest" else ""
        if not row["finest"]:
            return "no sensor suffices" if key == "finest" else ""
        if key == "finest":
            return "suffices"
        if key == "cheapest":
            return f"{row['cheapest']} ({'proved' if row['optimal'] else 'not proved'})"
        pairs = ", ".join(" / ".join(p) for p in row["essential"]) or "none"
        return pairs + ("" if row["essential_complete"] else " (incomplete)")

    rows = "".join(
        f"<tr><th>{title}</th>"
        + "".join(f"<td>{html.escape(cell(both[s], key))}</td>" for s in SEMANTICS_BOTH)
        + "</tr>"
        for title, key in (
            ("the finest sensor", "finest"),
            ("fewest readings", "cheapest"),
            ("must tell apart", "essential"),
        )
    )
    only = both.get("only_worst_case")
    if only is None:
        words = "One of the two has no sufficient sensor, or no answer in time: see its row."
    elif only:
        words = "Only the worst case needs: " + ", ".join(" / ".join(p) for p in only) + "."
    else:
        words = "Both need the same distinctions."
    return (
        '<h2>Worst case beside probability 1</h2><table id="semantics"><tr><th></th>'
        "<th>worst case (<code>strong</code>)</th>"
        "<th>with probability 1 (<code>almost-sure</code>)</th></tr>"
        + rows
        + f"</table><p>{html.escape(words)}</p>"
    )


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


def _almost_sure_page(world: World, budget: Budget, limit: int, catalogue):
    """The page under probability one (SPEC section 11): the finest sensor, the cheapest
    partition with its plan, the essential distinctions, the coarsest partitions and the
    parts, each on the oracle engine (one sensor's own beliefs at a time)."""
    from ..search.coarsest import CoarsestPartitions
    from ..search.distinguish import partition_distinctions
    from ..search.finest import finest
    from ..search.optimizer import optimize
    from ..sensing.certify import certified_check
    from .reporters import conflict_words, set_words

    sure = "almost-sure"
    ys = world.observations
    data: dict[str, Any] = {"instance": world.name, "observations": list(ys), "semantics": sure,
                            "complete": True, "covers": [], "partitions": []}  # fmt: skip
    fin = finest(world, budget.time_limit, sure)
    if fin is not None and not fin.sufficient:
        data["hopeless"] = fin.reason
        return _short_page(
            world,
            "No sensor suffices with probability 1: even the finest sensor fails.",
            fin.reason,
            data,
        )
    parts = _head(world)
    parts.append(
        '<p class="note">With probability 1 (<code>--semantics almost-sure</code>): every '
        "branch of the world is chance, and a plan may retry until it gets through. Upper "
        "covers do not describe the answer here (dropping a noisy reading can hurt), so this "
        "page is about partitions and parts.</p>"
    )
    run = CoarsestPartitions(world, limit=limit, time_limit=budget.left("covers"), semantics=sure)
    found = [item.cover for item in run]
    data["complete"] = run.complete
    data["partitions"] = [[labels(m, ys) for m in c] for c in found]
    rows = "".join(
        f"<tr><td>{i}</td><td>{len(c)}</td><td>"
        + html.escape("  ".join(set_words(m, ys) for m in c))
        + "</td></tr>"
        for i, c in enumerate(found, start=1)
    )
    state = "" if run.complete else f" ({html.escape(stop_words(run.stop_reason, limit))})"
    if not run.complete:
        data["stopped"] = str(run.stop_reason)
    parts.append(
        f"<h2>The coarsest sufficient partitions{state}</h2>"
        '<table id="partitions"><tr><th>#</th><th>readings</th><th>blocks</th></tr>'
        + rows
        + "</table>"
    )
    d = partition_distinctions(
        world, deadline=Deadline.within(budget.left("distinctions")), why_limit=0, semantics=sure
    )
    data["essential"] = [labels(k, ys) for k in d.essential]
    ess = conflict_words(d.essential, ys) if d.essential else "none"
    parts.append(
        "<h2>What every sufficient partition tells apart</h2>"
        f"<p>{html.escape(ess)}" + ("" if d.complete else " (incomplete)") + "</p>"
    )
    best = optimize(world, engine="oracle", time_limit=budget.left("cheapest"), semantics=sure)
    parts.append(_cheapest_section(best, ys, data))
    if best.cover is not None:
        res = certified_check(world, best.cover, expect=True, semantics=sure)[0]
        lines = _plan_text(res.plan) if res.plan is not None else res.reason
        parts.append(
            "<h2>A witness plan (it may loop)</h2><details><summary>the plan of the cheapest "
            f"sensor</summary><pre>{html.escape(lines)}</pre></details>"
        )
    if catalogue:
        parts.append(_parts_section(world, catalogue, budget.left("parts"), data, sure))
    data["budget"] = budget.report()
    if data["budget"]:
        parts.append(f'<p class="note">{html.escape(budget.words())}.</p>')
    return _page(world, parts), data


def _parts_section(
    world: World, catalogue, time_limit, data: dict[str, Any], semantics: str = "strong"
) -> str:
    """The "which parts" section: minimal sets (cheapest marked) and the subset lattice."""
    from itertools import combinations

    from ..search.design import design, product
    from ..sensing.oracle import Oracle
    from . import render

    d = design(world, catalogue, time_limit=time_limit, semantics=semantics)
    data["design"] = d.to_json()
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
    if len(catalogue) <= LATTICE_PARTS and render.dot_available():
        import graphviz

        oracle = Oracle(world, semantics=semantics)
        n = len(world.observations)
        g = graphviz.Digraph("parts", graph_attr={"rankdir": "BT"})
        names = [p.name for p in catalogue]
        minimal = {frozenset(c.components) for c in d.minimal}
        subsets = [frozenset(c) for r in range(len(names) + 1) for c in combinations(names, r)]
        by_name = {p.name: p for p in catalogue}
        for s in subsets:
            ok = oracle.decide(product([by_name[x] for x in sorted(s)], n)).sufficient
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
