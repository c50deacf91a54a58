"""The lattice algorithms (jpsd.search.lattice) against brute force, on monotone
predicates over small sets: a set "fails" when it holds one of a few hidden cores."""

from itertools import combinations

from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.backends import Status
from jpsd.search.lattice import (
    build_up,
    cheapest_hitting_set,
    coarsen_unchecked,
    grow_greedy,
    shrink_by_cutting,
    shrink_by_deletion,
    shrink_quickxplain,
)

_cores = st.lists(st.frozensets(st.integers(0, 7), min_size=1, max_size=3), min_size=1, max_size=4)


def _failing(cores):
    return lambda s: any(c <= set(s) for c in cores)


@settings(max_examples=300)
@given(_cores, st.booleans())
def test_shrink_by_deletion_gives_a_minimal_failing_subset(cores, hand_back_smaller):
    """The result fails and every element is needed; with ``fails`` handing back a
    smaller failing core (a trap), the same holds."""
    fails_set = _failing(cores)
    start = sorted(set().union(*cores) | {0, 5})
    calls = []

    def fails(trial):
        calls.append(trial)
        if not fails_set(trial):
            return None
        if hand_back_smaller:
            return sorted(next(c for c in cores if c <= set(trial)))
        return trial

    core = shrink_by_deletion(start, fails)
    assert fails_set(core)
    assert all(not fails_set([x for x in core if x != y]) for y in core)
    assert len(calls) <= len(start)  # each element tried once at most


@settings(max_examples=300)
@given(_cores, st.integers(0, 3))
def test_quickxplain_gives_a_minimal_failing_subset_in_few_checks(cores, unknown):
    """The result fails and every element is needed, in at most about 2k log2(n/k) + 2k
    checks for a core of k among n; a ``fails`` that cannot decide some trials (None for
    the first ``unknown`` failing ones) still gives a failing subset."""
    import math

    fails_set = _failing(cores)
    start = sorted(set().union(*cores) | {0, 5})
    calls, left = [], [unknown]

    def fails(trial):
        calls.append(trial)
        if not fails_set(trial):
            return None
        if left[0]:
            left[0] -= 1
            return None  # undecided: read as "holds"
        return trial

    core = shrink_quickxplain(start, fails)
    assert fails_set(core) and set(core) <= set(start)
    if not unknown:
        assert all(not fails_set([x for x in core if x != y]) for y in core)
        k, n = len(core), len(start)
        assert len(calls) <= 2 * k * math.log2(max(n / k, 2)) + 2 * k + 1


_masks = st.lists(st.integers(1, 255), min_size=1, max_size=4)


@settings(max_examples=300)
@given(_masks, st.booleans())
def test_cutting_gives_small_sets_that_still_fail(cores, hand_back_smaller):
    """A family of sets "fails" when some set holds one of the hidden cores (bitmasks).
    From the family of the cores' unions, the result fails, no set of it can lose an
    element (keeping two) or go without it failing no more."""

    def holds_core(family):
        return any(any(c & m == c for m in family) for c in cores)

    def fails(trial):
        if not holds_core(trial):
            return None
        if hand_back_smaller:
            return sorted({next(m for m in trial if any(c & m == c for c in cores))})
        return trial

    start = [m | 0b1 for m in cores] + [0b11]
    out = shrink_by_cutting(start, fails)
    assert holds_core(out)
    for m in out:
        rest = [o for o in out if o != m]
        assert not holds_core(rest)
        for y in range(8):
            if m >> y & 1 and (m & ~(1 << y)).bit_count() >= 2:
                assert not holds_core([*rest, m & ~(1 << y)])


@settings(max_examples=300)
@given(_cores)
def test_grow_greedy_gives_a_maximal_point(cores):
    """Growing the empty set by single elements while it does not fail: a maximal
    non-failing set (no element can join)."""
    fails = _failing(cores)

    def join(point, x):
        bigger = point | {x}
        return None if fails(bigger) else bigger

    if fails(set()):
        return
    top = grow_greedy(frozenset(), range(8), join)
    assert not fails(top)
    assert all(fails(top | {x}) for x in range(8) if x not in top)


@settings(max_examples=200)
@given(_cores, st.lists(st.integers(1, 5), min_size=8, max_size=8))
def test_cheapest_hitting_set_finds_the_cheapest_sufficient_point(cores, cost):
    """A point is sufficient when it meets every core (hits them all); the loop proposes
    the cheapest point that hits every core learnt so far, learns a missed core from each
    failure, and ends at the true optimum (brute force over all 2^8 points)."""
    learnt: list[frozenset[int]] = []

    def price(p):
        return sum(cost[x] for x in p)

    every = [frozenset(c) for r in range(9) for c in combinations(range(8), r)]

    def cheapest():
        ok = [p for p in every if all(p & c for c in learnt)]
        if not ok:
            return Status.UNSAT, None
        return Status.SAT, min(ok, key=lambda p: (price(p), sorted(p)))

    class Verdict:
        def __init__(self, point):
            self.sufficient = all(point & c for c in cores)
            self.missed = next((c for c in cores if not point & c), None)

    def learn(point, verdict):
        learnt.append(verdict.missed)
        return True

    st_, point, verdict = cheapest_hitting_set(cheapest, Verdict, learn)
    best = min(price(p) for p in every if all(p & c for c in cores))
    assert st_ is Status.SAT and verdict.sufficient and price(point) == best


@settings(max_examples=300)
@given(_cores, st.sets(st.integers(0, 9), max_size=10))
def test_build_up_answers_every_piece_its_trials_are_blamed_for(traps, pool):
    """A trial suffices when it holds an element of every hidden trap, and a failing one
    is blamed for the traps it misses: the result suffices and each element answered a
    piece of the blame it joined under; None only where a trap has no element in the pool."""
    order = sorted(pool)
    blamed = []

    def blame(trial):
        missed = [t for t in traps if not t & set(trial)]
        blamed.append(missed)
        return missed or None

    got = build_up(order, blame, lambda e, piece: e in piece)
    if got is None:
        assert any(not t & pool for t in traps)
        return
    assert all(t & set(got) for t in traps)
    assert len(set(got)) == len(got)
    for i, e in enumerate(got):
        assert any(e in piece for piece in blamed[i])


_needs = st.lists(
    st.tuples(st.frozensets(st.integers(0, 7), min_size=1), st.integers(1, 6)), max_size=4
)


@settings(max_examples=300)
@given(
    _needs,
    st.sets(st.integers(0, 7)),
)
def test_coarsen_unchecked_stops_where_every_drop_and_join_is_refused(needs, skip):
    """Constraints 0..7 held strong (worth 2) or joined to weak (x + 100, worth 1); a point
    is refused where some hidden group of constraints is worth less than it needs (the
    coarser, the more refused: monotone). From the finest point, the result is not
    refused, and every drop or join of a constraint not skipped is."""

    def worth(point, group):
        return sum(2 if x in group else 1 if x >= 100 and x - 100 in group else 0 for x in point)

    def refuted(point):
        return any(worth(point, g) < need for g, need in needs)

    def join(now, c):
        rest = tuple(k for k in now if k != c)
        return (*rest, c + 100) if c < 100 else rest

    start = tuple(range(8))
    if refuted(start):
        return
    got = coarsen_unchecked(start, refuted, join, skip)
    assert not refuted(got)
    for c in got:
        if c in skip:
            continue
        assert refuted(tuple(k for k in got if k != c)), (got, c)
        assert refuted(join(got, c)), (got, c)
