"""One world's work: a :class:`Task` in, a result and its files out.

Invariants:

- A task carries everything the work reads — the world file's bytes, the
  settings and each custom constraint file's text — so it runs the same on
  any machine, with no shared filesystem.
- :func:`run_world` is a function of the task alone; every runner (local
  processes, a Dask cluster) calls it the same way, so their
  result files are the same, bar the wall-clock fields in :data:`TIMING`.
- The work never writes files: pictures and report pages come back as text
  and the client writes them, results last, each atomically.
- Runners call it in a child process (:mod:`.child`) that is killed past
  :func:`hard_limit`, so a hang, a crash or a solver that ignores its time
  limit costs one world, never the batch or the Dask worker.
"""

from __future__ import annotations

import base64
import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..sensing.covers import LISTED_Y

#: seconds past the limit (x2, x3 with --compare) before a world is killed
GRACE = 30.0
#: the wall-clock fields of a result: the only ones that differ between two runs
TIMING = ("seconds", "stats.seconds", "stats.encode_seconds", "baseline.seconds")

Result = dict[str, Any]
Files = dict[str, str]


def task_key(data: bytes, settings: dict[str, Any], custom: tuple[tuple[str, str], ...]) -> str:
    """sha256 of the world's bytes, the settings and the constraint files' text.

    A result whose ``key`` matches is up to date, whichever runner wrote it.
    """
    h = hashlib.sha256()
    h.update(data)
    h.update(json.dumps(settings, sort_keys=True).encode())
    for _, text in custom:
        h.update(text.encode())
    return h.hexdigest()


@dataclass(frozen=True)
class Task:
    """Everything one world's run needs; picklable and JSON-able."""

    world: str  #: the world's path as the client found it; names it in messages
    data: bytes
    settings: dict[str, Any]
    custom: tuple[tuple[str, str], ...] = ()  #: (path, text) of each --constraint file
    key: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not self.key:
            object.__setattr__(self, "key", task_key(self.data, self.settings, self.custom))

    def to_json(self) -> dict[str, Any]:
        return {
            "world": self.world,
            "data": base64.b64encode(self.data).decode(),
            "settings": self.settings,
            "custom": [list(c) for c in self.custom],
            "key": self.key,  # the client hashed the bytes already: the child need not
        }

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> Task:
        return cls(
            world=doc["world"],
            data=base64.b64decode(doc["data"]),
            settings=doc["settings"],
            custom=tuple((p, t) for p, t in doc["custom"]),
            key=doc.get("key", ""),
        )


def hard_limit(settings: dict[str, Any]) -> float | None:
    """When a world's process is killed: twice its limit (three times with the
    baseline, which gets its own limit) plus :data:`GRACE`."""
    limit = settings.get("time_limit")
    if limit is None:
        return None
    return limit * (3 if settings.get("compare") else 2) + GRACE


def strip_timing(res: Result) -> Result:
    """The result without its wall-clock fields (for comparing two runs)."""
    out = json.loads(json.dumps(res))
    for path in TIMING:
        *head, last = path.split(".")
        node = out
        for k in head:
            node = node.get(k) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(last, None)
    return out


def failure(task: Task, status: str, error: str, seconds: float | None = None) -> Result:
    res: Result = {"world": task.world, "status": status, "complete": False, "error": error}
    if seconds is not None:
        res["seconds"] = round(seconds, 2)
    res["key"] = task.key
    return res


# -- the work ------------------------------------------------------------------------


