"""The exploration loop, shaped like MARCO's: seed → oracle → grow | shrink → block.

Three roles, handed in by a *setting*:

map solver
    Owns the variables of the lattice being explored and everything said
    about them: ``next_seed`` (a point outside every blocked region),
    ``block_down`` (nothing at or below a maximal point is asked again) and
    ``block_up`` (nothing at or above a fatal core is).
oracle
    Decides one point: sufficient or not (for partitions, the lazy
    per-sensor check of :mod:`jpsd.oracle`).
grow / shrink
    A sufficient seed is grown to a maximal point; an insufficient one is
    shrunk to a minimal core. Both may ask the oracle many times; neither
    touches the map solver, except to hand it the cores they meet on the way.

:class:`Exploration` is the one loop: it owns the time limit, the UNKNOWN
status, Ctrl-C, the statistics and the closing of the map solver, so every
setting stops the same way (``complete``, ``stop_reason``).

Settings here: :class:`PartitionSearch`, the coarsest sufficient partitions
of a world without stipulations (SPEC section 10), over pair-merge
variables ``("same", a, b)`` with transitivity.

Examples
--------
>>> from jpsd.examples import door
>>> run = Exploration(PartitionSearch(door()))
>>> [found.point for found in run], run.complete
([(1, 2)], True)
"""

from __future__ import annotations

import gc
import signal
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any, Protocol

from .backends import Status, make_backend
from .beliefs import Dynamics, bits
from .covers import normalize
from .errors import TimeLimit, Undecided
from .oracle import Oracle, Verdict, certified_check
from .world import World, require_plain


@dataclass
class Formula:
    """Clauses over named variables, in the shape every backend loads (see :mod:`backends`).

    The plain-data counterpart of :class:`~jpsd.encoding.Encoding` for map
    solvers: ``user_vars`` are the variables a model reports.
    """

    pool: Any
    clauses: list[list[int]] = field(default_factory=list)
    cards: list = field(default_factory=list)
    orders: list = field(default_factory=list)
    user_vars: list[int] = field(default_factory=list)

    def var(self, key: object) -> int:
        return self.pool.id(key)

    def add_clause(self, lits: Sequence[int]) -> None:
        self.clauses.append(list(lits))


@dataclass
class Found:
    """A maximal point the loop reports, with what the setting's growth says of it
    (the oracle's :class:`~jpsd.oracle.Verdict`, or a re-checked report)."""

    point: tuple[int, ...]
    verdict: Any
    seconds: float


class Sufficient:
    """The verdict on a seed whose map solver already guarantees sufficiency (an encoding
    of every sensor's beliefs); the setting re-checks what it reports after growth."""

    sufficient = True


class Setting(Protocol):
    """What :class:`Exploration` needs from a search."""

    stats: dict[str, Any]

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]: ...

    def check(self, point: tuple[int, ...]) -> Verdict: ...

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Verdict]: ...

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> object: ...

    def close(self) -> None: ...


class Exploration:
    """Iterate the maximal sufficient points of a setting (MARCO's loop).

    After iteration: ``complete`` (every maximal point was reported),
    ``stop_reason`` (``"limit"``, ``"time limit"``, ``"interrupted"``) and
    ``stats`` (the setting's, plus ``seconds`` and ``solver_calls``).
    """

    def __init__(
        self,
        setting: Setting,
        *,
        limit: int | None = None,
        time_limit: float | None = None,
        progress=None,
    ) -> None:
        self.setting = setting
        self.limit = limit
        self.time_limit = time_limit
        self.progress = progress
        self.t0 = time.perf_counter()
        self.deadline = None if time_limit is None else time.monotonic() + time_limit
        setting.deadline = self.deadline  # type: ignore[attr-defined]
        if isinstance(getattr(setting, "oracle", None), Oracle):
            setting.oracle.deadline = self.deadline  # type: ignore[attr-defined]
        self.complete = False
        self.stop_reason = ""
        self.found: list[tuple[int, ...]] = []
        self.stats = setting.stats
        self._used = False

    def _left(self) -> float | None:
        return None if self.deadline is None else self.deadline - time.monotonic()

    def __iter__(self) -> Iterator[Found]:
        if self._used:
            raise RuntimeError("an Exploration runs once; build a new one to run again")
        self._used = True
        s = self.setting
        if self.progress is not None:
            self.progress.phase("searching")
        old = _install_sigint()
        # the oracle makes millions of short-lived lists: at the default thresholds the
        # cyclic collector's passes, not the search, took a quarter of the time
        thresholds = gc.get_threshold()
        gc.set_threshold(100_000, 50, 100)
        try:
            while True:
                if self.limit is not None and len(self.found) >= self.limit:
                    self.stop_reason = "limit"
                    break
                st, seed = s.next_seed(self._left())
                if st is Status.UNSAT:
                    self.complete = True
                    break
                if st is not Status.SAT:
                    self.stop_reason = "time limit"
                    break
                verdict = s.check(seed)
                if verdict.sufficient is None:  # undecided (the belief bound): skip it alone
                    more = s.block_point(seed)  # type: ignore[attr-defined]
                elif verdict.sufficient:
                    point, verdict = s.grow(seed, verdict)
                    self.found.append(point)
                    if self.progress is not None:
                        self.progress.found(len(self.found))
                    more = s.block_down(point)
                    yield Found(point, verdict, round(time.perf_counter() - self.t0, 4))
                else:
                    more = s.block_up(s.shrink(seed, verdict))
                if not more:  # the map is empty
                    self.complete = True
                    break
        except TimeLimit as err:
            self.stop_reason = err.reason
        except KeyboardInterrupt:
            from .interrupts import stop_reason

            self.stop_reason = stop_reason()  # Ctrl-C, or the memory bound on its path
        finally:
            if self.stats.get("undecided") and self.complete:
                # some checks passed --max-beliefs: what was found stands, all is not proved
                self.complete = False
                self.stop_reason = "belief bound"
            gc.set_threshold(*thresholds)
            if old is not None:
                signal.signal(signal.SIGINT, old)
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            s.close()


