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
    width,
)
from .encoding import Constraints, Encoding
from .world import World

CustomConstraint = Callable[[Encoding], None]


@dataclass
class CoverResult:
    """One reported cover with its witness plan and fabrication properties."""

    cover: tuple[int, ...]
    sets: list[list[str]]
    plan: Plan
    properties: dict[str, Any]
    seconds: float

    def to_json(self, observations: Sequence[str], plans: bool = True) -> dict[str, Any]:
        d: dict[str, Any] = {"sets": self.sets}
        if plans:
            d["plan"] = self.plan.to_json()
        d["sensor_map"] = sensor_map(self.cover, observations)
        d["properties"] = self.properties
        return d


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
        self.only_supersets = self.monotone and enc.constraints == Constraints()
        nbits = graph.full_y.bit_length()
        self.masks_with_bit = [
            frozenset(mk for mk in self.by_mask if mk >> i & 1) for i in range(nbits)
        ]

    def _wins(self, req: list[set[int]], obs_preds: list[list[int]]) -> list[int] | None:
        """A winning certificate for the initial belief, or None if it loses.

        The certificate ranks beliefs in the order they were won (−1: not
        needed): every ranked belief's requirements are met by lower ranks, so
        it stays valid when requirements are added only to unranked beliefs or
        are met by lower-ranked ones — the grower's fast path.
        """
        n = len(self.g)
        missing = [len(r) for r in req]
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
                        obs_preds[t].append(b.id)
                        pairs.append((b.id, t))
            return pairs, marked

        for m in cover:
            add(m, every_mask=True)  # the model's sets: their subsets need not be inside
        rank = self._wins(req, obs_preds)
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
                new_rank = self._wins(req, obs_preds)
                ok = new_rank is not None
                if ok:
                    rank = new_rank
                else:
                    for b, t in extra:
                        req[b].discard(t)
                        obs_preds[t].remove(b)
                    for mask, proj in marked:
                        seen[mask].discard(proj)
            if ok:
                cover.append(m)
                inside.add(m)
            else:
                failed.add(m)
        return normalize(cover)


class Enumeration:
    """Iterate the upper covers (``mode="upper"``) or every solution (``"all"``).

    After iteration: ``complete`` (False when a limit, time limit or interrupt
    stopped it) and ``stats``.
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
    ) -> None:
        if mode not in ("upper", "all"):
            raise ValueError(f"mode must be 'upper' or 'all', not {mode!r}")
        self.world = world
        self.constraints = constraints or Constraints()
        self.mode = mode
        self.backend_name = backend
        self.solver = solver
        self.limit = limit
        self.time_limit = time_limit
        self.custom = list(custom)
        self.t0 = time.perf_counter()
        self.graph = graph or BeliefGraph(world)
        self.enc = Encoding(self.graph, self.constraints)
        for fn in self.custom:
            fn(self.enc)
        self.complete = False
        self.stop_reason = ""
        # covers only: plans of thousands-of-sets covers are big, so results keep
        # theirs only while the caller holds them
        self.covers: list[tuple[int, ...]] = []
        self.stats: dict[str, Any] = {"beliefs": len(self.graph), **self.enc.size()}
        self.stats["encode_seconds"] = round(time.perf_counter() - self.t0, 4)
        # built here, not on first iteration, so a bad --solver fails before any output
        self.backend = make_backend(backend, self.enc, solver)
        self.stats["backend"] = self.backend.name

    def _left(self) -> float | None:
        if self.time_limit is None:
            return None
        return self.time_limit - (time.perf_counter() - self.t0)

    def __iter__(self) -> Iterator[CoverResult]:
        enc = self.enc
        be = self.backend
        grower = _Grower(self.graph, enc)
        grow = self.mode == "upper" and self.constraints.closed_under_subcovers()
        confirm = grow and bool(self.custom)
        interrupted = False
        old = _install_sigint()
        try:
            while True:
                if self.limit is not None and len(self.covers) >= self.limit:
                    self.stop_reason = "limit"
                    break
                st, true = be.solve(time_limit=self._left())
                if st is Status.UNKNOWN:
                    self.stop_reason = "time limit"
                    break
                if st is Status.UNSAT:
                    self.complete = True
                    break
                cover = enc.cover_of_model(true)
                if grow:
                    # custom clauses are invisible to the grower: grow with the solver
                    cover = self._grow_by_solver(be, cover) if confirm else grower.grow(cover)
                # the checker re-decides every reported cover (a grown cover contains
                # the model's, so its sufficiency implies the model's)
                res = check(self.graph, cover)
                if not res.sufficient:
                    raise RuntimeError(f"encoding bug: insufficient cover {cover} from backend")
                if grow:
                    cs = set(cover)
                    block = [v for m, v in enc.mask_var.items() if m not in cs]
                else:
                    cs = set(cover)
                    block = [v if m not in cs else -v for m, v in enc.mask_var.items()]
                item = CoverResult(
                    cover=cover,
                    sets=to_labels(cover, self.world.observations),
                    plan=res.plan,
                    properties=properties(cover, self.world),
                    seconds=round(time.perf_counter() - self.t0, 4),
                )
                self.covers.append(cover)
                if not block:  # every candidate is in it: nothing else can exist
                    self.complete = True
                    yield item
                    break
                be.add_clause(block)
                yield item
        except KeyboardInterrupt:
            interrupted = True
            self.stop_reason = "interrupted"
        finally:
            signal.signal(signal.SIGINT, old) if old is not None else None
            self.stats["solver_calls"] = be.calls
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            be.close()
        if interrupted:
            self.complete = False

    def _grow_by_solver(self, be, cover: tuple[int, ...]) -> tuple[int, ...]:
        """Ask the backend for a strict superset solution until none exists."""
        enc = self.enc
        while True:
            inside = set(cover)
            act = enc.var(("grow", cover))
            be.add_clause([-act] + [v for m, v in enc.mask_var.items() if m not in inside])
            st, true = be.solve([act] + [enc.mask_var[m] for m in cover], self._left())
            be.add_clause([-act])
            if st is not Status.SAT:
                return cover
            cover = enc.cover_of_model(true)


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
    if custom:
        run = Enumeration(world, c, mode="all", custom=custom, **kw)
        n = sum(1 for _ in run)
        return CountResult(n, "enumeration of every solution", run.complete, None, run.stats)
    k = c.outputs
    base = Constraints(c.partition, c.contiguous, c.overlap, c.width, None)
    run = Enumeration(world, base, mode="upper", **kw)
    uppers = [r.cover for r in run]
    graph = run.graph
    if c.partition:
        # a partition has no smaller covering sub-family, and distinct partitions
        # are distinct solutions: one solution per upper cover (of size k if asked)
        n = sum(1 for u in uppers if k is None or len(u) == k)
        method = "one solution per upper cover (partitions)"
    else:
        n = count_union(uppers, graph.full_y, k)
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
