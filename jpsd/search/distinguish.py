"""What every sufficient sensor must tell apart, and what it may always merge.

For worlds without stipulations (SPEC section 9), over the local sets L:

essential distinctions
    The minimal sets S of L in no upper cover. S lies in some upper cover
    iff the finest sensor with S merged (the down-closure of S, every local
    singleton) suffices — sufficiency is closed under sub-covers — so each
    test is one solver-free check, no SAT call at all.
free merges
    The maximal sets of L in every upper cover: one SAT call each (see
    :func:`free_merges`). Free sets are down-closed, so only sets whose
    immediate subsets are all free are tested.
why
    For a conflict K of an upper cover F: the checker's trail for F with K
    merged, ending at the losing belief.

:func:`fatal_merges` explains a sensor that does not suffice: a minimal set
of its merges that together defeat every plan.

Examples
--------
>>> from jpsd.world.examples import door
>>> d = distinctions(door())
>>> d.essential, d.free, d.complete
([3], [1, 2], True)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ..backends import Status, make_backend
from ..encode.encoding import LocalEncoding
from ..errors import TimeLimit, Undecided
from ..runtime.run import Deadline
from ..sensing.beliefs import GOAL, LOSE, OPEN, BeliefGraph, GraphTooLarge, bits
from ..sensing.checker import check, explain, suffices, winning_region
from ..sensing.covers import finest_cover
from ..sensing.local import LocalSets, order
from ..world.model import World, require_plain
from .lattice import shrink_by_cutting


@dataclass(kw_only=True)
class Distinctions:
    essential: list[int] = field(default_factory=list)
    free: list[int] = field(default_factory=list)
    why: dict[int, list[str]] = field(default_factory=dict)
    complete: bool = True
    hopeless: str = ""  # the finest sensor fails: why
    stats: dict[str, Any] = field(default_factory=dict)
    #: one reading for everything suffices: no distinction is needed, every merge is free
    one_reading: bool = False
    #: SPEC section 4 ("strong") or 11 ("almost-sure": over partitions only)
    semantics: str = "strong"

    def to_json(self, world: World) -> dict[str, Any]:
        ys = world.observations
        lab = lambda m: [ys[i] for i in bits(m)]  # noqa: E731
        return {
            "instance": world.name,
            "observations": list(ys),
            "essential": [lab(m) for m in self.essential],
            # a single observation merges nothing: only sets of two or more are merges
            "free": [lab(m) for m in self.free if m.bit_count() > 1],
            **({"one_reading_suffices": True} if self.one_reading else {}),
            "why": {"|".join(lab(k)): trail for k, trail in self.why.items()},
            "complete": self.complete,
            **({"hopeless": self.hopeless} if self.hopeless else {}),
            **({"semantics": self.semantics} if self.semantics != "strong" else {}),
            "stats": self.stats,
        }


def essential_distinctions(graph: BeliefGraph, ls: LocalSets) -> list[int]:
    """Minimal local sets that no sufficient sensor may merge."""
    out: list[int] = []
    bad: set[int] = set()
    for s in ls.sets:
        if s.bit_count() < 2:
            continue
        if any(s ^ (1 << i) in bad for i in bits(s)):
            bad.add(s)  # a superset of a fatal merge: fatal, not minimal
            continue
        if not suffices(graph, ls.down_closure([s])):
            bad.add(s)
            out.append(s)
    return list(order(out))


def free_merges(
    graph: BeliefGraph,
    ls: LocalSets,
    *,
    backend: str = "sat",
    deadline: Deadline | None = None,
) -> tuple[list[int], bool]:
    """(maximal local sets in every upper cover, complete?).

    S is not free iff some sufficient F makes F ∪ D(S) insufficient (grow F
    to an upper cover: it still cannot hold S). "Insufficient" is the
    existence of a *trap*: beliefs holding the initial one and no goal, where
    at an observation belief some reading of F ∪ D(S) stays inside and at an
    action belief every action does — the complement of the least fixpoint.
    So one SAT call per candidate S decides it, with ``within(r)`` (r ⊆ S)
    given as assumptions on one incremental solver.
    """
    from .grow import Grower

    enc = LocalEncoding(graph)
    within = _encode_trap(enc)
    be = make_backend(backend, enc)
    grower = Grower(graph, enc)
    free: set[int] = set(ls.singletons)
    outside: set[int] = set()  # sets some known upper cover lacks: never free
    complete = True
    try:
        for s in ls.sets:
            if s in outside or s.bit_count() < 2:
                continue
            if not all(s ^ (1 << i) in free for i in bits(s)):
                continue
            left = None if deadline is None else deadline.left()
            # WLOG F is an upper cover, so it holds every free set found so far:
            # assuming them prunes the search (the UNSAT answers are the hard ones)
            assume = [w if r & s == r else -w for r, w in within.items()]
            assume += [enc.mask_var[f] for f in free]
            st, true = be.solve(assume, left)
            if st is Status.UNKNOWN:
                complete = False
                break
            if st is Status.UNSAT:
                free.add(s)
            else:  # a witness: grown to an upper cover, it lacks s and maybe more
                upper = set(grower.grow(enc.cover_of_model(true)))
                outside.update(r for r in ls.sets if r not in upper)
    finally:
        be.close()
    maximal = [m for m in free if not any(m != o and m & o == m for o in free)]
    return list(order(maximal)), complete


def _encode_trap(enc: LocalEncoding) -> dict[int, int]:
    """Clauses: the cover plus the sets marked ``within`` has a trap at the initial belief.

    Returns the ``within(r)`` literal of every local set r.
    """
    g = enc.graph
    within = {r: enc.var(("within", r)) for r in enc.mask_var}
    trap = lambda b: enc.var(("trap", b))  # noqa: E731
    enc.add_clause([trap(g.initial)])
    for b in g.beliefs:
        if b.status == GOAL:
            enc.add_clause([-trap(b.id)])
        elif b.status != OPEN:
            continue  # a losing belief may always be in the trap
        elif b.is_obs:
            stay = []
            for r, t in b.readings.items():
                if g[t].status == GOAL:
                    continue
                z = enc.var(("stay", b.id, r))
                stay.append(z)
                enc.add_clause([-z, enc.mask_var[r], within[r]])
                if g[t].status == OPEN:
                    enc.add_clause([-z, trap(t)])
            enc.add_clause([-trap(b.id), *stay])
        else:
            for _acts, t in b.actions:
                if g[t].status != LOSE:
                    enc.add_clause([-trap(b.id), trap(t)])
    return within


def why_conflict(graph: BeliefGraph, local: Sequence[int], k: int) -> list[str]:
    """Why the upper cover ``local`` cannot also merge conflict ``k``: a trail.

    It follows the cover's own plan (which wins, so its rank falls at every
    step) through beliefs that merging ``k`` makes losing, until the belief
    where a reading showing ``k`` leads somewhere the goal cannot be forced,
    then the checker's trail from there.
    """
    ys = graph.labels_of
    fam = tuple(local)
    rank_f, choice_f = winning_region(graph, fam)
    rank_k, _ = winning_region(graph, (*fam, k))
    if rank_k[graph.initial] >= 0:
        raise RuntimeError("not a conflict: the cover still suffices with it")
    lines: list[str] = []
    b = graph.initial
    while True:
        node = graph[b]
        if node.is_obs:
            if k & ~node.ymask == 0 and rank_k[node.readings[k]] < 0:
                t = node.readings[k]
                lines.append(
                    f"at {graph.brief(b)}, a reading that shows {{{','.join(ys(k))}}} "
                    f"would lead to {graph.brief(t)}"
                )
                rest = explain(graph, (*fam, k), rank_k, start=t, numbered=False)
                return lines + rest.splitlines()
            s = next(
                s for s in sorted(node.readings) if s in set(fam) and rank_k[node.readings[s]] < 0
            )
            t = node.readings[s]
            lines.append(
                f"at {graph.brief(b)}, seeing {{{','.join(ys(s))}}} leads to {graph.brief(t)}"
            )
        else:
            acts, t = node.actions[choice_f[b]]
            lines.append(f"at {graph.brief(b)}, the plan does {'+'.join(acts)}")
        if rank_f[t] >= rank_f[b]:  # cannot happen: the cover's plan descends
            raise RuntimeError("plan does not descend")
        b = t


def distinctions(
    world: World,
    *,
    backend: str = "sat",
    time_limit: float | None = None,
    why_limit: int = 3,
    graph: BeliefGraph | None = None,
    engine: str = "auto",
    semantics: str = "strong",
) -> Distinctions:
    """Essential distinctions, free merges, and why the first upper covers' conflicts bite.

    ``engine="oracle"`` (chosen by ``"auto"`` when the all-sensors graph would
    be large) answers over partitions instead: see :func:`partition_distinctions`.
    """
    from .engine import Enumeration

    t0 = time.perf_counter()
    deadline = Deadline.within(time_limit)
    require_plain(world, "jpsd distinctions")
    if semantics != "strong" and (engine == "local" or graph is not None):
        raise ValueError("--semantics almost-sure runs on the oracle engine (partitions)")
    if graph is None:
        from .finest import choose_engine, finest_first

        finest = finest_first(world, time_limit=time_limit, semantics=semantics)
        if finest is not None and not finest.sufficient:  # nothing suffices: said at once
            stats = {
                "engine": "finest-sensor check",
                "beliefs": finest.beliefs,
                "local_sets": 0,
                "seconds": round(time.perf_counter() - t0, 4),
            }
            return Distinctions(hopeless=finest.reason, stats=stats, semantics=semantics)
        chosen = (
            "oracle"
            if semantics != "strong"
            else choose_engine(world, engine, finest, task="distinctions")
        )
        if chosen == "oracle":
            d = partition_distinctions(
                world, deadline=deadline, why_limit=why_limit, t0=t0, semantics=semantics
            )
            full = (1 << len(world.observations)) - 1
            d.one_reading = bool(full) and _one_reading(world, full, deadline, semantics)
            return d
    try:
        graph = graph or BeliefGraph(world, deadline=deadline.at)
    except TimeLimit as err:  # the all-sensors graph did not fit the time limit
        stats = {
            "engine": "local",
            "beliefs": 0,
            "local_sets": 0,
            "stopped_in": err.phase,
            "seconds": round(time.perf_counter() - t0, 4),
        }
        return Distinctions(complete=False, stats=stats)
    ls = LocalSets(graph)
    finest = check(graph, ls.singletons)
    stats: dict[str, Any] = {"beliefs": len(graph), "local_sets": len(ls)}
    if not finest.sufficient:
        stats["seconds"] = round(time.perf_counter() - t0, 4)
        return Distinctions(hopeless=finest.reason, stats=stats)
    essential = essential_distinctions(graph, ls)
    free, complete = free_merges(graph, ls, backend=backend, deadline=deadline)
    why: dict[int, list[str]] = {}
    left = deadline.left(at_least=0.01)
    run = Enumeration(world, graph=graph, backend=backend, limit=why_limit, time_limit=left)
    for item in run:
        for k in item.conflicts:
            if k not in why:
                why[k] = why_conflict(graph, item.local.local, k)
    stats["upper_covers_explained"] = len(run.covers)
    stats["seconds"] = round(time.perf_counter() - t0, 4)
    d = Distinctions(essential=essential, free=free, why=why, complete=complete, stats=stats)
    d.one_reading = bool(graph.full_y) and suffices(graph, (graph.full_y,))
    return d


def fatal_merges(
    graph: BeliefGraph,
    cover: Sequence[int],
    budget: int = 5000,
    deadline: Deadline | None = None,
) -> list[int]:
    """A minimal set of the cover's merges that together defeat every plan.

    A merge is a set of two or more observations some reading shows together;
    the answer's merges, with every other observation its own reading, still
    fail, and undoing any one of them (keeping its smaller subsets) no longer
    does. Empty if the cover suffices or if even the finest sensor fails.

    Decided by the lazy oracle (SPEC section 10), so ``graph`` may be the
    cover's own lazily built graph: the oracle's trap names the merged readings
    the failure uses, and each trial that still fails hands over its own
    trap, so the merges only shrink. Beliefs won under a cover stay won under
    every trial below it. Past ``budget`` oracle calls the merges found so far
    are returned: still fatal together, not proved minimal; so are they past
    ``deadline`` (if the first two checks finished).
    """
    from ..sensing.oracle import Oracle

    oracle = Oracle(graph.world, graph.dyn)
    oracle.deadline = None if deadline is None else deadline.at
    singles = list(finest_cover(len(graph.world.observations))) or [1]
    try:
        v = oracle.decide([*cover, *singles])
        if v.sufficient or not oracle.decide(singles).sufficient:
            return []
    except TimeLimit:  # not even a first fatal set: nothing to say
        return []
    won = set(v.win)
    tops = _maximal(v.trap or ())
    calls = 0

    def fails(trial: list[int]) -> bool:
        nonlocal tops, won, calls
        calls += 1
        try:
            t = oracle.decide([*trial, *singles], assume_win=won)
        except TimeLimit:  # Undecided too: unknown, so the merges found so far stand
            calls = budget
            return False
        if t.sufficient:
            return False
        won |= t.win
        tops = _maximal(t.trap) if t.trap is not None else trial
        return True

    # each merge cut one observation at a time (a large merge, one reading for
    # everything, would otherwise be undone into all its subsets at once), then each
    # undone whole (keeping its smaller subsets) while the rest still fails
    def undo(core: list[int], m: int) -> list[int]:
        below = [m ^ (1 << y) for y in bits(m)] if m.bit_count() > 2 else []
        return _maximal([*(o for o in core if o != m), *below])

    def still_fails(trial: list[int]) -> list[int] | None:
        return tops if calls < budget and fails(_maximal(trial)) else None

    tops = shrink_by_cutting(tops, still_fails, without=undo)
    return list(order(tops))


def _maximal(sets) -> list[int]:
    """The sets of two or more observations that lie in no other, in output order."""
    many = {s for s in sets if s.bit_count() > 1}
    return list(order(m for m in many if not any(m != o and m & o == m for o in many)))


#: seconds the oracle engine spends listing coarsest partitions for free merges, without a
#: time limit of the caller's (there may be thousands of them)
FREE_BUDGET = 30.0


def _one_reading(
    world: World, full: int, deadline: Deadline | None = None, semantics: str = "strong"
) -> bool:
    """Does the sensor with one reading for everything suffice? (lazily; a blind robot's
    beliefs can be many, so at most a second, and past the caller's deadline it is not said)"""
    from ..sensing.oracle import Oracle

    oracle = Oracle(world, semantics=semantics)
    oracle.deadline = (deadline or Deadline()).sooner(1.0).at
    try:
        return oracle.decide([full]).sufficient
    except (TimeLimit, Undecided):  # MemoryLimit included: unknown, so not said
        return False


def partition_distinctions(
    world: World,
    *,
    deadline: Deadline | None = None,
    why_limit: int = 3,
    t0: float | None = None,
    semantics: str = "strong",
) -> Distinctions:
    """Distinctions on the oracle engine (SPEC section 10), at any size.

    Under ``semantics="almost-sure"`` (SPEC section 11) refining a partition
    stays monotone, so an essential pair is one every sufficient *partition*
    tells apart (noisy covers are not monotone there, so nothing is said of them).

    essential
        The pairs {a, b} whose merge alone (every other observation its own
        reading) fails. Every sufficient sensor, partition or not, tells a
        from b: a reading showing both is coarser than that merge. A pair
        that no observation belief of the finest sensor's plan sees together
        leaves that plan winning, so it is never tried. Larger essential sets
        (a triple whose pairs are all harmless) are not searched here.
    free
        The blocks of the partition every coarsest sufficient partition
        refines into: the merges they all make. Found by listing them all;
        when the time limit stops that first, ``complete`` is False and no
        free merge is claimed. Without a time limit that listing gets
        :data:`FREE_BUDGET` seconds.
    why
        For up to ``why_limit`` essential pairs, the checker's trail on the
        merged sensor's own graph.
    """
    from ..sensing.certify import certified_check
    from ..sensing.oracle import Oracle
    from .coarsest import CoarsestPartitions

    t0 = time.perf_counter() if t0 is None else t0
    deadline = deadline or Deadline()
    n = len(world.observations)
    oracle = Oracle(world, semantics=semantics)
    oracle.deadline = deadline.at  # one sensor's check stops inside, too
    finest = list(finest_cover(n))
    essential: list[int] = []
    complete = True
    stopped = ""
    try:
        v = oracle.decide(finest)
        plan = v.plan_masks  # None (almost-sure, or no certificate): every pair is tried
        for a in range(n):
            for b in range(a + 1, n):
                pair = 1 << a | 1 << b
                if plan is not None and not any(m & pair == pair for m in plan):
                    continue  # the finest plan never sees a with b: merging them keeps it
                merged = [pair, *(m for m in finest if not m & pair)]
                if not oracle.decide(merged, assume_lose=v.lose).sufficient:
                    essential.append(pair)
    except TimeLimit as err:  # MemoryLimit too: the pairs found so far stand, the rest unknown
        complete, stopped = False, err.reason
    except Undecided:  # one check passed --max-beliefs: the rest is unknown
        complete, stopped = False, "belief bound"
    except KeyboardInterrupt:
        from ..runtime.interrupts import memory_hit

        if not memory_hit():
            raise
        complete, stopped = False, "memory"
    why: dict[int, list[str]] = {}
    for pair in essential[:why_limit]:
        merged = tuple([pair, *(m for m in finest if not m & pair)])
        try:
            res = certified_check(
                world, merged, deadline.at, oracle.dyn, expect=False, semantics=semantics
            )[0]
        except (TimeLimit, GraphTooLarge, Undecided):
            break
        why[pair] = res.reason.splitlines()
    free: list[int] = []
    partitions = calls = 0
    if complete:
        left = FREE_BUDGET if deadline.at is None else deadline.left(at_least=0.01)
        run = CoarsestPartitions(world, time_limit=left, semantics=semantics)
        together: set[tuple[int, int]] | None = None
        for item in run:
            partitions += 1
            ids = {y: i for i, m in enumerate(item.cover) for y in bits(m)}
            pairs = {(x, y) for x in range(n) for y in range(x + 1, n) if ids[x] == ids[y]}
            together = pairs if together is None else together & pairs
        complete = run.complete
        stopped = "" if complete else run.stop_reason
        calls = run.stats.get("oracle_calls", 0)
        if complete and together:
            from ..encode.partitions import blocks_of_pairs

            free = [m for m in blocks_of_pairs(n, sorted(together)) if m.bit_count() > 1]
    stats = {
        "engine": "oracle (partitions)",
        "beliefs": oracle.most_beliefs,
        "local_sets": 0,
        "oracle_calls": oracle.calls + calls,
        "coarsest_partitions": partitions,
        "seconds": round(time.perf_counter() - t0, 4),
    }
    if stopped:
        stats["stopped_by"] = stopped
    return Distinctions(
        essential=list(order(essential)),
        free=list(order(free)),
        why=why,
        complete=complete,
        stats=stats,
        semantics=semantics,
    )