def _install_sigint():
    """Make Ctrl-C raise KeyboardInterrupt if it was disabled; keep a caller's own handler."""
    try:
        if signal.getsignal(signal.SIGINT) in (signal.SIG_DFL, signal.SIG_IGN, None):
            return signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread
        pass
    return None


# -- the partition lattice -----------------------------------------------------

Pair = tuple[int, int]


def blocks_of_pairs(n: int, pairs: Sequence[Pair]) -> tuple[int, ...]:
    """The partition of ``range(n)`` that the pair merges generate (as Y-bitmasks).

    >>> blocks_of_pairs(4, [(0, 1), (1, 2)])
    (7, 8)
    """
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in pairs:
        parent[find(a)] = find(b)
    out: dict[int, int] = {}
    for i in range(n):
        r = find(i)
        out[r] = out.get(r, 0) | 1 << i
    return normalize(out.values())


def subforest(forest: Sequence[Pair], sets: Sequence[int]) -> list[Pair]:
    """The pairs of ``forest`` on the paths that join each set's observations.

    Every set must lie inside one tree of ``forest`` (a trap of the partition
    the forest makes names readings of it, so its sets do). The result is a
    subset of ``forest`` whose closure keeps each set together.

    >>> subforest([(0, 1), (1, 2), (3, 4)], [0b101])
    [(0, 1), (1, 2)]
    """
    adj: dict[int, list[tuple[int, Pair]]] = {}
    for p in forest:
        a, b = p
        adj.setdefault(a, []).append((b, p))
        adj.setdefault(b, []).append((a, p))
    keep: set[Pair] = set()
    for s in sets:
        ys = list(bits(s))
        if len(ys) < 2:
            continue
        src = ys[0]
        via: dict[int, tuple[int, Pair] | None] = {src: None}  # a BFS tree from src
        todo = [src]
        while todo:
            u = todo.pop()
            for w, p in adj.get(u, ()):
                if w not in via:
                    via[w] = (u, p)
                    todo.append(w)
        for y in ys[1:]:
            if y not in via:
                raise ValueError(f"observation {y} is not joined to {src} by the forest")
            while via[y] is not None:
                u, p = via[y]  # type: ignore[misc]
                keep.add(p)
                y = u
    return [p for p in forest if p in keep]


def forest_of(sets: Sequence[int]) -> list[Pair]:
    """Pairs that join each set's observations into one block, with no redundant pair."""
    parent: dict[int, int] = {}

    def find(i: int) -> int:
        while parent.setdefault(i, i) != i:
            i = parent[i]
        return i

    out: list[Pair] = []
    for s in sets:
        ys = list(bits(s))
        for y in ys[1:]:
            a, b = find(ys[0]), find(y)
            if a != b:
                parent[a] = b
                out.append((min(ys[0], y), max(ys[0], y)))
    return sorted(out)


