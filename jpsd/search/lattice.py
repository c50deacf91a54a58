"""The lattice algorithms, each written once as a plain function over callables.

Every search of :mod:`jpsd.search` walks a lattice of sensors on which
sufficiency is monotone (SPEC section 10): refining a sufficient sensor keeps
it sufficient, coarsening a failing one keeps it failing. Partitions ordered by
merges, part sets ordered by omission and the cover merges of a failing sensor
are such lattices, and three algorithms serve them all:

:func:`shrink_by_deletion`
    A minimal failing core: drop each element once; one that the rest cannot
    fail without is needed, and stays needed as the core shrinks (monotone).
:func:`shrink_quickxplain`
    The same core by QuickXplain (Junker, 2004): halves of the core are kept or
    dropped whole, so a core of k among n elements costs about 2k log(n/k) checks
    where deletion costs n. It cannot use a smaller core handed back by ``fails`` (a
    trap), which deletion jumps to: on ``design``'s parts (``scripts/bench_design.py``)
    it made 86 / 170 / 210 oracle calls where deletion made 78 / 159 / 184, so the
    searches shrink by deletion and this one is there to compose.
:func:`shrink_by_cutting`
    A core of sets made small first: each set is cut one element at a time while
    the core still fails, then whole sets are deleted (a core of one big set would
    block little: every smaller set would be tried one by one).
:func:`grow_greedy`
    A maximal sufficient point: try each move once, keep the ones that hold; a
    move that fails at a point fails at every larger one (monotone), so one
    pass over a fixed list of moves gives a maximal point.
:func:`build_up`
    A sufficient set of elements built up from none, each failing trial's *blame* (the
    pieces its failure names, such as a trap's readings) choosing the element that
    answers most of it: a trial too weak fails cheaply, where deleting elements from a
    sufficient set proves each smaller one sufficient again.
:func:`coarsen_unchecked`
    A point moved up, with no check, by every drop or join that a refusal (known cores)
    allows: from the result each one is refused.
:func:`cheapest_hitting_set`
    The implicit-hitting-set loop: propose the cheapest point that holds no
    core found so far, check it, and either accept it (it is optimal) or learn
    its core.

None of them keeps a clock: ``tick`` is called before each oracle call, and
raises :class:`~jpsd.errors.TimeLimit` when the run's deadline has passed.

>>> fails = lambda trial: trial if {1, 3} <= set(trial) else None  # {1, 3} is fatal
>>> shrink_by_deletion([0, 1, 2, 3], fails)
[1, 3]
>>> shrink_quickxplain([0, 1, 2, 3], fails)
[1, 3]
>>> shrink_by_cutting([0b0111, 0b1000], lambda t: t if any(m & 0b11 == 0b11 for m in t) else None)
[3]
>>> holds = lambda point, c: point | {c} if sum(point | {c}) <= 5 else None
>>> sorted(grow_greedy(set(), [4, 3, 1, 2], holds))
[1, 4]
>>> blame = lambda trial: None if {2, 3} <= set(trial) else [{2, 3} - set(trial)]
>>> build_up([1, 2, 3, 4], blame, lambda e, piece: e in piece)
[2, 3]
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence
from typing import Any, TypeVar

from ..backends import Status

P = TypeVar("P")
T = TypeVar("T", bound=Hashable)


def _no_tick() -> None:
    return None


def shrink_by_deletion(
    core: Sequence[T],
    fails: Callable[[list[T]], Sequence[T] | None],
    *,
    without: Callable[[list[T], T], list[T]] | None = None,
    tick: Callable[[], None] = _no_tick,
) -> list[T]:
    """A minimal failing subset of ``core``, by deletion, each element tried once.

    ``fails(trial)`` decides ``core`` with one element left out (``without``
    builds that trial; the default drops the element): ``None`` when the trial
    holds, so the element is needed; else the failing core it found, which must
    be no larger than ``trial`` (``trial`` itself when nothing smaller is known).
    A ``fails`` that cannot decide returns ``None``: the element is kept, and the
    core still fails, unproved minimal.
    """
    out = list(core)
    needed: set[T] = set()
    while True:
        cand = next((x for x in out if x not in needed), None)
        if cand is None:
            return out
        tick()
        trial = without(out, cand) if without is not None else [x for x in out if x != cand]
        smaller = fails(trial)
        if smaller is None:
            needed.add(cand)  # given the rest; with fewer of the rest it is needed still
        else:
            out = list(smaller)


def shrink_quickxplain(
    core: Sequence[T],
    fails: Callable[[list[T]], Sequence[T] | None],
    *,
    tick: Callable[[], None] = _no_tick,
) -> list[T]:
    """A minimal failing subset of ``core`` by QuickXplain: ``fails`` as for
    :func:`shrink_by_deletion` (only whether it fails is read here).

    A ``fails`` that cannot decide (``None`` for a trial that does fail) can make the
    halves disagree; the answer is then re-checked and, if it does not fail, ``core``
    itself is returned (it fails, unproved minimal)."""

    def failing(trial: list[T]) -> bool:
        tick()
        return fails(trial) is not None

    def qx(background: list[T], changed: bool, items: list[T]) -> list[T]:
        if changed and failing(background):
            return []
        if len(items) == 1:
            return items
        half = len(items) // 2
        first, second = items[:half], items[half:]
        d2 = qx(background + first, bool(first), second)
        d1 = qx(background + d2, bool(d2), first)
        return d1 + d2

    items = list(core)
    if not items:
        return items
    out = qx([], False, items)
    if len(out) < len(items) and not failing(out):
        return items
    return out


def shrink_by_cutting(
    core: Sequence[int],
    fails: Callable[[list[int]], Sequence[int] | None],
    *,
    smallest: int = 2,
    without: Callable[[list[int], int], list[int]] | None = None,
    tick: Callable[[], None] = _no_tick,
) -> list[int]:
    """A failing core of sets (bitmasks), each cut down, then minimal by deletion.

    Each set loses one element at a time, while the core still fails and the set keeps
    ``smallest`` elements; a ``fails`` that answers with a core smaller in total size
    than its trial restarts the cutting from that core. Then
    :func:`shrink_by_deletion` drops whole sets (``without`` as there)."""

    def size(c: Sequence[int]) -> int:
        return sum(m.bit_count() for m in c)

    out = list(core)
    i = 0
    while i < len(out):
        r = out[i]
        rest = r
        while rest:
            y = rest & -rest
            rest ^= y
            smaller = r & ~y
            if smaller.bit_count() < smallest or r not in out:
                continue
            tick()
            trial = [smaller if c == r else c for c in out]
            got = fails(trial)
            if got is None:
                continue
            if size(got) < size(trial):
                out = list(got)  # the trial's own core, smaller still: cut it from the start
                i = -1
                break
            out, r = trial, smaller
        i += 1
    return shrink_by_deletion(sorted(set(out)), fails, without=without, tick=tick)


def grow_greedy(
    point: P,
    moves: Iterable[Any],
    join: Callable[[P, Any], P | None],
    *,
    tick: Callable[[], None] = _no_tick,
) -> P:
    """``point`` grown by every move of ``moves`` that keeps it sufficient, in order.

    ``join(point, move)`` returns the larger point if it still suffices, else
    ``None``. ``moves`` may be a generator that reads the current point (through
    its own closure) to offer moves that only exist after earlier ones.
    """
    for move in moves:
        tick()
        bigger = join(point, move)
        if bigger is not None:
            point = bigger
    return point


def build_up(
    pool: Sequence[T],
    blame: Callable[[list[T]], Sequence[Any] | None],
    answers: Callable[[T, Any], bool],
    *,
    prefer: Callable[[T], Any] = lambda e: 0,
    tick: Callable[[], None] = _no_tick,
) -> list[T] | None:
    """A sufficient list of elements of ``pool``, in the order they joined (None: a
    failure named nothing the pool answers, or ``blame`` named nothing).

    ``blame(trial)`` is None if ``trial`` suffices, else the pieces its failure names;
    ``answers(e, piece)``: adding ``e`` answers ``piece``. The element answering most
    pieces joins (ties: the largest ``prefer``, then pool order). Not minimal: a caller
    that needs that shrinks or grows the result."""
    chosen: list[T] = []
    while True:
        tick()
        pieces = blame(list(chosen))
        if pieces is None:
            return chosen
        taken = set(chosen)
        score = {e: sum(1 for p in pieces if answers(e, p)) for e in pool if e not in taken}
        best = max(score, key=lambda e: (score[e], prefer(e)), default=None)
        if best is None or not score[best]:
            return None
        chosen.append(best)


def coarsen_unchecked(
    start: Sequence[T],
    refuted: Callable[[Sequence[T]], bool],
    join: Callable[[tuple[T, ...], T], tuple[T, ...]],
    skip: Iterable[T] = (),
    *,
    tick: Callable[[], None] = _no_tick,
) -> tuple[T, ...]:
    """``start`` (a point by its constraints, e.g. a family's conflicts) coarsened with
    no check: each constraint dropped, else replaced by ``join(point, c)``, while
    ``refuted`` says no. Each refusal stands for every coarser point too (monotone), so
    from the result every drop and join is refused. ``skip``: constraints left as they
    are."""
    now = tuple(start)
    has = set(now)
    left = set(skip)
    queue = [c for c in now if c not in left]
    while queue:
        tick()
        c = queue.pop()
        if c not in has:
            continue
        trial = tuple(k for k in now if k != c)
        if refuted(trial):
            trial = join(now, c)
            if refuted(trial):
                continue
            queue.extend(k for k in trial if k not in has)
        now, has = trial, set(trial)
    return now


def cheapest_hitting_set(
    cheapest: Callable[[], tuple[Status, P | None]],
    check: Callable[[P], Any],
    learn: Callable[[P, Any], bool],
    *,
    tick: Callable[[], None] = _no_tick,
) -> tuple[Status, P | None, Any]:
    """The implicit-hitting-set loop: the cheapest point outside every core, checked.

    ``cheapest()`` proposes the cheapest point that holds no core learned so far
    (UNSAT: none is left; UNKNOWN: the solver ran out of time). ``check(point)``
    returns a verdict with ``sufficient`` (``None``: undecided). ``learn(point,
    verdict)`` records a failing point's core, or skips an undecided point, and
    returns False if nothing is left to propose. Returns the status and, on SAT,
    the optimal point and its verdict: every cheaper point holds a core.
    """
    while True:
        st, point = cheapest()
        if st is not Status.SAT:
            return st, None, None
        tick()
        verdict = check(point)  # type: ignore[arg-type]
        if verdict.sufficient:
            return Status.SAT, point, verdict
        if not learn(point, verdict):  # type: ignore[arg-type]
            return Status.UNSAT, None, None
