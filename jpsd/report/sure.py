"""The report under probability one (SPEC section 11): the page of partitions and parts,
and the two semantics side by side (``report --semantics both``), drawn from what
:mod:`jpsd.tasks.page` computed. Nothing here runs a search."""

from __future__ import annotations

import html
from typing import Any

from ..sensing.words import labels
from ..world.model import World
from .findings import Findings
from .sections import (
    _cheapest_section,
    _head,
    _page,
    _parts_section,
    _plan_text,
    budget_note,
    stop_words,
)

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


def almost_sure_page(world: World, f: Findings) -> tuple[str, dict[str, Any]]:
    """The page under probability one (SPEC section 11): the cheapest partition with its
    plan, the essential distinctions, the coarsest partitions and the parts, each found
    on the oracle engine (one sensor's own beliefs at a time)."""
    from .reporters import conflict_words, set_words

    sure = "almost-sure"
    ys = world.observations
    data: dict[str, Any] = {"instance": world.name, "observations": list(ys), "semantics": sure,
                            "complete": f.complete, "covers": [], "partitions": []}  # fmt: skip
    parts = _head(world)
    parts.append(
        '<p class="note">With probability 1 (<code>--semantics almost-sure</code>): every '
        "branch of the world is chance, and a plan may retry until it gets through. Upper "
        "covers do not describe the answer here (dropping a noisy reading can hurt), so this "
        "page is about partitions and parts.</p>"
    )
    found = f.found
    data["partitions"] = [[labels(m, ys) for m in c] for c in found]
    rows = "".join(
        f"<tr><td>{i}</td><td>{len(c)}</td><td>"
        + html.escape("  ".join(set_words(m, ys) for m in c))
        + "</td></tr>"
        for i, c in enumerate(found, start=1)
    )
    state = "" if f.complete else f" ({html.escape(stop_words(f.stop_reason, f.limit))})"
    if not f.complete:
        data["stopped"] = str(f.stop_reason)
    parts.append(
        f"<h2>The coarsest sufficient partitions{state}</h2>"
        '<table id="partitions"><tr><th>#</th><th>readings</th><th>blocks</th></tr>'
        + rows
        + "</table>"
    )
    d = f.distinctions
    data["essential"] = [labels(k, ys) for k in d.essential]
    ess = conflict_words(d.essential, ys) if d.essential else "none"
    parts.append(
        "<h2>What every sufficient partition tells apart</h2>"
        f"<p>{html.escape(ess)}" + ("" if d.complete else " (incomplete)") + "</p>"
    )
    parts.append(_cheapest_section(f.best, ys, data))
    if f.best.cover is not None:
        lines = _plan_text(f.plan) if f.plan is not None else f.plan_words
        parts.append(
            "<h2>A witness plan (it may loop)</h2><details><summary>the plan of the cheapest "
            f"sensor</summary><pre>{html.escape(lines or '')}</pre></details>"
        )
    if f.design is not None:
        parts.append(_parts_section(f.design, data))
    parts += budget_note(f, data)
    return _page(world, parts), data


def with_side_by_side(page: str, both: dict[str, Any]) -> str:
    """``page`` with the two semantics' table before its world section (or after its title)."""
    at = page.index("<h2>The world</h2>") if "<h2>The world</h2>" in page else page.index("</h1>")
    return page[:at] + _side_by_side_section(both) + page[at:]