class PartitionSearch:
    """The coarsest sufficient partitions: MARCO over pair merges, the lazy check as oracle.

    The map solver has ``("same", a, b)`` for every pair of observations,
    with transitivity, so a model is a partition; its default phase (false)
    proposes the finest partition the blocks allow.

    grow
        Merge whole blocks while the sensor suffices. A merge of two blocks
        that no observation belief of the current plan sees together leaves
        the plan winning: done with no oracle call. Other merges are tried
        once each (a merge that fails fails under every coarsening), fewest
        plan beliefs disturbed first, with the beliefs already lost under
        the current partition assumed lost (they lose under coarsenings).
    shrink
        The oracle's trap names the merged readings it uses; the merges that
        keep them together already fail. Deletion then makes that core
        minimal, each trial with the beliefs won so far assumed won (they win
        under refinements). The map then blocks "all of these merges".
    cores
        Every core met is kept: a trial partition that holds one fails
        without an oracle call, and the map solver blocks it.
    """

    def __init__(
        self,
        world: World,
        *,
        backend: str = "sat",
        dynamics: Dynamics | None = None,
        semantics: str = "strong",
    ) -> None:
        from pysat.formula import IDPool

        self.world = world
        self.n = n = len(world.observations)
        self.oracle = Oracle(world, dynamics, semantics)
        self.deadline: float | None = None
        f = Formula(IDPool())
        self.same: dict[Pair, int] = {p: f.var(("same", *p)) for p in combinations(range(n), 2)}
        for a, b, c in combinations(range(n), 3):
            ab, ac, bc = self.same[(a, b)], self.same[(a, c)], self.same[(b, c)]
            f.add_clause([-ab, -bc, ac])
            f.add_clause([-ab, -ac, bc])
            f.add_clause([-ac, -bc, ab])
        f.user_vars = list(self.same.values())
        self.formula = f
        self.map = make_backend(backend, f)
        self.cores: list[tuple[Pair, ...]] = []
        self.minimal_cores: list[tuple[Pair, ...]] = []  # shrunk ones: each merge needed
        self.stats: dict[str, Any] = {
            "engine": "oracle (coarsest partitions)",
            "backend": self.map.name,
        }

    # -- map solver -------------------------------------------------------------
    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        st, true = self.map.solve(time_limit=left)
        if st is not Status.SAT:
            return st, ()
        pairs = [p for p, v in self.same.items() if v in true]
        return st, blocks_of_pairs(self.n, pairs)

    def block_down(self, point: tuple[int, ...]) -> bool:
        """Every later seed merges some pair that ``point`` tells apart."""
        block = self._block_ids(point)
        clause = [v for (a, b), v in self.same.items() if block[a] != block[b]]
        if not clause:
            return False
        self.map.add_clause(clause)
        return True

    def block_up(self, core: object) -> bool:
        """No later seed makes every merge of ``core``."""
        pairs: tuple[Pair, ...] = core  # type: ignore[assignment]
        if not pairs:
            return False  # the finest partition fails: nothing suffices
        self.map.add_clause([-self.same[p] for p in pairs])
        return True

    def block_point(self, point: tuple[int, ...]) -> bool:
        """No later seed is ``point`` itself (its check was undecided: nothing follows)."""
        block = self._block_ids(point)
        clause = [-v if block[a] == block[b] else v for (a, b), v in self.same.items()]
        if not clause:
            return False
        self.map.add_clause(clause)
        return True

    # -- oracle, grow, shrink -----------------------------------------------------
    def check(self, point: tuple[int, ...]) -> Verdict:
        self._tick()
        try:
            return self.oracle.decide(point)
        except Undecided:
            return self._undecided("seeds")

    def _undecided(self, where: str) -> Verdict:
        """A check past --max-beliefs: unknown, never "fails" (counted in ``stats``)."""
        und = self.stats.setdefault("undecided", {})
        und[where] = und.get(where, 0) + 1
        return Verdict(None)  # type: ignore[arg-type]

    def _tick(self) -> None:
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise TimeLimit("growth")

    def _block_ids(self, point: Sequence[int]) -> list[int]:
        block = [0] * self.n
        for i, m in enumerate(point):
            for y in bits(m):
                block[y] = i
        return block

    def _holds_core(self, point: Sequence[int]) -> bool:
        block = self._block_ids(point)
        return any(all(block[a] == block[b] for a, b in c) for c in self.cores)

    def _learn(self, verdict: Verdict) -> None:
        """Keep (and block) the core a failed trial's trap names, when it stands alone."""
        if verdict.trap is not None:
            core = tuple(forest_of(verdict.trap))
            if core and core not in self.cores:
                self.cores.append(core)
                self.block_up(core)

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Verdict]:
        blocks = list(point)
        lost = set(verdict.lose)
        # no plan certificate (almost-sure, or a plan through an assumed winner): no merge
        # is free, every one is checked
        plan = verdict.plan_masks
        failed: list[tuple[int, int]] = []  # block pairs whose merge fails (as masks)

        def known_bad(x: int, y: int) -> bool:
            return any(
                (i & x == i and j & y == j) or (i & y == i and j & x == j) for i, j in failed
            )

        while True:
            # merges the plan never notices: free
            touch = {
                b: -1 if plan is None else sum(1 << k for k, m in enumerate(plan) if m & b)
                for b in blocks
            }
            merged = True
            while merged:
                merged = False
                for x, y in combinations(blocks, 2):
                    if not touch[x] & touch[y] and not known_bad(x, y):
                        blocks.remove(x)
                        blocks.remove(y)
                        blocks.append(x | y)
                        touch[x | y] = touch[x] | touch[y]
                        merged = True
                        break
            trials = sorted(
                ((touch[x] & touch[y]).bit_count(), x, y)
                for x, y in combinations(blocks, 2)
                if not known_bad(x, y)
            )
            accepted = False
            for _, x, y in trials:
                self._tick()
                trial = [b for b in blocks if b != x and b != y] + [x | y]
                if self._holds_core(trial):
                    failed.append((x, y))
                    continue
                try:
                    v = self.oracle.decide(trial, assume_lose=lost)
                except Undecided:  # not merged, not learnt: this point's maximality is unproved
                    self._undecided("growth")
                    failed.append((x, y))
                    continue
                if v.sufficient:
                    blocks, verdict = trial, v
                    lost |= v.lose
                    plan = v.plan_masks
                    accepted = True
                    break
                failed.append((x, y))
                self._learn(v)
            if not accepted:
                return normalize(blocks), verdict

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[Pair, ...]:
        """A minimal set of pair merges whose closure fails (empty: the finest fails).

        Deletion, each merge tried once: a trial that still fails hands over its
        own trap, and the core becomes the merges *of the trial* that join the
        trap's readings (:func:`subforest`), so the core only shrinks and stays a
        subset of what was tried. That keeps every merge found needed needed:
        with fewer other merges the partition is finer, and finer still suffices.
        """
        if verdict.trap is None:  # check() assumes nothing, so this is a safeguard
            verdict = self.oracle.decide(point)
        won = set(verdict.win)  # won under a coarsening of every later trial
        core = forest_of(verdict.trap or ())
        needed: set[Pair] = set()
        while True:
            cand = next((p for p in core if p not in needed), None)
            if cand is None:
                break
            self._tick()
            rest = [p for p in core if p != cand]
            try:
                v = self.oracle.decide(blocks_of_pairs(self.n, rest), assume_win=won)
            except Undecided:  # kept: the core still fails, its minimality is unproved
                self._undecided("shrinking")
                needed.add(cand)
                continue
            if v.sufficient:
                needed.add(cand)  # core[i] is needed, given the rest
                continue
            won |= v.win
            core = subforest(rest, v.trap) if v.trap is not None else rest
        return self._keep_core(core)

    def _keep_core(self, core: Sequence[Pair]) -> tuple[Pair, ...]:
        out = tuple(core)
        if out and out not in self.cores:
            self.cores.append(out)
        if out and out not in self.minimal_cores:
            self.minimal_cores.append(out)
        return out

    def never_merge(self, limit: int = 50) -> list[list[int]]:
        """The minimal fatal cores found, smallest first, each as the blocks its merges
        make: a sensor that puts each of those blocks in one reading fails, and undoing any
        one merge of a core no longer does (on its own)."""
        if not self.minimal_cores:  # none shrunk yet: shrink the smallest learned ones
            self.deadline = time.monotonic() + 1.0  # a second at most, after the search
            try:
                for core in sorted(self.cores, key=len)[:limit]:
                    point = blocks_of_pairs(self.n, core)
                    self.shrink(point, self.oracle.decide(point))
            except TimeLimit:
                pass
        out = []
        for core in sorted(self.minimal_cores, key=len)[:limit]:
            out.append([m for m in blocks_of_pairs(self.n, core) if m.bit_count() > 1])
        return out

    def close(self) -> None:
        self.stats.update(self.oracle.summary())
        self.stats["cores"] = len(self.cores)
        self.stats["solver_calls"] = self.map.calls
        self.map.close()


