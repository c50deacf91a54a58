"""The enumeration loop: every upper cover (or every solution), with plans.

Loop (upper mode): ask the backend for a sufficient cover that lies below no
upper cover found so far; grow it to a maximal one without a solver (adding
one candidate set at a time, each tried once with the polynomial checker —
sufficiency is closed under sub-covers, so a set that fails once fails for
good); report it; block it with one clause over cover variables only
(``OR_{G ∉ U} cover(G)``); repeat until the backend says UNSAT.

Every cover the backend proposes is re-checked by :mod:`jpsd.sensing.checker`; a
disagreement is an encoding bug and raises.

Under ``outputs=k`` (not closed under sub-covers) every solution has k sets,
so none contains another: "upper" then means every solution, and no growth
happens. Custom constraints are clauses the checker cannot see, and they
need not be closed under sub-covers, so with them a cover grows by asking the
backend for a strict superset that satisfies everything, until there is none.

Examples
--------
>>> from jpsd.world.examples import door
>>> run = Enumeration(door())
>>> [c.sets for c in run]
[[['a'], ['b']]]
>>> run.complete, run.stats["solver_calls"]
(True, 2)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from ..backends import Status, make_backend
from ..encode.encoding import MAX_EXPLICIT_Y, Constraints, Encoding, LocalEncoding
from ..errors import TimeLimit
from ..runtime.run import Deadline, RunState, Stop
from ..sensing.beliefs import BeliefGraph
from ..sensing.checker import check
from ..sensing.covers import EXPANDED_Y, MAX_LISTED_READINGS, count_union
from ..sensing.families import ConflictFamily
from ..sensing.local import LocalSets, order
from ..sensing.results import CoverResult
from ..world.model import World
from .grow import Grower

CustomConstraint = Callable[[Encoding], None]


class Found(NamedTuple):
    """A cover the loop found, not re-checked yet (:attr:`Enumeration.deferred`): the
    grower's certificate (ranks per belief; None: the checker ranks it) and when it came.
    Small and picklable: it crosses to a worker process whole."""

    cover: tuple[int, ...]
    rank: list[int] | None
    seconds: float


class MapSolver:
    """Owns the cover variables: seeds from the backend, growth and blocking (as MARCO).

    ``seed`` asks the backend for a solution outside every blocked region;
    ``grow`` makes it maximal (solver-free with the :class:`~jpsd.search.grow.Grower`, or with
    the backend when custom clauses are invisible to the checker); ``block``
    excludes everything at or below a reported cover. Each returns a
    :class:`~jpsd.backends.Status`; UNKNOWN (time limit) always stops the run.
    """

    def __init__(self, enc: Encoding, backend, *, grow: str, deadline: Deadline):
        self.enc = enc
        self.be = backend
        self.how = grow  # "checker", "solver" or "none"
        self.deadline = deadline
        self.grower = Grower(enc.graph, enc) if grow == "checker" else None
        self.local = getattr(enc, "local_sets", None)

    def seed(self) -> tuple[Status, tuple[int, ...]]:
        st, true = self.be.solve(time_limit=self.deadline.left())
        return st, (self.enc.cover_of_model(true) if st is Status.SAT else ())

    def grow(self, cover: tuple[int, ...]) -> tuple[Status, tuple[int, ...]]:
        if self.how == "checker":
            assert self.grower is not None
            grown = self.grower.grow(cover, self.deadline.at)
            return Status.SAT, (order(grown) if self.local is not None else grown)
        if self.how == "solver":
            return self._grow_by_solver(cover)
        return Status.SAT, cover

    def _grow_by_solver(self, cover: tuple[int, ...]) -> tuple[Status, tuple[int, ...]]:
        """Ask the backend for a strict superset solution until none exists."""
        enc = self.enc
        while True:
            inside = set(cover)
            act = enc.var(("grow", cover))
            self.be.add_clause([-act] + [v for m, v in enc.mask_var.items() if m not in inside])
            st, true = self.be.solve([act] + [enc.mask_var[m] for m in cover], self.deadline.left())
            self.be.add_clause([-act])
            if st is Status.UNSAT:
                return Status.SAT, cover
            if st is not Status.SAT:
                return st, cover  # unknown: the cover may not be maximal
            cover = enc.cover_of_model(true)

    def block(self, cover: tuple[int, ...], conflicts: Sequence[int] | None = None) -> bool:
        """Exclude ``cover`` (and, when grown, all below it); False if nothing is left."""
        enc = self.enc
        if self.how == "none":
            cs = set(cover)
            clause = [v if m not in cs else -v for m, v in enc.mask_var.items()]
        elif conflicts is not None:
            # down-closed: a family not below the cover holds one of its conflicts
            clause = [enc.mask_var[k] for k in conflicts]
        else:
            cs = set(cover)
            clause = [v for m, v in enc.mask_var.items() if m not in cs]
        if not clause:
            return False
        self.be.add_clause(clause)
        return True


ENGINES = ("auto", "local", "general")


class Enumeration(RunState):
    """Iterate the upper covers (``mode="upper"``) or every solution (``"all"``).

    ``engine="auto"`` takes the local engine of SPEC section 9 whenever it
    applies (upper covers, no stipulations, no fabrication or custom
    constraint) and the general one otherwise. The belief graph and the
    encoding are built in the constructor, under ``time_limit`` too: if it
    runs out there, iteration yields nothing and ``complete`` is False.

    ``grow``: how a seed is made maximal. ``"auto"`` is the solver-free
    incremental attractor (:class:`~jpsd.search.grow.Grower`), or the solver itself
    under custom clauses the checker cannot see; ``"solver"`` always asks the
    solver for a strict superset (one activation literal per step). The
    choice is by measurement (docs/history.md, ``scripts/bench_loop.py``).

    After iteration: ``stop`` (a :class:`~jpsd.runtime.run.Stop`; ``complete`` and
    ``stop_reason`` follow from it) and ``stats``.
    """

    def __init__(
        self,
        world: World,
        constraints: Constraints | None = None,
        *,
        mode: str = "upper",
        backend: str = "sat",
        solver: str | None = None,
        limit: int | None = None,
        time_limit: float | None = None,
        custom: Sequence[CustomConstraint] = (),
        graph: BeliefGraph | None = None,
        engine: str = "auto",
        progress=None,
        grow: str = "auto",
    ) -> None:
        if mode not in ("upper", "all"):
            raise ValueError(f"mode must be 'upper' or 'all', not {mode!r}")
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, not {engine!r}")
        self.world = world
        self.constraints = constraints or Constraints()
        self.mode = mode
        self.backend_name = backend
        self.solver = solver
        self.limit = limit
        self.time_limit = time_limit
        self.custom = list(custom)
        self.t0 = time.perf_counter()
        self.deadline = Deadline.within(time_limit)
        self.covers: list[tuple[int, ...]] = []  # explicit covers (general) or local parts
        self.enc: Encoding | None = None
        self.backend = None
        self.engine = self._choose(engine)
        self.stats: dict[str, Any] = {"engine": self.engine}
        self._used = False
        #: set by a front end that re-checks and reports each cover elsewhere (a second
        #: core: jpsd.runtime.offload): from then on the loop yields a :class:`Found`, not
        #: checked yet, and :meth:`finish` makes its report
        self.deferred = False
        self.progress = progress
        if grow not in ("auto", "checker", "solver"):
            raise ValueError(f"grow must be auto, checker or solver, not {grow!r}")
        self.grow = grow
        tick = None
        if progress is not None:
            progress.phase("belief graph")
            tick = progress.tick
        try:
            self.graph = graph or BeliefGraph(world, deadline=self.deadline.at, tick=tick)
            if progress is not None:
                progress.phase("encoding")
            self.stats["beliefs"] = len(self.graph)
            if self.engine == "local":
                self.enc = LocalEncoding(self.graph, deadline=self.deadline.at)
                self.stats["local_sets"] = len(self.enc.local_sets)
            else:
                self.enc = Encoding(
                    self.graph,
                    self.constraints,
                    deadline=self.deadline.at,
                    needs_explicit=self._explicit_reason(),
                )
            for fn in self.custom:
                fn(self.enc)
        except TimeLimit as err:
            self.stop = Stop(err.reason)
            self.stats["stopped_in"] = err.phase
            if not hasattr(self, "graph"):
                self.graph = None  # type: ignore[assignment]
            return
        self.stats.update(self.enc.size())
        self.stats["encode_seconds"] = round(time.perf_counter() - self.t0, 4)
        if self.deadline.passed():  # loading a solver with millions of clauses, and
            self.stop = Stop.TIME  # the grower's tables, take seconds of their own
            self.stats["stopped_in"] = "encoding"
            return
        # built here, not on first iteration, so a bad --solver fails before any output
        try:
            self.backend = make_backend(backend, self.enc, solver)
        except TimeLimit as err:  # the CNF of a large encoding
            self.stop = Stop(err.reason)
            self.stats["stopped_in"] = err.phase
            return
        except ValueError as err:
            from ..errors import InputError

            raise InputError("", "--solver" if solver else "--backend", str(err)) from None
        self.stats["backend"] = self.backend.name

    def _repr_html_(self) -> str:
        """A notebook shows a run as a table of the covers found so far."""
        import html

        from ..sensing.words import conflict_words, plural

        ys = self.world.observations
        cells = []
        for i, c in enumerate(self.covers, start=1):
            if self.engine == "local":
                what = conflict_words(
                    ConflictFamily.of(self.enc.local_sets, c).conflicts, ys, most=8
                )
            else:
                what = f"{len(c)} sets"
            cells.append(f"<tr><td>{i}</td><td>{html.escape(what)}</td></tr>")
        rows = "".join(cells)
        state = "not run yet" if self.stop is Stop.RUNNING else str(self.stop)
        return (
            f"<p>{html.escape(self.world.name)}: {plural(len(self.covers), 'upper cover')} "
            f"({state})</p>"
            f"<table><tr><th>#</th><th>must</th></tr>{rows}</table>"
        )

    def _choose(self, engine: str) -> str:
        fits = (
            self.mode == "upper"
            and not self.world.stipulations
            and self.constraints == Constraints()
            and not self.custom
        )
        if engine == "local" and not fits:
            from ..errors import InputError
            from ..world.model import require_plain

            require_plain(self.world, "the local engine")
            raise InputError(
                self.world.source,
                "--engine",
                "the local engine needs upper covers, with no fabrication or custom constraint",
            )
        if engine == "auto":
            return "local" if fits else "general"
        return engine

    def _explicit_reason(self) -> str:
        why = []
        if self.world.stipulations:
            why.append("a world with stipulations")
        if self.mode == "all":
            why.append("--all")
        why += [f"--{k}" for k in self.constraints.as_dict()]
        if self.custom:
            why.append("--constraint")
        return ", ".join(why)

    def __iter__(self) -> Iterator[CoverResult]:
        """The loop of :mod:`jpsd.search.marco`, with :class:`UpperCovers` as its setting."""
        from .marco import LatticeLoop

        if self._used:
            raise RuntimeError("an Enumeration runs once; build a new one to run again")
        self._used = True
        if self.backend is None:  # the time limit ran out while building
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            self.stats["solver_calls"] = 0
            return
        enc = self.enc
        assert enc is not None
        grows = self.mode == "upper" and self.constraints.closed_under_subcovers()
        how = ("solver" if self.custom else "checker") if grows else "none"
        if grows and self.grow == "solver":
            how = "solver"  # measured against the checker in scripts/bench_loop.py
        if grows:
            # seeds with more sets need less growth: |Y| = 32 scale world 54 -> 68 covers/s
            self.backend.prefer(enc.user_vars)
        if self.deadline.passed():  # before the grower's tables (a pass over the graph)
            self.stop, self.stats["stopped_in"] = Stop.TIME, "encoding"
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            self.stats["solver_calls"] = 0
            return
        setting = UpperCovers(self, MapSolver(enc, self.backend, grow=how, deadline=self.deadline))
        loop = LatticeLoop(
            setting, limit=self.limit, deadline=self.deadline, progress=self.progress
        )
        it = iter(loop)
        try:
            for found in it:
                self.covers.append(found.point)
                yield found.verdict
        finally:
            it.close()  # the loop's own bookkeeping: stats, the solver closed
            self.stop = loop.stop
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)

    def finish(self, found: Found) -> CoverResult:
        """The report of a cover the loop yielded unchecked (:attr:`deferred`): the
        solver-free re-check :meth:`_verify` makes, wherever it runs (a forked worker of
        :mod:`jpsd.runtime.offload` shares this run)."""
        ls = getattr(self.enc, "local_sets", None)
        return self._verify(found.cover, ls, found.rank, found.seconds)

    def _verify(
        self,
        cover: tuple[int, ...],
        ls: LocalSets | None,
        rank: list[int] | None,
        seconds: float | None = None,
    ) -> CoverResult:
        """Re-decide a reported cover without a solver, and keep its plan.

        With the grower's ranks the re-check walks the plan they certify
        (:func:`~jpsd.sensing.checker.certified_plan`), not the whole graph; without
        them the attractor runs once. Either way an insufficient cover raises.
        """
        from ..sensing.checker import certified_plan

        graph = self.graph
        local = None if ls is None else ConflictFamily.of(ls, cover)
        small = cover if local is None else None
        if local is not None and local.n <= EXPANDED_Y:
            # counted first (the report reads the count too): a cover of more members is
            # not listed only to be thrown away (a ninth of a 1,721-cover list's time)
            size = local.size_and_width()[0]
            if size is None or size <= MAX_LISTED_READINGS:
                small = local.expand(MAX_LISTED_READINGS)  # reading numbers match these sets
        judged = small if small is not None else cover
        plan = certified_plan(graph, judged, rank) if rank is not None else None
        if plan is None:
            res = check(graph, judged)
            if not res.sufficient:
                raise RuntimeError(f"encoding bug: insufficient cover {cover} from backend")
            plan = res.plan
        if small is None:
            plan.list_readings = False
        if seconds is None:
            seconds = round(time.perf_counter() - self.t0, 4)
        return CoverResult(graph, cover=small, local=local, plan=plan, seconds=seconds)


class UpperCovers:
    """Upper covers (or every solution) as a setting of the loop in :mod:`jpsd.search.marco`.

    The map solver is the encoding of every sensor's beliefs, so each seed
    suffices by construction (``check`` asks nothing); growth is the
    :class:`MapSolver`'s (solver-free, or by the solver under custom
    clauses), then the solver-free re-check of the grown cover
    (:meth:`Enumeration._verify`), whose report the loop yields. Blocking is
    by the cover's conflicts where it has them.
    """

    def __init__(self, run: Enumeration, maps: MapSolver) -> None:
        self.run = run
        self.maps = maps
        self.ls = getattr(maps.enc, "local_sets", None)
        self.stats = run.stats
        self.deadline = run.deadline
        self._conflicts: tuple[int, ...] | None = None  # the last cover's, for its block

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        return self.maps.seed()

    def check(self, point: tuple[int, ...]):
        from .marco import Sufficient

        return Sufficient()

    def grow(self, point: tuple[int, ...], verdict) -> tuple[tuple[int, ...], CoverResult]:
        st, cover = self.maps.grow(point)
        if st is not Status.SAT:
            raise TimeLimit("growth")
        # a grown cover contains the model's, so its sufficiency implies the model's
        rank = self.maps.grower.last_rank if self.maps.grower is not None else None
        if self.run.deferred:  # checked and reported elsewhere (Enumeration.finish)
            local = None if self.ls is None else ConflictFamily.of(self.ls, cover)
            self._conflicts = None if local is None else local.conflicts
            seconds = round(time.perf_counter() - self.run.t0, 4)
            return cover, Found(cover, rank, seconds)
        found = self.run._verify(cover, self.ls, rank)
        self._conflicts = found.local.conflicts if found.local else None
        return cover, found

    def shrink(self, point: tuple[int, ...], verdict) -> object:
        raise RuntimeError("encoding bug: the encoding proposed an insufficient cover")

    def block_down(self, point: tuple[int, ...]) -> bool:
        return self.maps.block(point, self._conflicts)

    def block_up(self, core: object) -> bool:
        return True

    def block_point(self, point: tuple[int, ...]) -> bool:
        raise RuntimeError("every seed of the encoding suffices: none is undecided")

    def close(self) -> None:
        self.stats["solver_calls"] = self.maps.be.calls
        self.maps.be.close()


_FLAGS = ("partition", "contiguous", "overlap", "width", "outputs")


def _constraints(constraints: Constraints | None, kw: dict[str, Any]) -> Constraints:
    flags = {k: kw.pop(k) for k in _FLAGS if k in kw}
    if constraints is not None and flags:
        raise TypeError("give a Constraints object or constraint keywords, not both")
    return constraints or Constraints(**flags)


def enumerate_covers(world: World, constraints: Constraints | None = None, **kw) -> Enumeration:
    """``jpsd.enumerate``: iterate the upper covers (or every solution) with plans.

    Constraints come as a :class:`~jpsd.encode.encoding.Constraints` or as keywords
    (``partition=True``, ``overlap=1``, ...); the rest goes to
    :class:`Enumeration` (``mode``, ``backend``, ``limit``, ``time_limit``,
    ``custom``).

    Examples
    --------
    >>> import jpsd  # jpsd.enumerate is this function
    >>> from jpsd.world.examples import door
    >>> run = jpsd.enumerate(door(), partition=True)
    >>> [(c.sets, c.properties["partition"]) for c in run], run.complete
    ([([['a'], ['b']], True)], True)
    """
    return Enumeration(world, _constraints(constraints, kw), **kw)


@dataclass
class CountResult:
    count: int
    method: str
    complete: bool
    upper_covers: int | None = None
    stats: dict[str, Any] = field(default_factory=dict)


def count_covers(
    world: World,
    constraints: Constraints | None = None,
    *,
    custom: Sequence[CustomConstraint] = (),
    **kw,
) -> CountResult:
    """Exact number of sufficient covers satisfying the constraints (SPEC section 5).

    Closed constraints: enumerate upper covers, then count covering sub-families
    of their union exactly (``covers.count_union``). ``outputs=k``: the same over
    the upper covers without the size bound, counting k-element sub-families.
    Custom constraints (not known to be closed): enumerate every solution.

    Examples
    --------
    >>> from jpsd.world.examples import door
    >>> r = count_covers(door())
    >>> r.count, r.method
    (1, 'inclusion-exclusion over upper covers')
    """
    c = _constraints(constraints, kw)
    t0 = time.perf_counter()
    finest = None  # with stipulations nothing is monotone: no finest-sensor check
    if not world.stipulations:
        from .finest import finest_first

        limit = kw.get("time_limit")
        finest = finest_first(world, time_limit=limit)
        if limit is not None:  # the counting run gets what the finest check left
            kw["time_limit"] = max(0.01, limit - (time.perf_counter() - t0))
        if finest is not None and not finest.sufficient:  # nothing suffices: said at once
            stats = {
                "engine": "finest-sensor check",
                "beliefs": finest.beliefs,
                "seconds": round(time.perf_counter() - t0, 4),
            }
            return CountResult(0, "no sensor suffices: the finest sensor fails", True, 0, stats)
    n_obs = len(world.observations)
    if n_obs > MAX_EXPLICIT_Y:
        from ..errors import InputError

        raise InputError(
            world.source,
            "observations",
            f"{n_obs} observations: exact counting sums over every subset of Y (2^{n_obs}), "
            f"past the bound of 2^{MAX_EXPLICIT_Y}; jpsd enumerate and jpsd distinctions "
            "work at this size",
        )
    if custom:
        run = Enumeration(world, c, mode="all", custom=custom, **kw)
        n = sum(1 for _ in run)
        if run.stop_reason == "interrupted":
            raise KeyboardInterrupt
        return CountResult(n, "enumeration of every solution", run.complete, None, run.stats)
    k = c.outputs
    base = Constraints(c.partition, c.contiguous, c.overlap, c.width, None)
    from .finest import upper_engine

    if upper_engine(world, finest=finest, constraints=base) == "oracle":
        return _count_lazily(world, k, t0, kw)
    run = Enumeration(world, base, mode="upper", **kw)
    uppers = [r.cover for r in run]
    if run.stop_reason == "interrupted":
        raise KeyboardInterrupt
    graph = run.graph
    if graph is None:  # the time limit ended while the belief graph was built
        stats = dict(run.stats, seconds=round(time.perf_counter() - t0, 4))
        return CountResult(0, "stopped before counting", False, 0, stats)
    if c.partition:
        # a partition has no smaller covering sub-family, and distinct partitions
        # are distinct solutions: one solution per upper cover (of size k if asked)
        n = sum(1 for u in uppers if k is None or len(u) == k)
        method = "one solution per upper cover (partitions)"
    else:
        if run.progress is not None:
            run.progress.phase("counting (inclusion-exclusion)")
        try:
            n = count_union(uppers, graph.full_y, k, deadline=run.deadline.at)
        except TimeLimit:
            stats = dict(run.stats, seconds=round(time.perf_counter() - t0, 4))
            stats["stopped_in"] = "inclusion-exclusion"
            # every upper cover is itself a sufficient cover: a lower bound
            return CountResult(
                len(uppers), "inclusion-exclusion over upper covers", False, len(uppers), stats
            )
        method = "inclusion-exclusion over upper covers"
        if k is not None:
            method += f" (sub-families of exactly {k} sets)"
    stats = dict(run.stats)
    stats["seconds"] = round(time.perf_counter() - t0, 4)
    return CountResult(n, method, run.complete, len(uppers), stats)


def _count_lazily(world: World, k: int | None, t0: float, kw) -> CountResult:
    """Inclusion–exclusion over the upper covers of the oracle engine (no all-sensors
    graph), once their list is complete; else only the lower bound they give."""
    from ..runtime.run import Deadline
    from .lazycovers import LazyEnumeration

    deadline = Deadline.within(kw.get("time_limit"))
    run = LazyEnumeration(
        world, backend=kw.get("backend") or "sat", time_limit=deadline.left(),
        progress=kw.get("progress"),
    )  # fmt: skip
    uppers = [r.cover for r in run]
    if run.stop_reason == "interrupted":
        raise KeyboardInterrupt
    stats = dict(run.stats)
    method = "inclusion-exclusion over upper covers (oracle engine)"
    if not run.complete:  # the union of a partial list counts too little: a bound only
        stats["seconds"] = round(time.perf_counter() - t0, 4)
        return CountResult(len(uppers), method, False, len(uppers), stats)
    full = (1 << len(world.observations)) - 1
    try:
        n = count_union(uppers, full, k, deadline=deadline.at)
    except TimeLimit:
        stats["stopped_in"] = "inclusion-exclusion"
        stats["seconds"] = round(time.perf_counter() - t0, 4)
        return CountResult(len(uppers), method, False, len(uppers), stats)
    if k is not None:
        method += f" (sub-families of exactly {k} sets)"
    stats["seconds"] = round(time.perf_counter() - t0, 4)
    return CountResult(n, method, True, len(uppers), stats)