def run_world(task: Task) -> tuple[Result, Files]:
    """Everything batch records about one world, and the files it draws."""
    from ..errors import InputError
    from ..search.engine import count_covers
    from ..sensing.covers import count_union
    from ..world.constraints import Constraints, load_custom_sources
    from ..world.model import world_from_bytes

    t0 = time.perf_counter()
    settings = task.settings
    base: Result = {"world": task.world, "settings": settings}
    files: Files = {}
    try:
        world = world_from_bytes(task.data, task.world)
        custom = load_custom_sources(task.custom)
    except InputError as err:
        return {**base, "status": "bad input", "error": str(err), "complete": False}, files
    cons = Constraints(**settings["constraints"])
    limit = settings.get("time_limit")
    if settings.get("run", "enumerate") != "enumerate":
        return _run_task(task, world, cons, base, t0), files
    quick = _nothing_suffices(world, limit)
    if quick:  # the finest sensor fails: no cover suffices, and that is the whole answer
        if settings.get("render"):  # the world, and no plan: there is none
            base["pictures"] = _pictures(world, Path(settings["name"]).stem, None, None, files)
        return {
            **base,
            "status": "ok",
            "instance": world.name,
            "states": len(world.vertices),
            "observations": list(world.observations),
            "upper_covers": 0,
            "covers": [],
            "count": 0,
            "count_method": "the finest sensor fails, so no cover suffices (SPEC section 10)",
            "answer": "no sensor suffices",
            "note": quick,
            "complete": True,
            "stats": {"engine": "finest-sensor check"},
            "seconds": round(time.perf_counter() - t0, 4),
        }, files
    from ..search.lazycovers import LazyEnumeration
    from ..tasks import upper_run

    # the engine enumerate would choose, chosen where enumerate chooses it
    run = upper_run(
        world, constraints=cons, custom=custom, backend=settings["backend"], time_limit=limit
    )
    if isinstance(run, LazyEnumeration):
        return _lazy_upper(world, settings, base, t0, files, run), files
    graph = run.graph
    if graph is None:  # the time limit ended while building it
        return {
            **base,
            "status": "time-out",
            "instance": world.name,
            "complete": False,
            "error": "time limit while building the belief graph",
        }, files
    items = list(run)
    small = len(world.observations) <= LISTED_Y
    # the explicit sets only where they are listed anyway; the local part otherwise
    uppers = [r.cover if small else r.local.local for r in items]
    count: int | None
    if not small:
        count, method = None, f"not counted: exact counting needs 2^|Y| work past |Y| = {LISTED_Y}"
    elif run.complete and cons.outputs is None and not custom:
        count = count_union(uppers, graph.full_y)
        method = "inclusion-exclusion over upper covers"
    elif run.complete:
        left = None if limit is None else max(0.0, limit - (time.perf_counter() - t0))
        res = count_covers(world, cons, backend=settings["backend"], time_limit=left, custom=custom)
        count, method = (res.count if res.complete else None), res.method
    else:
        count, method = None, "not counted: enumeration incomplete"
    out: Result = {
        **base,
        "status": "ok" if run.complete else "time-out",
        "instance": world.name,
        "states": len(world.vertices),
        "observations": list(world.observations),
        "beliefs": len(graph),
        "upper_covers": len(items),
        "covers": [r.sets for r in items] if small else None,
        "conflicts": [[list(graph.labels_of(k)) for k in r.conflicts] for r in items],
        "first_plan": items[0].plan.to_json() if items else None,
        "count": count,
        "count_method": method,
        "complete": run.complete,
        "stats": run.stats,
    }
    if settings.get("compare"):
        from ..search.baseline import explicit_search

        b = explicit_search(world, cons, time_limit=limit, graph=graph)
        out["baseline"] = {
            "finished": b.complete,
            "seconds": b.seconds,
            "tree_vertices": b.tree_vertices,
            "agree": (set(b.covers) == set(uppers))
            if b.complete and run.complete and small
            else None,
        }
    stem = Path(settings["name"]).stem
    if settings.get("render"):  # the world; the plan of the first upper cover if any
        out["pictures"] = _pictures(world, stem, uppers[0] if items else None, graph, files)
    if settings.get("report"):
        out["report"] = _report(world, stem, limit, t0, files, constraints=cons, custom=custom)
    out["seconds"] = round(time.perf_counter() - t0, 4)
    return out, files


def _pictures(world, stem: str, cover, graph, files: Files) -> dict:
    """The world's picture, and the plan of ``cover`` (on ``graph``) when there is one,
    into ``files`` beside the result; what each says about itself."""
    from ..report.render import picture, picture_message
    from ..tasks.pictures import drawn

    pic = {}
    for what in ("world", "plan") if cover is not None else ("world",):
        target = Path(f"{stem}.{what}.svg")
        got, data, why = picture(
            world, what, "svg", cover=cover, **drawn(world, what, cover=cover, graph=graph)
        )
        written = target.with_suffix(f".{got}")
        files[written.name] = data.decode()
        pic[what] = picture_message(target, written, why)
    return pic


def _report(world, stem: str, limit, t0: float, files: Files, **kw) -> str:
    """The world's report page into ``files``, in what is left of the limit (at least 1 s)."""
    from ..tasks.page import build_report

    left = None if limit is None else max(1.0, limit - (time.perf_counter() - t0))
    files[f"{stem}.html"], _ = build_report(world, time_limit=left, **kw)
    return f"{stem}.html"