# -- finest sensor first, and the choice of engine -------------------------------

#: the all-sensors engines are chosen (``--engine auto``) up to this estimate of their graph
ALL_SENSORS_BELIEFS = 20_000


@dataclass
class Finest:
    """The finest sensor, checked lazily: whether anything can suffice, and the size to expect.

    ``estimate`` sums 2^|Y(B)| over the observation beliefs the finest sensor
    reaches: each of them alone has that many readings in the all-sensors
    belief graph (SPEC section 10), so it is what that graph would cost.
    ``widest`` is the largest |Y(B)| among them.
    """

    sufficient: bool
    reason: str
    beliefs: int
    estimate: int
    widest: int


def finest_deadline(time_limit: float | None) -> float | None:
    """The finest sensor's check gets a quarter of the time limit (at least a second): if
    even it is that slow, the main search makes better use of the rest."""
    return None if time_limit is None else time.monotonic() + max(1.0, time_limit / 4)


def finest_first(
    world: World,
    dynamics: Dynamics | None = None,
    deadline: float | None = None,
    semantics: str = "strong",
) -> Finest | None:
    """Check the finest sensor by the plan search (milliseconds at any |Y|).

    ``beliefs`` counts the certificate's own beliefs (the plan's or the trap's).
    ``None`` when the search passes the deadline or the belief bound: the answer
    is unknown, and the caller goes on without it.

    >>> from jpsd.examples import door
    >>> f = finest_first(door())
    >>> f.sufficient, f.beliefs
    (True, 4)
    """
    from .beliefs import OPEN, GraphTooLarge

    finest = tuple(1 << i for i in range(len(world.observations))) or (1,)
    try:  # the estimate is over the certificate's beliefs: a lower bound, as before
        res, g, _ = certified_check(world, finest, deadline, dynamics, semantics=semantics)
    except (TimeLimit, GraphTooLarge):
        return None
    cut = g.dyn.initial & g.dyn.hopeless
    if cut:  # one line for a map in pieces, not a walk through beliefs
        names = g.names_of_mask(cut)
        res.reason = (
            f"{len(names)} of {g.dyn.initial.bit_count()} start vertices are not connected "
            f"to the goal (e.g. {names[0]!r}): from there no path of the world reaches it"
        )
    widths = [b.ymask.bit_count() for b in g.beliefs if b.is_obs and b.status == OPEN]
    estimate = len(g) + sum((1 << w) - 1 for w in widths)
    return Finest(res.sufficient, res.reason, len(g), estimate, max(widths, default=0))


