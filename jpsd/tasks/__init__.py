"""What a command computes, apart from how it is shown: one call per task for every front end.

The command line, ``jpsd batch`` and the report ask the same question the same way
here, so they cannot drift apart: the engine is chosen in one place
(:func:`jpsd.search.finest.choose_engine`), the finest sensor is checked first in one
place, and the JSON is the command's own ``--format json`` document. The report page's
searches are in :mod:`jpsd.tasks.page`, a picture's in :mod:`jpsd.tasks.pictures`:
:mod:`jpsd.report` only draws what they found.

Invariants
----------
- A task takes a validated :class:`~jpsd.world.model.World` and plain options and
  returns an :class:`Outcome`; it never prints and never exits.
- ``Outcome.doc`` is exactly what ``jpsd <task> --format json`` prints for
  the same options (``tests/test_tasks.py`` holds the two side by side).
- ``Outcome.complete`` is False whenever a limit cut the answer short; the
  ``answer`` words then say so.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass, field
from typing import Any

from ..runtime.run import EmptyRun, Stop
from ..search.finest import finest
from ..sensing.checker import nothing_suffices
from ..sensing.words import plural
from ..world.model import World

#: the tasks ``jpsd batch --run`` takes (``enumerate`` is the batch's own, with counting)
RUNS = ("enumerate", "optimize", "coarsest", "distinctions")


@dataclass(frozen=True, kw_only=True)
class Outcome:
    """One task's answer: the command's JSON, whether it is complete, and one line of words."""

    doc: dict[str, Any]
    complete: bool
    answer: str
    stats: dict[str, Any] = field(default_factory=dict)


class NoSensor(EmptyRun):
    """The finest sensor fails (no stipulations): no sensor suffices, and that is complete.

    Stands in for a run (``complete``, ``stop_reason``, ``stats``, iterable) so
    every front end says it the same way.
    """

    def __init__(self, finest) -> None:
        super().__init__(Stop.COMPLETE, "finest-sensor check", {"beliefs": finest.beliefs})
        self.finest = finest


def coarsest_run(
    world: World,
    *,
    engine: str = "auto",
    backend: str = "sat",
    limit: int | None = None,
    time_limit: float | None = None,
    progress=None,
    finest=None,
    semantics: str = "strong",
    refuse_wide=None,
):
    """The coarsest partitions on the engine ``engine`` names, or the one that fits.

    ``refuse_wide(world, finest)``: the caller's guard before the all-sensors graph.
    """
    from ..search.coarsest import CoarsestPartitions
    from ..search.finest import choose_engine

    chosen = (
        "oracle" if semantics != "strong" else choose_engine(world, engine, finest, task="coarsest")
    )
    if chosen != "oracle" and refuse_wide is not None:
        refuse_wide(world, finest)
    return CoarsestPartitions(
        world,
        engine=chosen,
        backend=backend,
        limit=limit,
        time_limit=time_limit,
        progress=progress,
        finest=finest if chosen == "oracle" else None,
        semantics=semantics,
    )


def upper_run(
    world: World,
    *,
    constraints=None,
    custom=(),
    mode: str = "upper",
    engine: str = "auto",
    backend: str = "sat",
    solver: str | None = None,
    limit: int | None = None,
    time_limit: float | None = None,
    progress=None,
    finest=None,
    refuse_wide=None,
):
    """The run that lists upper covers (``mode="all"``: every solution), on the engine
    :func:`~jpsd.search.finest.upper_engine` chooses, once: :class:`NoSensor` where even
    the finest sensor fails, the oracle engine's lazy covers past the all-sensors graph,
    else the all-sensors :class:`~jpsd.search.engine.Enumeration`.

    ``finest``: the finest sensor's check, made already (None with stipulations);
    ``refuse_wide(world, finest)``: the caller's guard before the all-sensors graph.
    """
    from ..encode.encoding import Constraints
    from ..search.finest import upper_engine

    cons = constraints or Constraints()
    if finest is not None and not finest.sufficient:
        return NoSensor(finest)  # nothing can suffice: said in well under a second
    chosen = upper_engine(
        world, engine=engine, finest=finest, constraints=cons, custom=custom, mode=mode
    )
    if chosen == "oracle":
        from ..search.lazycovers import LazyEnumeration

        return LazyEnumeration(
            world, backend=backend, limit=limit, time_limit=time_limit, progress=progress
        )
    from ..search.engine import Enumeration

    if refuse_wide is not None:
        refuse_wide(world, finest)
    return Enumeration(
        world, cons, mode=mode, backend=backend, solver=solver, limit=limit,
        time_limit=time_limit, custom=list(custom), engine=engine, progress=progress,
    )  # fmt: skip


# -- the tasks ------------------------------------------------------------------------


def optimize_task(
    world: World,
    *,
    partition: bool = False,
    overlap: int | None = None,
    time_limit: float | None = None,
    engine: str = "auto",
    semantics: str = "strong",
    **_: Any,
) -> Outcome:
    """``jpsd optimize``: the fewest readings, with its proof (the map solver is its own)."""
    from ..search.optimizer import optimize

    r = optimize(
        world,
        partition=partition,
        overlap=overlap,
        time_limit=time_limit,
        engine=engine,
        semantics=semantics,
    )
    if r.cover is None:
        answer = "no sufficient sensor found" if not r.optimal else "no sensor suffices"
    else:
        state = "optimal" if r.optimal else f"not proved optimal; lower bound {r.lower_bound}"
        answer = f"{plural(r.cost, 'reading')} ({state})"
    return Outcome(doc=r.to_json(), complete=r.optimal, answer=answer, stats=r.stats)


def coarsest_task(
    world: World,
    *,
    backend: str = "sat",
    time_limit: float | None = None,
    engine: str = "auto",
    semantics: str = "strong",
    **_: Any,
) -> Outcome:
    """``jpsd enumerate --partition --coarsest``: every coarsest sufficient partition."""
    from ..report.reporters import JsonReporter

    t0 = time.monotonic()
    fin = finest(world, time_limit, semantics)
    if fin is not None and not fin.sufficient:
        run: Any = NoSensor(fin)
    else:
        left = None if time_limit is None else max(0.01, time_limit - (time.monotonic() - t0))
        run = coarsest_run(
            world,
            engine=engine,
            backend=backend,
            time_limit=left,
            finest=fin,
            semantics=semantics,
        )
    buf = io.StringIO()
    rep = JsonReporter(buf.write, sets=None)
    constraints: dict[str, Any] = {"partition": True, "coarsest": True}
    if semantics != "strong":
        constraints["semantics"] = semantics
    rep.head(world, run, "upper", constraints)
    n = 0
    for item in run:
        n += 1
        rep.cover(n, item)
    rep.tail(run, n, "upper", nothing_suffices(fin) if isinstance(run, NoSensor) else "")
    doc = json.loads(buf.getvalue())
    what = f"{n} coarsest {'partition' if n == 1 else 'partitions'}"
    if isinstance(run, NoSensor):
        what = "no sensor suffices"
    elif not run.complete:
        what += f" (stopped: {run.stop_reason})"
    return Outcome(doc=doc, complete=run.complete, answer=what, stats=run.stats)


def distinctions_task(
    world: World,
    *,
    backend: str = "sat",
    time_limit: float | None = None,
    engine: str = "auto",
    semantics: str = "strong",
    **_: Any,
) -> Outcome:
    """``jpsd distinctions``: what every sufficient sensor must tell apart, in words."""
    from ..search.distinguish import distinctions

    d = distinctions(
        world, backend=backend, time_limit=time_limit, engine=engine, semantics=semantics
    )
    if d.hopeless:
        answer = "no sensor suffices"
    elif d.one_reading:
        answer = "no distinction needed"
    else:
        k = len(d.essential)
        answer = f"{k} essential {'distinction' if k == 1 else 'distinctions'}"
        if not d.complete:
            answer += " (incomplete)"
    return Outcome(doc=d.to_json(world), complete=d.complete, answer=answer, stats=d.stats)


_TASKS = {"optimize": optimize_task, "coarsest": coarsest_task, "distinctions": distinctions_task}


def run_task(name: str, world: World, **options: Any) -> Outcome:
    """One front door: the task ``name`` (one of :data:`RUNS` but ``enumerate``) on ``world``."""
    try:
        task = _TASKS[name]
    except KeyError:
        raise ValueError(f"a task is one of {', '.join(_TASKS)}, not {name!r}") from None
    return task(world, **options)
