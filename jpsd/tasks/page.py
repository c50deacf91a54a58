"""``jpsd report``'s searches: every answer a report page shows is computed here, in the
page's time budget, and handed to :mod:`jpsd.report` as
:class:`~jpsd.report.findings.Findings` to draw.

Invariants
----------
- The engine is chosen once per page (:func:`jpsd.search.finest.upper_engine` after
  the finest sensor's check), as the CLI's ``enumerate`` chooses it.
- The phases run in the order of :class:`~jpsd.runtime.run.Budget` (covers,
  distinctions, cheapest, parts), each in its share of what the earlier ones left;
  the timings are taken when the last one ends.
- Every plan shown is one the solver-free checker accepted (``optimize`` re-checks its
  answer; a re-check it had no time for is made here).
"""

from __future__ import annotations

from typing import Any

from ..report.findings import Findings
from ..runtime.run import Budget, Deadline
from ..world.model import World

#: the seconds the oracle page's distinctions get without a --time-limit (the essential
#: pairs take about one check each; the free merges list every coarsest partition, which
#: a large map may not finish: then none is claimed)
DISTINCTIONS_SECONDS = 5.0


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
    from ..report import html
    from ..report.sections import _short_page
    from ..search.engine import Enumeration
    from ..world.constraints import Constraints

    cons = constraints or Constraints()
    plain = cons == Constraints() and not custom
    budget = Budget(time_limit, catalogue is not None)
    if semantics == "both":
        return _both_page(world, budget, limit, pictures, catalogue, plan, cons, custom)
    if semantics == "almost-sure":
        from ..world.model import require_plain

        require_plain(world, "report --semantics almost-sure")
        if not plain:
            from ..errors import InputError

            raise InputError("", "--semantics", "almost-sure reports take no cover constraints")
        return _almost_sure_page(world, budget, limit, catalogue)
    if not world.stipulations:  # the quick answers first: nothing can suffice
        from ..search.finest import ALL_SENSORS_BELIEFS, finest, upper_engine

        fin = finest(world, time_limit)
        if fin is not None and not fin.sufficient:
            return _short_page(
                world,
                "No sensor suffices: even the finest sensor (every observation its own "
                "reading) fails.",
                fin.reason,
                {"instance": world.name, "observations": list(world.observations),
                 "complete": True, "covers": [], "hopeless": fin.reason, "budget": {}},
            )  # fmt: skip
        if upper_engine(world, finest=fin, constraints=cons, custom=custom) == "oracle":
            return _oracle_page(world, f"past {ALL_SENSORS_BELIEFS} beliefs", budget, limit)
    from ..sensing.beliefs import BeliefGraph, GraphTooLarge

    try:
        graph = BeliefGraph(world, deadline=budget.deadline.at)
    except GraphTooLarge as err:
        if world.stipulations or not plain:
            raise
        return _oracle_page(world, str(err), budget, limit)
    run = Enumeration(
        world, cons, graph=graph, limit=limit, time_limit=budget.left("covers"), custom=list(custom)
    )
    f = Findings(kind="strong", limit=limit, found=list(run), graph=graph, pictures=pictures,
                 plan_of=plan, constraints=None if plain else cons.as_dict())  # fmt: skip
    f.complete, f.stop_reason = run.complete, run.stop_reason
    if not world.stipulations and f.found and plain:
        from ..search.distinguish import distinctions
        from ..search.optimizer import optimize

        f.distinctions = distinctions(
            world, graph=graph, why_limit=0, time_limit=budget.left("distinctions")
        )
        f.best = optimize(world, graph=graph, time_limit=budget.left("cheapest"))
    f.design = _design(world, catalogue, budget, "strong")
    _timings(f, budget)
    return html.strong_page(world, f)