def all_sensors_fits(world: World, finest: Finest | None, cap: int = ALL_SENSORS_BELIEFS) -> bool:
    """Would the all-sensors belief graph stay within ``cap`` beliefs? Tried, not guessed.

    The finest sensor's estimate rules out the hopeless cases at once; otherwise
    the graph is built up to ``cap`` beliefs (a fraction of a second) and dropped.
    """
    from .beliefs import BeliefGraph, GraphTooLarge

    if finest is not None and finest.estimate > cap:
        return False
    try:
        BeliefGraph(world, max_beliefs=cap)
    except GraphTooLarge:
        return False
    return True


def choose_engine(world: World, engine: str, finest: Finest | None, *, task: str) -> str:
    """``oracle`` or ``local`` (the all-sensors engine) for a ``task``: the one place.

    ``engine`` is the user's ``--engine``. Under ``auto``, by what is measured
    to work (docs/benchmarks.md): the questions about partitions (the coarsest
    partitions, ``optimize``) always take the oracle engine, which was faster
    on every world tried, small ones included (the reference corpus: 0.41 s
    against 0.59 s in all; a |Y| = 32 grid: 0.48 s against 3.1 s; a 16x16 map
    with harmful walls: 2.5 s against 28 s). ``distinctions`` answers over
    every cover on the local engine, so it takes the oracle engine (partitions)
    only when the all-sensors graph would pass :data:`ALL_SENSORS_BELIEFS`.
    A world with stipulations has no monotonicity, so it stays local.
    """
    from .errors import InputError

    if engine not in ("auto", "oracle", "local"):
        raise InputError("", "--engine", f"partitions run on auto, oracle or local, not {engine}")
    if engine == "oracle":
        require_plain(world, "the oracle engine")
    if engine != "auto":
        return engine
    if world.stipulations:
        return "local"
    if task in ("coarsest", "optimize"):
        return "oracle"
    return "local" if all_sensors_fits(world, finest) else "oracle"


