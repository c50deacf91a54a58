"""Upper covers with no all-sensors graph: MARCO over down-closed families, the lazy
check as oracle, and variables only for the sets the search meets (issue 32).

A point is an upper cover's *conflicts* (SPEC section 9): an antichain K of sets of
two or more observations; its family is every G ⊆ Y that holds no conflict, and its
sensor reads, at each belief B, the maximal subsets of Y(B) that hold no conflict.
So a coarse sensor is a few conflicts, never 2^|Y| sets.

map solver
    ``("in", S)`` says the set S belongs to the family. Variables exist only for
    the sets met so far: the conflicts of upper covers found and the readings of
    fatal cores. Down-closure holds between every two of them (S ⊂ T: T in means S
    in). A model's point is the coarsest family it allows: its conflicts are the
    minimal sets that are out.
grow
    A growth from a family of more than ``PROGRESS_FROM`` conflicts first *builds up*:
    from none of them, the conflict inside most readings of each failing family's trap
    joins until the family suffices (:meth:`LazyUpperCovers._progress`; coarse families
    fail cheaply, where proving each finer one sufficient is a whole plan). Then it
    *jumps*: the family coarsened with no check while no known core or failed family
    refuses (:func:`~jpsd.search.lattice.coarsen_unchecked`), checked once. A win is an
    upper cover already (every drop and join from it is refused, monotone); a failure
    leaves a core, and past a few failures the steps below go on. A trap that rests on
    beliefs assumed lost is checked alone on the finest family holding its readings:
    where that fails, its readings are a core for every later growth.
    The first growth also refuses every trial that holds a failed seed's core (kept in
    ``seed_cores``: it has no growth cores yet), and splits a refused chunk of conflicts
    by the core that refused it, as a failed one by its trap's readings.
    The steps: conflicts dropped in halves while the check holds, else one conflict k
    joins alone (k ∪ {y} become conflicts). A conflict no belief sees drops at the first
    try; one whose joining fails stays for good (monotone), so it is tried once. The
    result is maximal: a larger down-closed family holds some conflict k, and the family
    with k already fails.
    Each trial assumes the current family's proofs that no changed conflict reaches
    (:class:`Proofs`: readings at B depend only on the conflicts inside Y(B)) and
    replays those above a change that read no changed readings (their readings are not
    listed again); a seed's check keeps the last seed's the same way. The measurements
    behind each step are in ``docs/history.md``.
shrink
    The trap of a failing check names the merged readings it uses: every family
    holding them fails too (SPEC section 10, monotonicity). Deletion makes that
    core minimal, each trial the finest family holding the rest. A growth trial's
    standalone trap is shrunk the same way before it is kept as a core.
readings
    The oracle reads a family belief by belief (:class:`~jpsd.sensing.families.ConflictFamily`):
    at each belief the maximal subsets of Y(B) that hold no conflict, lazily where
    there are many (the root of a robot that may start anywhere can have 2^k), so a
    coarse seed fails on the few readings its trap needs. A seed whose check passes
    the belief bounds is decided by a partition below it (greedy colouring of its
    conflicts) instead: if that fails the seed fails too (it is coarser); if it holds,
    growth starts from the partition and the seed is blocked on its own.
block
    down: every later family holds some conflict of the upper cover found; up:
    every later family misses some set of the core.

Invariants: every reported point is re-checked by the solver-free checker on its
own lazy graph, and each of its conflicts breaks it when it joins
(:func:`jpsd.search.reference.verify_upper`); the answers equal the local engine's where
both run (``tests/test_lazycovers.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..runtime.run import RunState
from ..sensing.beliefs import Dynamics, bits
from ..sensing.covers import finest_cover
from ..sensing.families import ConflictFamily, join, maximal_sets, partition_below
from ..sensing.oracle import Oracle, Proof, Undecided, Verdict
from ..sensing.results import LazyResult
from ..world.model import World, require_plain
from .lattice import build_up, coarsen_unchecked, shrink_by_cutting
from .mapsolver import MapSolver
from .proofs import Proofs  # noqa: F401  (the growth's proof table; tests import it here)
from .refusals import FailedFamilies, held_core

#: one check's plan search past this many beliefs is undecided: a near-blind noisy
#: sensor at a 39-start root can take seconds each, and one seed must not hold the run
CHECK_BELIEFS = 50_000
#: ... and the adversary's search, which goes first, past this many (a belief costs it
#: several times less; a 330-reading sensor at 32 colours needs 113 000)
ADVERSARY_BELIEFS = 200_000
#: a seed's check assumes the last seed's kept proofs while they are at most this many
#: (a failed seed's wins are all kept: there is no one plan to keep them to)
SEED_PROOFS = 200_000
#: a growth first jumps to the coarsest family its known cores allow, checked once; it
#: gives up after this many failed jumps, plus one per jump that ever won (capped below):
#: on the room map with harmful walls a jump wins about one time in two, on 32 colours
#: seed 3 never, and there each failure is a check for little
JUMPS = 3
MAX_JUMPS = 30
#: a growth from a family of more conflicts than this first builds a sufficient family up
#: from none of them (:meth:`LazyUpperCovers._progress`). 32 colours seed 3's first cover
#: in 15.9 s instead of 31.6 s, the room map with harmful walls' first 40 in 0.84 of the
#: beliefs; from every family (0), 32 colours seed 0's 96 covers took twice the beliefs
PROGRESS_FROM = 16


class LazyUpperCovers(MapSolver):
    """The MARCO setting of the module docstring (a :class:`~jpsd.search.marco.LatticeProblem`)."""

    def __init__(self, world: World, *, backend: str = "sat", dynamics: Dynamics | None = None):
        require_plain(world, "upper covers on the oracle engine")
        super().__init__()
        self.world = world
        self.n = len(world.observations)
        self.full = (1 << self.n) - 1
        self.dyn = dynamics or Dynamics(world)
        self.oracle = Oracle(world, self.dyn)
        self.oracle.bound = CHECK_BELIEFS
        self.oracle.adversary_budget = ADVERSARY_BELIEFS
        self.open_map(backend)
        self.memo: dict = {}  # readings at each Y(B), shared by every family checked
        self.upper: list[tuple[int, ...]] = []  # the upper covers found
        #: the failed seeds' cores (blocked in the map; the first growth refuses by them)
        self.seed_cores: list[tuple[int, ...]] = []
        self.known: list[int] = []  # the sets with a variable, in order of arrival
        # self.cores: readings whose presence fails, each set
        #: growth trials that failed: their conflicts, as a tuple and as a set
        self.failed = FailedFamilies()
        # an undecided seed and the partition below it that was decided instead
        self._instead: tuple[tuple[int, ...], tuple[int, ...]] | None = None
        # the last seed checked and the proofs of what won under it
        self._seeds: tuple[tuple[int, ...], Proofs] | None = None
        #: the conflicts of a sufficient family whose growth was stopped (time limit,
        #: Ctrl-C): coarsened part of the way to an upper cover, and proved sufficient
        self.unfinished: tuple[int, ...] | None = None
        self.stats.update(engine="oracle (upper covers, lazy local sets)", backend=self.map.name)

    # -- the map --------------------------------------------------------------------
    def var(self, s: int) -> int:
        """The variable "s is in the family", made (with down-closure) the first time."""
        v = self.formula.pool.obj2id.get(("in", s))
        if v is not None:
            return v
        v = self.formula.var(("in", s))
        self.formula.user_vars.append(v)
        for t in self.known:
            if not s & ~t and s != t:  # s ⊂ t: t in means s in
                self.map.add_clause([-self.formula.var(("in", t)), v])
            elif not t & ~s and s != t:
                self.map.add_clause([-v, self.formula.var(("in", t))])
        self.known.append(s)
        return v

    def point(self, true: set[int]) -> tuple[int, ...]:
        """The coarsest family a model allows: its conflicts, the minimal sets that are out."""
        pool = self.formula.pool
        out = [s for s in self.known if pool.obj2id[("in", s)] not in true]
        return tuple(sorted(s for s in out if not any(t != s and not t & ~s for t in out)))

    def block_down(self, point: tuple[int, ...]) -> bool:
        """Every later family holds some conflict of ``point``."""
        return self.add([self.var(k) for k in point])

    def block_up(self, core: object) -> bool:
        """Every later family misses some set of ``core`` (empty: the finest fails)."""
        return self.add([-self.var(s) for s in core])  # type: ignore[attr-defined]

    def block_point(self, point: tuple[int, ...]) -> bool:
        """Not this family again: some conflict joins, or one of its largest readings
        leaves (every other family does one or the other: it holds a set outside this
        one, so a conflict; or it misses a member, so a largest reading). The readings
        get variables here, so the next seeds can be finer than this one."""
        try:
            largest = [m for m in self.sensor(point) if m.bit_count() > 1]
        except Undecided:
            largest = [s for s in self.known if not any(not k & ~s for k in point)]
        return self.add([self.var(k) for k in point] + [-self.var(m) for m in largest])

    # -- the oracle -------------------------------------------------------------------
    def sensor(self, conflicts: Sequence[int]) -> list[int]:
        """The explicit cover of a family: its maximal sets."""
        return maximal_sets(conflicts, self.full, tick=lambda: self.deadline.check("growth"))

    def reader(self, conflicts: Sequence[int]) -> Sequence[int] | ConflictFamily:
        """What the oracle reads for a family: a partition's blocks (decided by the plan
        search), else the family itself, its readings found belief by belief."""
        fam = ConflictFamily(
            conflicts, self.full, tick=lambda: self.deadline.check("growth"), memo=self.memo
        )
        return fam.blocks() or fam

    def decide(self, conflicts: Sequence[int], **assume) -> Verdict:
        self.deadline.check("growth")
        return self.oracle.decide(self.reader(conflicts), **assume)

    def check(self, point: tuple[int, ...]) -> Verdict:
        self._instead = None
        # consecutive seeds differ in a few conflicts: the last seed's proofs that no
        # change reaches are assumed (Proofs), as in growth
        prior, self._seeds = self._seeds, None
        drop: set[int] = set()
        if prior is not None and len(prior[1].rests) <= SEED_PROOFS:
            before, proofs = prior
            drop, replay = proofs.broken(before, point)
            assume, hints = proofs.rests.keys() - drop, proofs.rests
        else:
            proofs, assume, hints, replay = None, frozenset(), None, None
        try:
            v = self.decide(point, assume_win=assume, hints=hints, replay=replay)
        except Undecided:
            v = None
        if v is not None:
            if proofs is None:
                proofs = Proofs(self.dyn, v.proved())
            else:
                proofs.update(drop, v.proved())
            self._seeds = (point, proofs)
            return v
        # Undecided (the belief bounds): decide a partition below it instead (few readings).
        # If that fails, so does the seed (it is coarser), by the same trap; if it holds,
        # growth starts from it, and the seed itself is blocked alone.
        finer = partition_below(point, self.full)
        try:
            v = self.decide(finer)
        except Undecided:
            v = None
        if v is not None and v.sufficient is False:
            return v
        if v is not None and v.sufficient and not self._below_found(finer):
            self._instead = (point, finer)
            return v
        self.undecided("seeds")
        return Verdict(None)  # type: ignore[arg-type]

    def _below_found(self, partition: tuple[int, ...]) -> bool:
        """Does the partition of these conflicts lie inside an upper cover found (no block
        holds one of its conflicts)? Growth from it could end at that cover again."""
        blocks = ConflictFamily(partition, self.full).blocks() or []
        return any(all(not any(not k & ~b for k in c) for b in blocks) for c in self.upper)

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Any]:
        if self._instead is not None and self._instead[0] == point:
            seed, point = self._instead
            self._instead = None
            grown, found = self._grow(point, verdict)
            # the seed stays undecided; unless the cover found lies above it, not again
            if not all(any(not c & ~k for c in seed) for k in grown):
                self.block_point(seed)
        else:
            grown, found = self._grow(point, verdict)
        self.upper.append(grown)
        return grown, found

    def _grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Any]:
        """Coarsen while the check holds. Conflicts are dropped outright in halves (most
        of a fine seed's conflicts are free to go: one check can drop hundreds), down to
        single conflicts; a single conflict that cannot go joins alone instead (k ∪ {y}
        become conflicts, dropped in turn). A conflict whose joining fails stays, and
        fails under every later growth (monotone): it is tried once."""
        # beliefs lost under the current family lose under every coarser one (monotone)
        lost = set(verdict.lose)
        # and a belief won under it wins under a trial whose changed conflicts no belief
        # of its proof sees: there the proof reads just as it does now (the seed's check
        # may have assumed the last seed's proofs: growth starts from that store)
        if self._seeds is not None and self._seeds[0] == point:
            proofs = self._seeds[1].copy()
        else:
            proofs = Proofs(self.dyn, verdict.proved())
        state = {"conflicts": tuple(point)}
        tried: set[int] = set()  # conflicts whose joining failed: they fail for good
        unproved: list[int] = []  # growth checks left undecided (the belief bound)
        # the merged readings of this growth's failed trials, their traps resting on
        # beliefs assumed lost: cores for every later trial (coarser, so those lose too)
        here: list[tuple[int, ...]] = []
        seen: dict[tuple[int, ...], int] = {}  # core -> a conflict that shows it is not held

        # the last failed trial's blame: its trap's readings ("traps"), or the core that
        # refused it ("cores", first growth only)
        blame: list[tuple[Sequence[int], str] | None] = [None]

        # the first growth also refuses by the failed seeds' cores: it has no growth cores
        # yet (every world measured reached its first cover sooner: docs/history.md). Later
        # growths do not: refused for free, their trials taught fewer cores of their own,
        # the ones a jump needs (room map: jumps won 0 of 96, covers in 60 s fell from
        # 192 to 78)
        first_growth = not self.upper
        first = self.seed_cores if first_growth else ()

        def refusal(trial: Sequence[int]) -> tuple[str | None, tuple[int, ...] | None]:
            """Why the trial fails with no check, if it does: it holds every set of a core
            met ("cores", or only a failed seed's: "seed cores"), or it is coarser than a
            family that failed ("cores" too); and the core held, if one is."""
            core = held_core(trial, self.cores, seen)
            if core is None:
                core = held_core(trial, here, seen)
            if core is not None:
                return "cores", core
            if self.failed.below(trial):
                return "cores", None
            core = held_core(trial, first, seen)
            return ("seed cores", core) if core is not None else (None, None)

        def refuted(trial: Sequence[int]) -> bool:
            return refusal(trial)[0] is not None

        refused = self.stats.setdefault("growth_refused", {"cores": 0, "seed cores": 0})
        blamed = self.stats.setdefault("growth_blamed", {"traps": 0, "cores": 0})

        def holds(trial: Sequence[int]) -> bool:
            self.deadline.check("growth")
            blame[0] = None
            why, core = refusal(trial)
            if why is not None:
                refused[why] += 1
                if first_growth and core is not None:  # the core held is the blame
                    blame[0] = (core, "cores")
                return False
            try:
                v, drop, new = self._revise(trial, state["conflicts"], proofs, lost)
            except Undecided:
                self.undecided("growth")
                unproved.append(1)
                return False
            if v.sufficient:
                lost.update(v.lose)
                proofs.update(drop, new)
            else:
                readings = v.trap if v.trap is not None else v.readings
                blame[0] = (readings, "traps") if readings else None
                self._learn(v)  # a trap resting on nothing assumed: a core for good
                if v.trap is None and v.readings is not None:
                    here.append(tuple(v.readings))
                    self._learn_alone(v.readings)
                # it fails outright (its assumed losers lose under it: it is coarser
                # than the family they lost under), whatever its trap rests on
                self.failed.add(trial)
            return bool(v.sufficient)

        def settle(chunk: list[int]) -> None:
            now = state["conflicts"]
            chunk = [k for k in chunk if k in now and k not in tried]
            if not chunk:
                return
            gone = set(chunk)
            trial = tuple(c for c in now if c not in gone)
            if holds(trial):  # (a conflict no belief sees goes here at once: same graph)
                state["conflicts"] = trial
                return
            # the trap's readings (or, in the first growth, the core that refused the trial)
            # name what failed: the dropped conflicts inside one of them come back first,
            # and the rest are tried again without them (each trial is still checked or
            # refused: only the order of trials changes). Without a core's blame a refused
            # chunk halves down to single conflicts, each checked alone (32 colours seed 3:
            # 83 growth checks, 60 with it); in later growths it made more checks
            trap, source = blame[0] if blame[0] is not None else ((), "")
            back = [k for k in chunk if any(not k & ~r for r in trap)]
            if len(chunk) > 1 and 0 < len(back) < len(chunk):
                blamed[source] += 1
                kept = set(back)
                settle([k for k in chunk if k not in kept])
                settle(back)
            elif len(chunk) > 1:
                half = len(chunk) // 2
                settle(chunk[:half])
                settle(chunk[half:])
            else:
                trial = join(now, chunk[0], self.full)
                if holds(trial):
                    state["conflicts"] = trial
                else:
                    tried.add(chunk[0])

        try:
            if len(point) > PROGRESS_FROM:
                self._progress(state, proofs, lost, refusal, here)
            # jump: the coarsest family the known cores allow, checked once. A win is an
            # upper cover already (every drop and join from it holds a core: the loop
            # below only confirms that, with no check); a failure is a new core
            failures = 0
            jumps = self.stats.setdefault("growth_jumps", {"tried": 0, "won": 0})
            while failures < min(MAX_JUMPS, JUMPS + jumps["won"]):
                target = coarsen_unchecked(state["conflicts"], refuted,
                                           lambda now, k: join(now, k, self.full), tried,
                                           tick=lambda: self.deadline.check("growth"))  # fmt: skip
                if target == state["conflicts"]:
                    break
                undecided = len(unproved)
                jumps["tried"] += 1
                if holds(target):
                    state["conflicts"] = target
                    jumps["won"] += 1
                    break
                if len(unproved) > undecided:
                    # undecided: no core was learned, the same jump would follow. It proves
                    # nothing either way of the cover the steps below reach (each of its
                    # joins is refused or checked there): that stays proved maximal
                    unproved.pop()
                    break
                failures += 1
            while True:
                todo = [c for c in state["conflicts"] if c not in tried]
                if not todo:
                    break
                settle(todo)
        except BaseException:
            # stopped (time limit, Ctrl-C) on the way: the family so far still suffices
            self.unfinished = state["conflicts"]
            raise
        conflicts = state["conflicts"]
        return conflicts, ConflictFamily(conflicts, self.full, proved=not unproved)

    def _progress(
        self,
        state: dict[str, tuple[int, ...]],
        proofs: Proofs,
        lost: set[int],
        refusal: Callable[[Sequence[int]], tuple[str | None, tuple[int, ...] | None]],
        here: list[tuple[int, ...]],
    ) -> None:
        """Start the growth at a sufficient family built up from none of the conflicts
        (:func:`~jpsd.search.lattice.build_up`): the conflict inside most readings of
        each failing family's trap, or of the known core it holds, joins (the smallest
        first). A family too coarse fails in a few hundred beliefs, where dropping
        conflicts one by one proves each coarser family sufficient over again (32 colours
        seed 3: 42 such checks of about 9 000 beliefs). Each family tried is coarser than
        the seed, so the seed's lost beliefs lose in it, and what one wins the later
        (finer) ones win. Each trap is a core for the rest of the growth (``here``),
        which only goes coarser still. An undecided check leaves the growth as it was."""
        won: set[int] = set()
        done: list[Verdict] = []
        stats = self.stats.setdefault("progress", {"checks": 0, "refused": 0})

        def blame(chosen: list[int]) -> Sequence[int] | None:
            trial = tuple(sorted(chosen))
            why, core = refusal(trial)
            if why is not None and core is not None:
                stats["refused"] += 1
                return core
            v = self.decide(trial, assume_lose=lost, assume_win=won)
            stats["checks"] += 1
            if v.sufficient:
                done.append(v)
                return None
            won.update(v.win)
            named = v.trap if v.trap is not None else v.readings
            if named:
                here.append(tuple(named))
            return named or ()

        try:
            got = build_up(state["conflicts"], blame, lambda k, r: not k & ~r,
                           prefer=lambda k: -k.bit_count(),
                           tick=lambda: self.deadline.check("growth"))  # fmt: skip
        except Undecided:
            return
        if got is not None:
            state["conflicts"] = tuple(sorted(got))
            lost.update(done[0].lose)
            proofs.update(set(proofs.rests), done[0].proved())  # (the seed's: finer)

    def _learn_alone(self, readings: Sequence[int]) -> None:
        """A failed trial's trap that rests on beliefs assumed lost names a core for this
        growth only. The finest family holding its merged readings, checked with nothing
        assumed, often fails on its own: its trap's readings are then a core for every later
        growth, kept as found (shrinking them cost a 32-colour growth a fifth more time)
        and not blocked in the map (sets that large made the seeds' checks twice as long on
        32 colours, seed 0)."""
        try:
            v = self.oracle.decide([*readings, *finest_cover(self.n)])
        except Undecided:
            return
        if v.sufficient is False and v.trap is not None and self.keep_core(sorted(v.trap)):
            self.stats["cores_alone"] = self.stats.get("cores_alone", 0) + 1

    def _revise(
        self, trial: tuple[int, ...], now: tuple[int, ...], proofs: Proofs, lost: set[int]
    ) -> tuple[Verdict, set[int], dict[int, Proof]]:
        """Decide a growth trial from the current family's proofs: the verdict, and if it
        holds, the proofs that then go and those that come. Every proof above none of the
        beliefs whose readings the trial changes is assumed (it holds unchanged), and the
        others' choices are tried first (:func:`~jpsd.sensing.adversary.adversary_search`'s
        hints)."""
        drop, replay = proofs.broken(now, trial)
        v = self.decide(trial, assume_lose=lost, assume_win=proofs.rests.keys() - drop,
                        hints=proofs.rests, replay=replay)  # fmt: skip
        return v, drop, v.proved() if v.sufficient else {}

    def _learn(self, verdict: Verdict) -> None:
        """Keep (and block) the core a failed trial's trap names, when it stands alone: every
        family holding its readings fails, so later trials that do are not checked. The
        core is shrunk first, as a failed seed's is: a trial's trap is one or two large
        readings, and a few small sets inside them rule out far more families (32
        colours: all 96 upper covers in 9.2 s instead of 20.4 s, in process)."""
        if verdict.trap:
            self.keep_core(sorted(self._shrunk((), verdict)), block=True)

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[int, ...]:
        """A failed seed's minimal core (:meth:`_shrunk`), which the loop blocks in the map,
        kept in :attr:`seed_cores` too for the first growth's refusals (:meth:`_grow`)."""
        core = self._shrunk(point, verdict)
        if core and core not in self.seed_cores:
            self.seed_cores.append(core)
        return core

    def _shrunk(self, point: tuple[int, ...], verdict: Verdict) -> tuple[int, ...]:
        """A minimal core: a few small sets whose presence fails (empty: the finest fails).

        From the trap's merged readings, first each set is cut down one observation at a
        time while the core still fails, then whole sets are deleted (a core of one big
        reading would block little: every smaller set would be tried one by one;
        :func:`~jpsd.search.lattice.shrink_by_cutting`)."""
        core = sorted(verdict.trap or ()) if verdict.trap is not None else None
        if core is None:  # no assumptions are made here, so this is a safeguard
            core = [m for m in self.sensor(point) if m.bit_count() > 1]
        # beliefs won under a family win under every finer one: the seed's, and each failing
        # trial's (later trials are finer than both)
        won = set(verdict.win)
        singletons = list(finest_cover(self.n))

        def fails(rest: list[int]) -> list[int] | None:
            self.deadline.check("growth")
            try:
                v = self.oracle.decide(rest + singletons, assume_win=won)
            except Undecided:
                return None
            if v.sufficient:
                return None
            won.update(v.win)
            # the trial's own trap when it has no more readings: each is a projection of
            # a set of the trial (inside it), and every family holding them fails
            trap = set(v.trap or ())
            return sorted(trap) if v.trap is not None and len(trap) <= len(rest) else rest

        return tuple(shrink_by_cutting(core, fails))  # (fails checks the clock)