def _lazy_upper(world, settings: dict, base: Result, t0: float, files: Files, run=None) -> Result:
    """The upper covers where no all-sensors graph fits (:mod:`jpsd.search.lazycovers`),
    recorded as the all-sensors run records them; counted once the list is complete."""
    from ..errors import TimeLimit
    from ..runtime.run import Deadline
    from ..search.lazycovers import LazyEnumeration
    from ..sensing.covers import count_union
    from ..sensing.words import labels

    limit = settings.get("time_limit")
    if run is None:
        run = LazyEnumeration(world, backend=settings["backend"], time_limit=limit)
    items = list(run)
    ys = world.observations
    small = len(ys) <= LISTED_Y
    count, method = None, "not counted: enumeration incomplete"
    if not small:
        method = f"not counted: exact counting needs 2^|Y| work past |Y| = {LISTED_Y}"
    elif run.complete:
        left = None if limit is None else max(0.0, limit - (time.perf_counter() - t0))
        try:  # within the world's limit: the union's terms can be many
            count = count_union([r.cover for r in items], (1 << len(ys)) - 1,
                                deadline=Deadline.within(left).at)  # fmt: skip
            method = "inclusion-exclusion over upper covers (oracle engine)"
        except TimeLimit:
            method = "not counted: the time limit ended during inclusion-exclusion"
    out: Result = {
        **base,
        "status": "ok" if run.complete else "time-out",
        "instance": world.name,
        "states": len(world.vertices),
        "observations": list(ys),
        "upper_covers": len(items),
        "covers": [r.sets for r in items] if small else None,
        "conflicts": [[labels(k, ys) for k in r.conflicts] for r in items],
        "first_plan": items[0].plan.to_json() if items and items[0].plan else None,
        "count": count,
        "count_method": method,
        "complete": run.complete,
        "stats": run.stats,
        "note": "oracle engine: the all-sensors belief graph is too large",
    }  # fmt: skip
    if not run.complete and run.unfinished is not None:
        out["unfinished"] = run.unfinished  # a sufficient sensor whose growth was stopped
    if settings.get("compare"):
        out["baseline"] = {"finished": False, "agree": None,
                           "note": "the explicit search needs the all-sensors graph"}  # fmt: skip
    stem = Path(settings["name"]).stem
    if settings.get("render"):
        from ..sensing.certify import certified_check

        cover = items[0].maximal() if items else None
        graph = certified_check(world, cover)[1] if cover else None  # the plan's beliefs
        out["pictures"] = _pictures(world, stem, cover, graph, files)
    if settings.get("report"):
        out["report"] = _report(world, stem, limit, t0, files)
    out["seconds"] = round(time.perf_counter() - t0, 4)
    return out


def _nothing_suffices(world, limit: float | None) -> str:
    """Why no sensor can suffice ("" if one may): the finest sensor's lazy check, first."""
    from ..sensing.checker import nothing_suffices
    from ..tasks import finest

    return nothing_suffices(finest(world, limit), folded=False)  # one table cell


def _run_task(task: Task, world, cons, base: Result, t0: float) -> Result:
    """``--run optimize|coarsest|distinctions``: the command's own task (:mod:`jpsd.tasks`)."""
    from ..errors import InputError
    from ..tasks import run_task
    from ..world.model import semantics_for

    settings = task.settings
    try:
        got = run_task(
            settings["run"],
            world,
            partition=cons.partition,
            overlap=cons.overlap,
            backend=settings["backend"],
            time_limit=settings.get("time_limit"),
            semantics=semantics_for(world, settings.get("semantics")),
        )
    except (InputError, ValueError) as err:  # e.g. the oracle engine and stipulations
        return {**base, "status": "bad input", "error": str(err), "complete": False}
    out: Result = {
        **base,
        "status": "ok" if got.complete else "time-out",
        "instance": world.name,
        "states": len(world.vertices),
        "observations": list(world.observations),
        "run": settings["run"],
        "answer": got.answer,
        "result": got.doc,
        "complete": got.complete,
        "stats": got.stats,
    }
    if settings["run"] == "coarsest":
        out["coarsest_partitions"] = len(got.doc.get("covers", []))
    out["seconds"] = round(time.perf_counter() - t0, 4)
    return out


def run_guarded(task: Task) -> tuple[Result, Files]:
    """:func:`run_world`, with any exception recorded as the world's crash."""
    try:
        res, files = run_world(task)
    except Exception as err:  # recorded per world; the batch goes on
        res, files = failure(task, "crash", f"{type(err).__name__}: {err}"), {}
        res["settings"] = task.settings
    res["key"] = task.key
    return res, files