class LocalCoarsest:
    """The coarsest partitions on the all-sensors encoding (``--engine local``), as a setting.

    Seeds come from the local partition encoding (SPEC section 9 plus pair
    merges), so each is sufficient; growth merges block pairs while the
    checker on the all-sensors graph says it still suffices (sufficiency is
    monotone, so a partition is coarsest iff no merge of two blocks suffices);
    ``block_down`` is "some pair this partition tells apart is together",
    which excludes exactly its refinements.
    """

    def __init__(
        self, world: World, *, backend: str = "sat", graph=None, deadline: float | None = None
    ) -> None:
        from .beliefs import BeliefGraph
        from .encoding import PartitionModel

        require_plain(world, "--coarsest")
        self.world = world
        self.deadline = deadline  # building the all-sensors graph is bounded too
        self.stats: dict[str, Any] = {"engine": "local (coarsest partitions)"}
        self.graph = graph or BeliefGraph(world, deadline=self.deadline)
        self.model = PartitionModel(self.graph, "readings", True, None, None, self.deadline)
        self.map = make_backend(backend, self.model.enc)
        self.stats.update(
            beliefs=len(self.graph),
            local_sets=len(self.model.enc.local_sets),
            backend=self.map.name,
        )

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        st, _ = self.map.solve(time_limit=left)
        return st, (self.model.sensor(self.map.model()) if st is Status.SAT else ())

    def check(self, point: tuple[int, ...]) -> Sufficient:
        return Sufficient()

    def grow(self, point: tuple[int, ...], verdict: Any) -> tuple[tuple[int, ...], Any]:
        from .checker import suffices

        blocks = list(point)
        merged = True
        while merged:
            merged = False
            for i, j in combinations(range(len(blocks)), 2):
                if self.deadline is not None and time.monotonic() > self.deadline:
                    raise TimeLimit("growth")
                trial = [b for k, b in enumerate(blocks) if k not in (i, j)]
                trial.append(blocks[i] | blocks[j])
                if suffices(self.graph, trial):
                    blocks, merged = trial, True
                    break
        return normalize(blocks), verdict

    def shrink(self, point: tuple[int, ...], verdict: Any) -> object:
        raise RuntimeError("encoding bug: the local partition encoding proposed a failing seed")

    def block_down(self, point: tuple[int, ...]) -> bool:
        block_of = {i: m for m in point for i in bits(m)}
        apart = [v for (a, b), v in self.model.same.items() if block_of[a] != block_of[b]]
        if not apart:
            return False
        self.map.add_clause(apart)
        return True

    def block_up(self, core: object) -> bool:
        return True

    def close(self) -> None:
        self.stats["solver_calls"] = self.map.calls
        self.map.close()


class CoarsestPartitions:
    """``enumerate --partition --coarsest``, as an Enumeration-like run, on either engine.

    ``engine="oracle"``: :class:`PartitionSearch`, each sensor on its own
    beliefs; ``"local"``: :class:`LocalCoarsest`, over the all-sensors graph.
    Yields :class:`~jpsd.covers.CoverResult` objects, each re-decided by the
    solver-free :func:`jpsd.checker.check` (on the partition's own lazily
    built graph, or on the all-sensors graph), which also gives the plan. A
    time limit that ends while the all-sensors graph is built yields nothing,
    with ``stop_reason`` "time limit".
    """

    def __init__(
        self,
        world: World,
        *,
        engine: str = "oracle",
        backend: str = "sat",
        limit: int | None = None,
        time_limit: float | None = None,
        progress=None,
        finest: Finest | None = None,
        graph=None,
        semantics: str = "strong",
    ) -> None:
        self.world = world
        self.engine = engine
        self.semantics = semantics
        self.dyn = Dynamics(world)
        t0 = time.perf_counter()
        deadline = None if time_limit is None else time.monotonic() + time_limit
        self.graph = None  # the oracle engine has no one graph: each sensor has its own
        self.run: Exploration | None = None
        self.stats: dict[str, Any] = {}
        self.covers: list[tuple[int, ...]] = []
        self._complete, self._stop = False, ""
        try:
            if engine == "oracle":
                setting: Any = PartitionSearch(
                    world, backend=backend, dynamics=self.dyn, semantics=semantics
                )
            else:
                setting = LocalCoarsest(world, backend=backend, graph=graph, deadline=deadline)
                self.graph = setting.graph
        except TimeLimit as err:  # the all-sensors graph did not fit the time limit
            self._stop = "time limit"
            self.stats = {
                "engine": "local (coarsest partitions)",
                "stopped_in": err.phase,
                "solver_calls": 0,
                "seconds": round(time.perf_counter() - t0, 4),
            }
            return
        left = None if deadline is None else deadline - time.monotonic()
        self.run = Exploration(setting, limit=limit, time_limit=left, progress=progress)
        self.stats = self.run.stats
        if finest is not None:
            self.stats["finest_beliefs"] = finest.beliefs
            self.stats["all_sensors_estimate"] = finest.estimate

    @property
    def complete(self) -> bool:
        return self.run.complete if self.run is not None else self._complete

    @complete.setter
    def complete(self, value: bool) -> None:
        if self.run is not None:
            self.run.complete = value
        self._complete = value

    @property
    def stop_reason(self) -> str:
        return self.run.stop_reason if self.run is not None else self._stop

    @stop_reason.setter
    def stop_reason(self, value: str) -> None:
        if self.run is not None:
            self.run.stop_reason = value
        self._stop = value

    def __iter__(self):
        from .checker import check
        from .covers import CoverResult

        if self.run is None:
            return
        try:
            for found in self.run:
                cover = found.point
                if self.graph is not None:
                    g, res = self.graph, check(self.graph, cover)
                    if not res.sufficient:
                        raise RuntimeError(f"{self.engine} engine bug: insufficient {cover}")
                else:
                    res, g, _ = certified_check(
                        self.world, cover, dynamics=self.dyn, expect=True, semantics=self.semantics
                    )
                self.covers.append(cover)
                yield CoverResult(g, cover=cover, plan=res.plan, seconds=found.seconds)
        finally:
            setting = self.run.setting
            if type(setting) is PartitionSearch:  # what no sensor may merge, in words
                ys = self.world.observations
                self.stats["never_merge"] = [
                    [[ys[i] for i in bits(m)] for m in core] for core in setting.never_merge()
                ]