class LazyEnumeration(RunState):
    """``jpsd enumerate`` on this engine: the run every front end reads (``engine``,
    ``graph`` (None: there is no all-sensors graph), ``stats``, ``stop``)."""

    engine = "oracle (upper covers)"
    graph = None

    def __init__(self, world: World, *, backend: str = "sat", limit: int | None = None,
                 time_limit: float | None = None, progress=None) -> None:  # fmt: skip
        from .marco import LatticeLoop

        self.world = world
        self.setting = LazyUpperCovers(world, backend=backend)
        self.loop = LatticeLoop(self.setting, time_limit=time_limit, limit=limit,
                                progress=progress)  # fmt: skip
        self.stats = self.loop.stats
        self.covers: list[tuple[int, ...]] = []

    def __iter__(self) -> Iterator[LazyResult]:
        it = iter(self.loop)
        try:
            for found in it:
                self.covers.append(found.point)
                yield LazyResult(self.world, found.verdict, self.setting.dyn, found.seconds,
                                 unproved=f"a check passed {CHECK_BELIEFS} beliefs")  # fmt: skip
        finally:
            it.close()
            self.stop = self.loop.stop
            self.stats["solver_calls"] = getattr(self.setting.map, "calls", 0)
            self.stats.update(self.setting.oracle.summary())

    @property
    def unfinished(self) -> dict[str, Any] | None:
        """A sufficient sensor found on the way to an upper cover whose growth was stopped
        (None: none): its conflicts in labels, for a list that came out empty or short
        (a coarser sensor may suffice too)."""
        ks = self.setting.unfinished
        if ks is None:
            return None
        ys = self.world.observations
        return {"conflicts": [[ys[y] for y in bits(k)] for k in ks], "maximal": False}
