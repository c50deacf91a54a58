"""The report under probability one (SPEC section 11): the page of partitions and parts,
and the two semantics side by side (``report --semantics both``)."""

from __future__ import annotations

import html
from typing import Any

from ..runtime.run import Deadline
from ..sensing.words import labels
from ..world.model import World
from .sections import (
    Budget,
    _cheapest_section,
    _head,
    _page,
    _parts_section,
    _plan_text,
    _short_page,
    stop_words,
)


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