class CheapestPartition(PartitionSearch):
    """``optimize`` on the oracle engine: an implicit-hitting-set loop (SPEC section 10).

    The map solver proposes the cheapest partition that holds no fatal core
    found so far; the oracle either accepts it — then it is optimal, since
    every cheaper partition holds a core — or refutes it, and its minimal core
    is blocked. Unit costs climb a totalizer bound on one incremental SAT
    solver (each UNSAT proves the bound); weights take CP-SAT's objective
    and its proved bound. The finest sensor, grown, is the first upper bound,
    so a time limit still leaves a sufficient sensor and a lower bound.

    ``minimize``: ``"readings"`` (the number of blocks) or
    ``"distinctions"`` (pairs told apart, priced by ``weights``).
    """

    def __init__(
        self,
        world: World,
        *,
        minimize: str = "readings",
        weights: dict[frozenset, int] | None = None,
        method: str = "sat",
        dynamics: Dynamics | None = None,
        semantics: str = "strong",
    ) -> None:
        if method not in ("sat", "cpsat"):
            raise ValueError(f"the oracle engine optimizes with sat or cpsat, not {method}")
        backend = "cpsat" if method == "cpsat" else "sat"
        super().__init__(world, backend=backend, dynamics=dynamics, semantics=semantics)
        self.minimize, self.method = minimize, method
        names = world.observations
        f = self.formula
        if minimize == "readings":
            self.costs: list[tuple[int, int]] = []
            for y in range(self.n):
                lead = f.var(("leader", y))  # no earlier observation shares y's block
                earlier = [self.same[(x, y)] for x in range(y)]
                self.map.add_clause([lead, *earlier])
                for e in earlier:
                    self.map.add_clause([-lead, -e])
                self.costs.append((lead, 1))
        else:
            w = weights or {}
            self.costs = [
                (-v, w.get(frozenset((names[a], names[b])), 1)) for (a, b), v in self.same.items()
            ]
            self.costs = [(lit, c) for lit, c in self.costs if c]
        self.weights = weights or {}
        self.lower = 0
        self.best: tuple[int, ...] | None = None
        self.best_cost: int | None = None
        self.trace: list[tuple[int, float]] = []
        self.proved = False
        self.sound_lower: int | None = None  # the bound when the first seed was undecided
        self._tot = None
        self.t0 = time.perf_counter()
        self.stats["engine"] = "oracle (implicit hitting sets)"

    def cost(self, point: Sequence[int]) -> int:
        """The cost of a partition, from the partition itself (not from a model)."""
        if self.minimize == "readings":
            return len(point)
        names = self.world.observations
        block = self._block_ids(point)
        return sum(
            self.weights.get(frozenset((names[a], names[b])), 1)
            for a, b in self.same
            if block[a] != block[b]
        )

    def start(self) -> bool:
        """Grow the finest sensor: the first upper bound. False if even the finest fails."""
        finest = tuple(1 << i for i in range(self.n))
        v = self.oracle.decide(finest)
        if not v.sufficient:
            return False
        self._improve(finest)
        try:
            self._improve(self.grow(finest, v)[0])
        except TimeLimit:  # the finest sensor is still an upper bound; the loop stops itself
            pass
        return True

    def _improve(self, point: tuple[int, ...]) -> None:
        c = self.cost(point)
        if self.best_cost is None or c < self.best_cost:
            self.best, self.best_cost = point, c
            self.trace.append((c, round(time.perf_counter() - self.t0, 4)))

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        if self.method == "cpsat":
            st, true, value, bound = self.map.minimize(self.costs, time_limit=left)
            self.lower = max(self.lower, bound)
            if st is Status.SAT and value is not None and value == bound:
                return st, self._partition(true)
            if st is Status.UNSAT:  # the best found is below every core
                return (Status.SAT, self.best) if self.best else (st, ())
            return Status.UNKNOWN, ()
        from pysat.card import ITotalizer

        lits = [lit for lit, _ in self.costs]
        while True:
            if self.best_cost is not None and self.lower >= self.best_cost:
                return Status.SAT, self.best  # every cheaper partition holds a core
            if self._tot is None or self.lower >= self._tot.ubound < len(lits):
                # one totalizer, re-made with a larger bound only when the bound passes it
                ub = min(len(lits), max(self.lower + 8, 2 * self.lower))
                tot = ITotalizer(lits=lits, ubound=ub, top_id=self.formula.pool.top)
                self.formula.pool.top = tot.top_id
                for c in tot.cnf.clauses:
                    self.map.add_clause(c)
                self._tot = tot
            assume = [-self._tot.rhs[self.lower]] if self.lower < len(lits) else []
            st, _ = self.map.solve(assume, left)
            if st is Status.UNSAT:
                if not assume:
                    return st, ()
                self.lower += 1  # proved: every partition of cost <= lower holds a core
                continue
            if st is not Status.SAT:
                return st, ()
            return st, self._partition(self.map.model())

    def _partition(self, true: set[int]) -> tuple[int, ...]:
        return blocks_of_pairs(self.n, [p for p, v in self.same.items() if v in true])

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Verdict]:
        if self.best is None:  # start(): the first upper bound is grown
            return super().grow(point, verdict)
        return point, verdict  # the cheapest candidate that suffices is the optimum

    #: checks that build more beliefs than this on average are "dear": cores go unshrunk
    DEAR_BELIEFS = 250

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[Pair, ...]:
        """A minimal core where checks are cheap; the trap's own core where they are dear.

        A deletion shrink costs about one check per merge of the core; leaving the
        core as the trap names it (only the merged readings its losing beliefs use)
        costs more hitting-set rounds instead, each one map-solver call (about a
        millisecond) and one check (some 40 microseconds a belief). So the choice is
        by what the run's checks have cost so far, in beliefs (counted, not timed, so
        a run is the same run every time): past :data:`DEAR_BELIEFS` beliefs a check, the
        rounds are cheaper. Measured (``optimize``, docs/benchmarks.md): 32x32 maps
        with harmful walls, about 2 000 beliefs a check: unshrunk, random 31.8 s ->
        17.9 s, maze 14.5 s -> 9.6 s; a 24-colour global-localisation world, about 50
        beliefs a check: shrunk, 0.7 s against 27.6 s (11 498 weak cores unshrunk).
        Almost-sure always shrinks: its "trap" is every merged reading the graph uses.
        """
        o = self.oracle
        dear = o.calls and o.beliefs > self.DEAR_BELIEFS * o.calls
        if not dear or verdict.trap is None or self.oracle.semantics == "almost-sure":
            return super().shrink(point, verdict)
        core = tuple(forest_of(verdict.trap))
        if core and core not in self.cores:
            self.cores.append(core)
        return core

    def block_point(self, point: tuple[int, ...]) -> bool:
        # an undecided seed is skipped unproved: from here on the bound proves nothing
        if self.sound_lower is None:
            self.sound_lower = self.lower
        return super().block_point(point)

    def proved_lower(self) -> int:
        return self.lower if self.sound_lower is None else self.sound_lower

    def block_down(self, point: tuple[int, ...]) -> bool:
        self._improve(point)
        self.lower = max(self.lower, self.cost(point))
        self.proved = self.sound_lower is None
        return False  # one answer: the optimum
