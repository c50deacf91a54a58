"""The map solver's half of the lattice searches (jpsd.search.mapsolver), on its own and
under each setting that subclasses it: seeds read from models, blocking to an empty map,
cores kept once, undecided checks counted, the solver closed with its call count."""

import pytest

from jpsd.backends import Status
from jpsd.search.coarsest import PartitionSearch
from jpsd.search.lazycovers import LazyUpperCovers
from jpsd.search.mapsolver import MapSolver
from jpsd.world.examples import door


class Bits(MapSolver):
    """A toy lattice: subsets of three items, a point the items a model sets true."""

    def __init__(self, backend: str = "sat") -> None:
        super().__init__()
        self.x = [self.formula.var(("x", i)) for i in range(3)]
        self.formula.user_vars = list(self.x)
        self.open_map(backend)

    def point(self, true):
        return tuple(i for i, v in enumerate(self.x) if v in true)

    def block_up(self, core) -> bool:
        return self.add([-self.x[i] for i in core])


@pytest.mark.parametrize("backend", ["sat", "cpsat"])
def test_seeds_come_from_models_until_the_blocks_empty_the_map(backend):
    m = Bits(backend)
    seen = set()
    while True:
        st, point = m.next_seed(None)
        if st is Status.UNSAT:
            break
        assert st is Status.SAT and point not in seen
        seen.add(point)
        # not this point again: some item flips
        assert m.add([-m.x[i] if i in point else m.x[i] for i in range(3)])
    assert len(seen) == 8  # every subset once, then the map is empty
    assert m.add([]) is False  # an empty clause: nothing is left
    m.close()
    assert m.stats["solver_calls"] == 9


def test_a_core_is_kept_once_and_blocked_when_asked():
    m = Bits()
    assert m.keep_core([0, 1], block=True) and not m.keep_core((0, 1), block=True)
    assert m.cores == [(0, 1)]
    while True:  # no model sets both 0 and 1 any more
        st, point = m.next_seed(None)
        if st is Status.UNSAT:
            break
        assert not {0, 1} <= set(point)
        m.add([-m.x[i] if i in point else m.x[i] for i in range(3)])
    m.undecided("growth")
    m.undecided("growth")
    m.undecided("seeds")
    assert m.stats["undecided"] == {"growth": 2, "seeds": 1}
    m.close()


@pytest.mark.parametrize("setting", [PartitionSearch, LazyUpperCovers])
def test_the_settings_share_the_base(setting):
    s = setting(door())
    assert isinstance(s, MapSolver)
    st, point = s.next_seed(None)
    assert st is Status.SAT
    s.block_down(point)  # the loop's own step, through the base's add
    assert s.keep_core((1,)) and s.cores == [(1,)]
    s.close()
    assert s.stats["solver_calls"] >= 1
