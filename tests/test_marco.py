"""The lattice loop (jpsd.search.marco) on a lattice of its own: subsets of a few items,
sufficient where they hold no core. MARCO's answers against brute force, with undecided
points skipped, a limit, and a map that runs out of time."""

from itertools import combinations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.backends import Status
from jpsd.runtime.run import Stop
from jpsd.search.lattice import grow_greedy, shrink_by_deletion
from jpsd.search.mapsolver import MapSolver
from jpsd.search.marco import LatticeLoop


class _Verdict:
    def __init__(self, sufficient):
        self.sufficient = sufficient


class Avoid(MapSolver):
    """Points: subsets of ``n`` items; a point suffices when it holds no core (so every
    point below a sufficient one suffices: the monotonicity MARCO rests on). Points in
    ``unknown`` are undecided (the belief bound)."""

    def __init__(self, n, cores, unknown=(), backend="sat"):
        super().__init__()
        self.n, self.bad, self.unknown = n, [frozenset(c) for c in cores], set(unknown)
        self.x = [self.formula.var(("in", i)) for i in range(n)]
        self.formula.user_vars = list(self.x)
        self.open_map(backend)
        self.checks = 0

    def point(self, true):
        return tuple(i for i, v in enumerate(self.x) if v in true)

    def holds(self, p) -> bool:
        return not any(c <= set(p) for c in self.bad)

    def check(self, p):
        self.checks += 1
        return _Verdict(None if tuple(p) in self.unknown else self.holds(p))

    def grow(self, p, verdict):
        def join(q, i):
            bigger = tuple(sorted((*q, i)))
            return bigger if self.holds(bigger) else None

        return grow_greedy(tuple(p), [i for i in range(self.n) if i not in p], join), verdict

    def shrink(self, p, verdict):
        return tuple(shrink_by_deletion(list(p), lambda t: None if self.holds(t) else t))

    def block_down(self, p):
        return self.add([self.x[i] for i in range(self.n) if i not in p])

    def block_up(self, core):
        return self.add([-self.x[i] for i in core])

    def block_point(self, p):
        return self.add([-self.x[i] if i in p else self.x[i] for i in range(self.n)])


def _maximal(n, cores):
    ok = [
        frozenset(p)
        for r in range(n + 1)
        for p in combinations(range(n), r)
        if not any(set(c) <= set(p) for c in cores)
    ]
    return {p for p in ok if not any(p < q for q in ok)}


_cores = st.lists(st.sets(st.integers(0, 5), min_size=1, max_size=3), max_size=6)


@settings(max_examples=150, deadline=None)
@given(_cores, st.sampled_from(["sat", "cpsat"]))
def test_marco_finds_every_maximal_point_once(cores, backend):
    run = LatticeLoop(Avoid(6, cores, backend=backend))
    got = [frozenset(f.point) for f in run]
    assert run.stop is Stop.COMPLETE and run.complete
    assert len(got) == len(set(got))
    assert set(got) == _maximal(6, cores)


def test_an_undecided_point_is_skipped_alone_and_the_run_says_so():
    """A point the oracle cannot decide is blocked by itself: what is found stands, but
    the list is not proved complete (the belief bound)."""
    s = Avoid(3, [{0, 1}], unknown=[(0, 2), (1, 2)])
    s.stats["undecided"] = {}
    run = LatticeLoop(s)
    got = {frozenset(f.point) for f in run}
    assert got <= _maximal(3, [{0, 1}])
    s2 = Avoid(3, [{0, 1}], unknown=[(0, 2), (1, 2)])
    s2.stats["undecided"] = {"check": 1}
    run2 = LatticeLoop(s2)
    list(run2)
    assert run2.stop is Stop.BELIEFS and not run2.complete


def test_a_limit_stops_after_that_many():
    run = LatticeLoop(Avoid(5, [{0, 1}, {2, 3}]), limit=2)
    got = list(run)
    assert len(got) == 2 and run.stop is Stop.LIMIT
    assert {frozenset(f.point) for f in got} <= _maximal(5, [{0, 1}, {2, 3}])


def test_a_map_solver_out_of_time_stops_the_run_as_a_time_limit():
    s = Avoid(4, [{0, 1}])
    s.next_seed = lambda left: (Status.UNKNOWN, ())
    run = LatticeLoop(s)
    assert list(run) == [] and run.stop is Stop.TIME
    assert "seconds" in run.stats


def test_a_loop_runs_once():
    run = LatticeLoop(Avoid(2, []))
    list(run)
    with pytest.raises(RuntimeError):
        list(run)
