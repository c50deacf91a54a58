"""The enumeration loop: every upper cover (or every solution), with plans.

Loop (upper mode): ask the backend for a sufficient cover that lies below no
upper cover found so far; grow it to a maximal one without a solver (adding
one candidate set at a time, each tried once with the polynomial checker —
sufficiency is closed under sub-covers, so a set that fails once fails for
good); report it; block it with one clause over cover variables only
(``OR_{G ∉ U} cover(G)``); repeat until the backend says UNSAT.

Every cover the backend proposes is re-checked by :mod:`jpsd.checker`; a
disagreement is an encoding bug and raises.

Under ``outputs=k`` (not closed under sub-covers) every solution has k sets,
so none contains another: "upper" then means every solution, and no growth
happens. Custom constraints are clauses the checker cannot see, and they
need not be closed under sub-covers, so with them a cover grows by asking the
backend for a strict superset that satisfies everything, until there is none.

Examples
--------
>>> from jpsd.examples import door
>>> run = Enumeration(door())
>>> [c.sets for c in run]
[[['a'], ['b']]]
>>> run.complete, run.stats["solver_calls"]
(True, 2)
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from .backends import Status, make_backend
from .beliefs import GOAL, OPEN, BeliefGraph, bits
from .checker import Plan, check
from .covers import (
    adjacency_of,
    count_union,
    is_contiguous,
    max_overlap,
    normalize,
    sensor_map,
    to_labels,
    union,
    width,
)
from .encoding import MAX_EXPLICIT_Y, Constraints, Encoding, LocalEncoding
from .errors import TimeLimit
from .local import LocalCover, LocalSets, order
from .world import World

CustomConstraint = Callable[[Encoding], None]


class CoverResult:
    """One reported cover: its witness plan, fabrication properties and conflicts.

    From the general engine it holds the explicit cover; from the local engine
    (SPEC section 9) a :class:`~jpsd.local.LocalCover`, and the explicit sets
    are expanded only when asked for (``cover``, ``sets``) and only while
    |Y| <= :data:`EXPLICIT_Y`.
    """

    def __init__(
        self,
        graph: BeliefGraph,
        *,
        cover: tuple[int, ...] | None = None,
        local: LocalCover | None = None,
        plan: Plan | Callable[[], Plan],
        seconds: float,
    ) -> None:
        self.graph = graph
        self.local = local
        self._cover = cover
        self._plan = plan
        self.seconds = seconds
        self._props: dict[str, Any] | None = None

    @property
    def observations(self) -> tuple[str, ...]:
        return self.graph.world.observations

    @property
    def plan(self) -> Plan:
        """The witness plan, built on first use (most runs never print one)."""
        if callable(self._plan):
            self._plan = self._plan()
        return self._plan

    @property
    def cover(self) -> tuple[int, ...]:
        """The explicit cover (every set); refused past |Y| = EXPLICIT_Y on the local engine."""
        if self._cover is None:
            assert self.local is not None
            if self.local.n > EXPLICIT_Y:
                raise ValueError(
                    f"|Y| = {self.local.n}: the explicit sets are not listed past "
                    f"|Y| = {EXPLICIT_Y}; use .conflicts or .local"
                )
            self._cover = self.local.expand()
        return self._cover

    @property
    def sets(self) -> list[list[str]]:
        return to_labels(self.cover, self.observations)

    @property
    def conflicts(self) -> tuple[int, ...]:
        """Minimal sets of observations outside the cover (what it must tell apart)."""
        if self.local is not None:
            return self.local.conflicts
        return minimal_nonmembers(self.cover)

    def maximal(self, limit: int = 1000) -> tuple[int, ...] | None:
        """Maximal sets of the cover, or None when there are more than ``limit``."""
        if self.local is not None:
            return self.local.maximal(limit)
        found = maximal_members(self.cover)
        return found if len(found) <= limit else None

    @property
    def properties(self) -> dict[str, Any]:
        if self._props is None:
            w = self.graph.world
            if self.local is not None:
                self._props = self.local.properties(w.neighbors, w.observations)
            else:
                self._props = properties(self.cover, w)
        return self._props

    def _repr_html_(self) -> str:
        """A notebook shows a cover by what it must tell apart, and its sizes."""
        import html

        from .report import conflict_words, human_count

        ks = self.conflicts
        words = conflict_words(ks, self.observations, most=12) if ks else "no distinction needed"
        p = self.properties
        return (
            f"<p><b>must</b> {html.escape(words)}; every other merge is fine "
            f"({html.escape(human_count(p.get('outputs')))} readings, "
            f"max overlap {p.get('max_overlap')})</p>"
        )

    def to_json(
        self,
        observations: Sequence[str] | None = None,
        plans: bool = True,
        sets: bool | None = None,
    ) -> dict[str, Any]:
        """The JSON cover of SPEC section 8, with ``conflicts`` and ``maximal``.

        ``sets`` (and the sensor map) default to |Y| <= 16, as in every contract
        before the local engine, and to covers held as at most 64 explicit sets
        (the oracle engine's partitions) at any |Y|.
        """
        ys = list(observations or self.observations)
        if sets is None:  # a cover held as a few explicit sets (a partition) is always listed
            few = self.local is None and self._cover is not None
            sets = len(ys) <= 16 or (few and len(self._cover) <= Plan.MAX_LISTED_READINGS)
        d: dict[str, Any] = {}
        if sets:
            d["sets"] = self.sets
        if plans:
            d["plan"] = self.plan.to_json()
        d["conflicts"] = to_labels(self.conflicts, ys)
        mx = self.maximal()
        if mx is not None:
            d["maximal"] = to_labels(mx, ys)
        if sets:
            d["sensor_map"] = sensor_map(self.cover, ys)
        d["properties"] = self.properties
        return d


#: above this |Y| a local cover is never expanded to explicit sets
EXPLICIT_Y = 20


def minimal_nonmembers(cover: Sequence[int]) -> tuple[int, ...]:
    """Minimal G ⊆ Y not in the explicit ``cover`` (O(|cover| · |Y|²)).

    >>> minimal_nonmembers([0b01, 0b10])
    (3,)
    """
    inside = set(cover)
    full = union(inside)
    out = {1 << i for i in bits(full) if (1 << i) not in inside}
    for s in inside:
        for i in bits(full & ~s):
            g = s | 1 << i
            if g not in inside and all(g ^ (1 << j) in inside for j in bits(g)):
                out.add(g)
    return order(out)


def maximal_members(cover: Sequence[int]) -> tuple[int, ...]:
    """Members of ``cover`` contained in no other member."""
    cs = normalize(cover)
    inside = set(cs)
    full = union(cs)
    if all(m ^ (1 << i) in inside for m in cs for i in bits(m) if m ^ (1 << i)):
        # down-closed: G is maximal iff no G + y is a member
        return tuple(m for m in cs if not any(m | 1 << i in inside for i in bits(full & ~m)))
    return tuple(m for m in cs if not any(m != o and m & o == m for o in cs))


def properties(cover: Sequence[int], world: World) -> dict[str, Any]:
    c = normalize(cover)
    overlap = max_overlap(c)
    props: dict[str, Any] = {
        "outputs": len(c),
        "partition": overlap == 0,
        "max_overlap": overlap,
        "width": width(c),
    }
    if world.neighbors:
        props["contiguous"] = is_contiguous(c, adjacency_of(world.observations, world.neighbors))
    return props


class _Grower:
    """Adds candidate sets to a sufficient cover while it stays a solution.

    Keeps, per open observation belief, the successors the current cover
    already forces, so trying one more set costs one attractor pass over the
    graph instead of rebuilding every requirement.
    """

    def __init__(self, graph: BeliefGraph, enc: Encoding) -> None:
        self.g = graph
        self.enc = enc
        self.obs = [b for b in graph.beliefs if b.is_obs and b.status == OPEN]
        # beliefs grouped by Y(B): a set's projection is computed once per mask
        self.by_mask: dict[int, list] = {}
        for b in self.obs:
            self.by_mask.setdefault(b.ymask, []).append(b)
        self.act_preds: list[list[int]] = [[] for _ in graph.beliefs]
        for b in graph.beliefs:
            if not b.is_obs and b.status == OPEN:
                for t in {t for _, t in b.actions}:
                    self.act_preds[t].append(b.id)
        self.goals = [b.id for b in graph.beliefs if b.status == GOAL]
        self.order = sorted(enc.candidates, key=lambda x: (x.bit_count(), x))  # small sets first
        self.monotone = not graph.world.stipulations
        self.pair_bound = enc.constraints.pairwise_overlap
        # With no constraints (and no stipulations) every proper subset of a tried set
        # is already in the cover (smaller sets go first; a failed subset means the set
        # is skipped), so only masks M ⊇ m can see a new projection of m: index them.
        self.last_rank: list[int] | None = None
        self.only_supersets = self.monotone and enc.constraints == Constraints()
        nbits = graph.full_y.bit_length()
        self.masks_with_bit = [
            frozenset(mk for mk in self.by_mask if mk >> i & 1) for i in range(nbits)
        ]

    def _wins(self, req_len: list[int], obs_preds: list[list[int]]) -> list[int] | None:
        """A winning certificate for the initial belief, or None if it loses.

        The certificate ranks beliefs in the order they were won (−1: not
        needed): every ranked belief's requirements are met by lower ranks, so
        it stays valid when requirements are added only to unranked beliefs or
        are met by lower-ranked ones — the grower's fast path.
        """
        n = len(self.g)
        missing = req_len.copy()  # kept by the grower: a C-level copy, not a rebuild
        rank = [-1] * n
        stack = list(self.goals)
        clock = 0
        for t in stack:
            rank[t] = clock
        init = self.g.initial
        act_preds = self.act_preds
        while stack:
            t = stack.pop()
            if t == init:
                return rank
            for p in obs_preds[t]:
                if rank[p] < 0:
                    missing[p] -= 1
                    if missing[p] == 0:
                        clock += 1
                        rank[p] = clock
                        stack.append(p)
            for p in act_preds[t]:
                if rank[p] < 0:
                    clock += 1
                    rank[p] = clock
                    stack.append(p)
        return rank if rank[init] >= 0 else None

    def _compatible(self, cover: list[int], m: int) -> bool:
        k = self.pair_bound
        return k is None or all((m & h).bit_count() <= k for h in cover)

    def grow(self, start: Sequence[int]) -> tuple[int, ...]:
        cover = list(start)
        inside = set(cover)
        n = len(self.g)
        # req[b]: successors b's readings force; obs_preds[t]: beliefs that require t;
        # seen[M]: projections on mask M the cover already produces
        req: list[set[int]] = [set() for _ in range(n)]
        req_len = [0] * n
        obs_preds: list[list[int]] = [[] for _ in range(n)]
        seen: dict[int, set[int]] = {mask: set() for mask in self.by_mask}

        def add(m: int, every_mask: bool = False) -> tuple[list, list]:
            """Record set m; return the (belief, successor) and (mask, projection) it adds."""
            pairs, marked = [], []
            if self.only_supersets and not every_mask:
                masks = None
                for i in bits(m):
                    masks = (
                        self.masks_with_bit[i] if masks is None else masks & self.masks_with_bit[i]
                    )
                    if not masks:
                        break
                todo = [(mk, self.by_mask[mk]) for mk in masks or ()]
            else:
                todo = list(self.by_mask.items())
            for mask, beliefs in todo:
                s = m & mask
                if not s or s in seen[mask]:
                    continue  # the same projection forces the same successors
                seen[mask].add(s)
                marked.append((mask, s))
                for b in beliefs:
                    t = b.readings[s]
                    if t not in req[b.id]:
                        req[b.id].add(t)
                        req_len[b.id] += 1
                        obs_preds[t].append(b.id)
                        pairs.append((b.id, t))
            return pairs, marked

        for m in cover:
            add(m, every_mask=True)  # the model's sets: their subsets need not be inside
        rank = self._wins(req_len, obs_preds)
        if rank is None:
            raise RuntimeError(f"encoding bug: insufficient cover {normalize(cover)} from backend")
        failed: set[int] = set()
        for m in self.order:
            if m in inside or not self._compatible(cover, m):
                continue
            # a superset of a set that already failed fails too (no stipulations)
            if self.monotone and any(m & ~(1 << i) in failed for i in bits(m)):
                failed.add(m)
                continue
            extra, marked = add(m)
            # fast path: the current certificate still proves the initial belief wins
            ok = all(rank[b] < 0 or 0 <= rank[t] < rank[b] for b, t in extra)
            if not ok:
                new_rank = self._wins(req_len, obs_preds)
                ok = new_rank is not None
                if ok:
                    rank = new_rank
                else:
                    for b, t in extra:
                        req[b].discard(t)
                        req_len[b] -= 1
                        obs_preds[t].remove(b)
                    for mask, proj in marked:
                        seen[mask].discard(proj)
            if ok:
                cover.append(m)
                inside.add(m)
            else:
                failed.add(m)
        self.last_rank = rank  # the certificate of the grown cover (re-checked by the caller)
        return normalize(cover)


class MapSolver:
    """Owns the cover variables: seeds from the backend, growth and blocking (as MARCO).

    ``seed`` asks the backend for a solution outside every blocked region;
    ``grow`` makes it maximal (solver-free with the :class:`_Grower`, or with
    the backend when custom clauses are invisible to the checker); ``block``
    excludes everything at or below a reported cover. Each returns a
    :class:`~jpsd.backends.Status`; UNKNOWN (time limit) always stops the run.
    """

    def __init__(self, enc: Encoding, backend, *, grow: str, left: Callable[[], float | None]):
        self.enc = enc
        self.be = backend
        self.how = grow  # "checker", "solver" or "none"
        self.left = left
        self.grower = _Grower(enc.graph, enc) if grow == "checker" else None
        self.local = getattr(enc, "local_sets", None)

    def seed(self) -> tuple[Status, tuple[int, ...]]:
        st, true = self.be.solve(time_limit=self.left())
        return st, (self.enc.cover_of_model(true) if st is Status.SAT else ())

    def grow(self, cover: tuple[int, ...]) -> tuple[Status, tuple[int, ...]]:
        if self.how == "checker":
            assert self.grower is not None
            grown = self.grower.grow(cover)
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
            st, true = self.be.solve([act] + [enc.mask_var[m] for m in cover], self.left())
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


class Enumeration:
    """Iterate the upper covers (``mode="upper"``) or every solution (``"all"``).

    ``engine="auto"`` takes the local engine of SPEC section 9 whenever it
    applies (upper covers, no stipulations, no fabrication or custom
    constraint) and the general one otherwise. The belief graph and the
    encoding are built in the constructor, under ``time_limit`` too: if it
    runs out there, iteration yields nothing and ``complete`` is False.

    After iteration: ``complete`` (False when a limit, time limit or interrupt
    stopped it), ``stop_reason`` and ``stats``.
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
        self.deadline = None if time_limit is None else time.monotonic() + time_limit
        self.complete = False
        self.stop_reason = ""
        self.covers: list[tuple[int, ...]] = []  # explicit covers (general) or local parts
        self.enc: Encoding | None = None
        self.backend = None
        self.engine = self._choose(engine)
        self.stats: dict[str, Any] = {"engine": self.engine}
        self._used = False
        self.progress = progress
        tick = None
        if progress is not None:
            progress.phase("belief graph")
            tick = progress.tick
        try:
            self.graph = graph or BeliefGraph(world, deadline=self.deadline, tick=tick)
            if progress is not None:
                progress.phase("encoding")
            self.stats["beliefs"] = len(self.graph)
            if self.engine == "local":
                self.enc = LocalEncoding(self.graph, deadline=self.deadline)
                self.stats["local_sets"] = len(self.enc.local_sets)
            else:
                self.enc = Encoding(
                    self.graph,
                    self.constraints,
                    deadline=self.deadline,
                    needs_explicit=self._explicit_reason(),
                )
            for fn in self.custom:
                fn(self.enc)
        except TimeLimit as err:
            self.stop_reason = "time limit"
            self.stats["stopped_in"] = err.phase
            if not hasattr(self, "graph"):
                self.graph = None  # type: ignore[assignment]
            return
        self.stats.update(self.enc.size())
        self.stats["encode_seconds"] = round(time.perf_counter() - self.t0, 4)
        # built here, not on first iteration, so a bad --solver fails before any output
        try:
            self.backend = make_backend(backend, self.enc, solver)
        except ValueError as err:
            from .errors import InputError

            raise InputError("", "--solver" if solver else "--backend", str(err)) from None
        self.stats["backend"] = self.backend.name

    def _repr_html_(self) -> str:
        """A notebook shows a run as a table of the covers found so far."""
        import html

        from .report import conflict_words

        ys = self.world.observations
        cells = []
        for i, c in enumerate(self.covers, start=1):
            if self.engine == "local":
                what = conflict_words(LocalCover.of(self.enc.local_sets, c).conflicts, ys, most=8)
            else:
                what = f"{len(c)} sets"
            cells.append(f"<tr><td>{i}</td><td>{html.escape(what)}</td></tr>")
        rows = "".join(cells)
        state = "complete" if self.complete else (self.stop_reason or "not run yet")
        return (
            f"<p>{html.escape(self.world.name)}: {len(self.covers)} upper covers ({state})</p>"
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
            from .errors import InputError

            raise InputError(
                self.world.source,
                "--engine",
                "the local engine needs upper covers of a world without stipulations, "
                "with no fabrication or custom constraint",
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

    def _left(self) -> float | None:
        if self.time_limit is None:
            return None
        return self.time_limit - (time.perf_counter() - self.t0)

    def __iter__(self) -> Iterator[CoverResult]:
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
        maps = MapSolver(enc, self.backend, grow=how, left=self._left)
        ls = getattr(enc, "local_sets", None)
        old = _install_sigint()
        try:
            while True:
                if self.limit is not None and len(self.covers) >= self.limit:
                    self.stop_reason = "limit"
                    break
                if self.progress is not None:
                    self.progress.phase("solving")
                st, cover = maps.seed()
                if st is Status.UNSAT:
                    self.complete = True
                    break
                if st is Status.SAT:
                    st, cover = maps.grow(cover)
                if st is not Status.SAT:
                    self.stop_reason = "time limit"
                    break
                # verify: the checker re-decides every reported cover (a grown cover
                # contains the model's, so its sufficiency implies the model's)
                rank = maps.grower.last_rank if maps.grower is not None else None
                item = self._verify(cover, ls, rank)
                self.covers.append(cover)
                if self.progress is not None:
                    self.progress.found(len(self.covers))
                more = maps.block(cover, item.local.conflicts if item.local else None)
                yield item
                if not more:  # nothing else can exist
                    self.complete = True
                    break
        except KeyboardInterrupt:
            self.stop_reason = "interrupted"
            self.complete = False
        finally:
            signal.signal(signal.SIGINT, old) if old is not None else None
            self.stats["solver_calls"] = self.backend.calls
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            self.backend.close()

    def _verify(
        self, cover: tuple[int, ...], ls: LocalSets | None, rank: list[int] | None
    ) -> CoverResult:
        """Re-decide a reported cover without a solver, and keep its plan.

        With the grower's ranks the re-check walks the plan they certify
        (:func:`~jpsd.checker.certified_plan`), not the whole graph; without
        them the attractor runs once. Either way an insufficient cover raises.
        """
        from .checker import certified_plan

        graph = self.graph
        local = None if ls is None else LocalCover.of(ls, cover)
        small = cover if local is None else None
        if local is not None and local.n <= EXPLICIT_Y:
            small = local.expand(Plan.MAX_LISTED_READINGS)  # reading numbers match these sets
        judged = small if small is not None else cover
        plan = certified_plan(graph, judged, rank) if rank is not None else None
        if plan is None:
            res = check(graph, judged)
            if not res.sufficient:
                raise RuntimeError(f"encoding bug: insufficient cover {cover} from backend")
            plan = res.plan
        if small is None:
            plan.list_readings = False
        seconds = round(time.perf_counter() - self.t0, 4)
        return CoverResult(graph, cover=small, local=local, plan=plan, seconds=seconds)


def _install_sigint():
    """Make Ctrl-C raise KeyboardInterrupt if it was disabled; keep a caller's own handler."""
    try:
        if signal.getsignal(signal.SIGINT) in (signal.SIG_DFL, signal.SIG_IGN, None):
            return signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread
        pass
    return None


_FLAGS = ("partition", "contiguous", "overlap", "width", "outputs")


def _constraints(constraints: Constraints | None, kw: dict[str, Any]) -> Constraints:
    flags = {k: kw.pop(k) for k in _FLAGS if k in kw}
    if constraints is not None and flags:
        raise TypeError("give a Constraints object or constraint keywords, not both")
    return constraints or Constraints(**flags)


def enumerate_covers(world: World, constraints: Constraints | None = None, **kw) -> Enumeration:
    """``jpsd.enumerate``: iterate the upper covers (or every solution) with plans.

    Constraints come as a :class:`~jpsd.encoding.Constraints` or as keywords
    (``partition=True``, ``overlap=1``, ...); the rest goes to
    :class:`Enumeration` (``mode``, ``backend``, ``limit``, ``time_limit``,
    ``custom``).

    Examples
    --------
    >>> from jpsd.examples import door
    >>> run = enumerate_covers(door(), partition=True)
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
    >>> from jpsd.examples import door
    >>> r = count_covers(door())
    >>> r.count, r.method
    (1, 'inclusion-exclusion over upper covers')
    """
    c = _constraints(constraints, kw)
    t0 = time.perf_counter()
    n_obs = len(world.observations)
    if n_obs > MAX_EXPLICIT_Y:
        from .errors import InputError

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
    run = Enumeration(world, base, mode="upper", **kw)
    uppers = [r.cover for r in run]
    if run.stop_reason == "interrupted":
        raise KeyboardInterrupt
    graph = run.graph
    if c.partition:
        # a partition has no smaller covering sub-family, and distinct partitions
        # are distinct solutions: one solution per upper cover (of size k if asked)
        n = sum(1 for u in uppers if k is None or len(u) == k)
        method = "one solution per upper cover (partitions)"
    else:
        if run.progress is not None:
            run.progress.phase("counting (inclusion-exclusion)")
        try:
            n = count_union(uppers, graph.full_y, k, deadline=run.deadline)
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


def satisfies(cover: Sequence[int], c: Constraints, world: World) -> bool:
    """Does ``cover`` meet the fabrication constraints ``c``? (solver-free)"""
    cv = normalize(cover)
    if c.partition and max_overlap(cv) != 0:
        return False
    if c.overlap is not None and max_overlap(cv) > c.overlap:
        return False
    if c.width is not None and any(m.bit_count() != c.width for m in cv):
        return False
    if c.outputs is not None and len(cv) != c.outputs:
        return False
    if c.contiguous and not is_contiguous(cv, adjacency_of(world.observations, world.neighbors)):
        return False
    return True


def is_upper_cover(graph: BeliefGraph, cover: Sequence[int], c: Constraints | None = None) -> bool:
    """Solver-free check (SPEC section 5): a solution no single extra set keeps a solution.

    Exact for constraints closed under sub-covers; under ``outputs`` every
    solution is upper, so only the solution test applies.
    """
    from .checker import suffices

    c = c or Constraints()
    world = graph.world
    cv = normalize(cover)
    if not (satisfies(cv, c, world) and suffices(graph, cv)):
        return False
    if c.outputs is not None:
        return True
    inside = set(cv)
    for m in range(1, graph.full_y + 1):
        if m not in inside:
            bigger = cv + (m,)
            if satisfies(bigger, c, world) and suffices(graph, bigger):
                return False
    return True
