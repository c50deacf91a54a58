"""``jpsd render``'s searches and checks: which cover a picture shows, and what the picture
of it needs (its check, its beliefs, the essential distinctions); :mod:`jpsd.report.render`
draws what this computed.

Invariants
----------
- A plan picture draws the cover's own check on the graph it is drawn on: the plan's
  or the trap's beliefs when no all-sensors graph is given (a blind robot's whole
  graph explodes), so the picture and ``jpsd check`` cannot disagree.
- Without ``--cover`` or ``--upper`` a plan or sensor picture shows the cheapest
  sufficient sensor (the oracle engine), or why even the finest sensor fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..runtime.run import Deadline
from ..sensing.beliefs import BeliefGraph
from ..sensing.covers import Cover, finest_cover
from ..world.model import World

#: seconds ``render --what plan`` gives the search for the cheapest sensor (and the plan's
#: own check) without --time-limit
RENDER_SECONDS = 30.0


@dataclass
class Drawing:
    """The cover a ``render`` command draws and what it says beside the picture; ``stopped``
    (the words of why) when the upper cover asked for was not reached in time."""

    cover: Cover | None = None
    graph: BeliefGraph | None = None
    note: str = ""
    stopped: str = ""


def what_to_draw(
    world: World,
    what: str,
    *,
    cover: Cover | None = None,
    upper: int | None = None,
    constraints=None,
    custom=(),
    time_limit: float | None = None,
    semantics: str = "strong",
    source: str = "",
) -> Drawing:
    """The cover ``jpsd render --what WHAT`` draws: ``cover`` when given, else the
    cheapest sufficient sensor (plain plan and sensor pictures), else upper cover
    ``upper`` (default 1) of the all-sensors engine under the constraints."""
    from ..encode.encoding import Constraints
    from ..errors import InputError
    from ..sensing.covers import LISTED_Y
    from ..sensing.words import plural, set_words

    cons = constraints or Constraints()
    plain = not world.stipulations and cons == Constraints() and not custom
    if cover is not None:
        return Drawing(cover=cover)
    if what in ("plan", "sensor") and not upper and plain:
        from ..search.optimizer import optimize

        r = optimize(world, time_limit=time_limit or RENDER_SECONDS, semantics=semantics)
        if r.cover is None:
            note = "no sensor suffices: this is why even the finest sensor fails"
            return Drawing(cover=finest_cover(len(world.observations)), note=note)
        how = "" if r.optimal else ", not proved the cheapest"
        words = "  ".join(set_words(m, world.observations) for m in r.cover)
        note = (
            f"the cheapest sufficient sensor ({plural(r.cost, 'reading')}{how}): {words}; "
            "--upper N draws an upper cover instead"
        )
        return Drawing(cover=r.cover, note=note)
    if what not in ("plan", "sensor", "conflicts"):
        return Drawing()
    if semantics == "almost-sure":
        raise InputError(
            "",
            "--semantics",
            "almost-sure has no upper covers (SPEC section 11): draw the cheapest sensor's "
            "plan (no --upper, no constraints) or give --cover",
        )
    n = upper or 1
    if n < 1:
        raise InputError("", "--upper", f"must be at least 1, got {n}")
    from ..search.engine import Enumeration

    graph = BeliefGraph(world)
    run = Enumeration(world, cons, graph=graph, limit=n, custom=list(custom), time_limit=time_limit)
    # past LISTED_Y the local part stands for the cover (same plan, same verdict)
    big = len(world.observations) > LISTED_Y
    found = [r.local.local if big and r.local is not None else r.cover for r in run]
    if len(found) >= n:
        return Drawing(cover=found[n - 1], graph=graph)
    if upper and run.complete:
        there = plural(len(found), "upper cover")
        raise InputError(
            source, "--upper", f"there {'is' if len(found) == 1 else 'are'} only {there}"
        )
    if upper:
        return Drawing(graph=graph, stopped=f"{run.stop_reason} before upper cover {n}")
    # no sufficient sensor at all: draw why the finest one fails
    return Drawing(cover=finest_cover(len(world.observations)), graph=graph)


def drawn(
    world: World,
    what: str,
    *,
    cover: Cover | None = None,
    graph: BeliefGraph | None = None,
    semantics: str = "strong",
    time_limit: float | None = None,
) -> dict[str, Any]:
    """What :func:`jpsd.report.render.build` needs to draw ``what`` of ``cover``: the
    graph it is drawn on, the cover's check there (a plan), the essential distinctions
    (conflicts)."""
    if cover is None or what not in ("plan", "conflicts"):
        return {"graph": graph}
    if what == "plan":
        if graph is None:
            from ..sensing.certify import certified_check

            deadline = Deadline.within(time_limit or RENDER_SECONDS).at
            graph = certified_check(world, cover, deadline=deadline, semantics=semantics)[1]
        if semantics == "almost-sure":
            from ..sensing.almostsure import check_almost_sure

            return {"graph": graph, "checked": check_almost_sure(graph, cover)}
        from ..sensing.checker import check

        return {"graph": graph, "checked": check(graph, cover)}
    from ..search.distinguish import essential_distinctions
    from ..sensing.local import LocalSets
    from ..world.model import require_plain

    require_plain(world, "--what conflicts")
    graph = graph or BeliefGraph(world)
    return {"graph": graph, "essential": essential_distinctions(graph, LocalSets(graph))}