def _oracle_page(world: World, why: str, budget: Budget, limit: int):
    """The page past the all-sensors graph: the lazy upper covers, the distinctions over
    partitions and the cheapest sensor, each on the oracle engine."""
    from ..report import html
    from ..search.distinguish import partition_distinctions
    from ..search.lazycovers import LazyEnumeration
    from ..search.optimizer import optimize
    from ..sensing.certify import certified_check

    run = LazyEnumeration(world, limit=limit, time_limit=budget.left("covers"))
    f = Findings(kind="oracle", limit=limit, found=list(run), why=why)
    f.complete, f.stop_reason = run.complete, run.stop_reason
    if not run.complete and run.setting.unfinished is not None:
        f.unfinished_conflicts, f.unfinished = run.setting.unfinished, run.unfinished
    share = budget.left("distinctions")
    f.distinctions = partition_distinctions(world, why_limit=0, deadline=Deadline.within(
        DISTINCTIONS_SECONDS if share is None else share))  # fmt: skip
    f.best = optimize(world, engine="oracle", time_limit=budget.left("cheapest"))
    if f.best.cover is not None:
        # optimize re-checked its answer and kept the plan; only a re-check it had no time
        # for is made here
        f.plan = f.best.plan or certified_check(world, f.best.cover, expect=True)[0].plan
    _timings(f, budget)
    return html.oracle_page(world, f)


def _almost_sure_page(world: World, budget: Budget, limit: int, catalogue):
    """The page under probability one (SPEC section 11): the finest sensor, the coarsest
    partitions, the essential distinctions, the cheapest partition with its plan and the
    parts, each on the oracle engine."""
    from ..report import sure as page
    from ..report.sections import _short_page
    from ..search.coarsest import CoarsestPartitions
    from ..search.distinguish import partition_distinctions
    from ..search.finest import finest
    from ..search.optimizer import optimize
    from ..sensing.certify import certified_check

    sem = "almost-sure"
    fin = finest(world, budget.time_limit, sem)
    if fin is not None and not fin.sufficient:
        data = {"instance": world.name, "observations": list(world.observations),
                "semantics": sem, "complete": True, "covers": [], "partitions": [],
                "hopeless": fin.reason}  # fmt: skip
        return _short_page(
            world, "No sensor suffices with probability 1: even the finest sensor fails.",
            fin.reason, data,
        )  # fmt: skip
    run = CoarsestPartitions(world, limit=limit, time_limit=budget.left("covers"), semantics=sem)
    f = Findings(kind=sem, limit=limit, found=[item.cover for item in run])
    f.complete, f.stop_reason = run.complete, run.stop_reason
    f.distinctions = partition_distinctions(
        world, deadline=Deadline.within(budget.left("distinctions")), why_limit=0, semantics=sem
    )
    f.best = optimize(world, engine="oracle", time_limit=budget.left("cheapest"), semantics=sem)
    if f.best.cover is not None:
        res = certified_check(world, f.best.cover, expect=True, semantics=sem)[0]
        f.plan, f.plan_words = res.plan, res.reason
    f.design = _design(world, catalogue, budget, sem)
    _timings(f, budget)
    return page.almost_sure_page(world, f)


def _design(world: World, catalogue, budget: Budget, semantics: str):
    """The catalogue's answer, with the subset lattice the page draws (None: no catalogue)."""
    if not catalogue:
        return None
    from ..report.sections import lattice_parts
    from ..search.design import design

    return design(world, catalogue, time_limit=budget.left("parts"), semantics=semantics,
                  lattice=lattice_parts(catalogue))  # fmt: skip


def _timings(f: Findings, budget: Budget) -> None:
    f.budget, f.budget_words = budget.report(), budget.words()


def side_by_side(world: World, deadline: Deadline) -> dict[str, Any]:
    """Strong beside almost-sure on partitions, each on the oracle engine: does the finest
    sensor suffice, the fewest readings (proved or not), and what every sufficient
    partition tells apart. Strong implies almost-sure, so the almost-sure essentials are
    among the strong ones; ``only_worst_case`` lists the rest: the distinctions only the
    worst case needs (a robot that may retry can do without them)."""
    from ..report.sure import SEMANTICS_BOTH
    from ..search.distinguish import partition_distinctions
    from ..search.finest import finest
    from ..search.optimizer import optimize
    from ..sensing.words import labels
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


def _both_page(world, budget, limit, pictures, catalogue, plan, cons, custom):
    """``report --semantics both``: the side-by-side table first, then the page of the
    semantics under which something suffices (strong first)."""
    from ..report.sure import with_side_by_side

    both = side_by_side(world, budget.deadline.share(0.3))
    main = "almost-sure" if both["strong"]["finest"] is False else "strong"
    page, data = build_report(
        world, limit=limit, pictures=pictures, time_limit=budget.deadline.left(),
        constraints=cons, custom=custom, plan=plan, catalogue=catalogue, semantics=main,
    )  # fmt: skip
    data["both"] = both
    data["semantics"] = main
    return with_side_by_side(page, both), data
