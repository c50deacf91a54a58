"""The growth's proof table (jpsd.search.proofs): what a change of conflicts leaves of a
family's proofs still holds under the new family, and what it replays reads the same
readings; checked against a fresh search from each kept belief."""

from itertools import combinations

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from jpsd.search.proofs import Proofs
from jpsd.sensing.adversary import Win, adversary_search
from jpsd.sensing.beliefs import GOAL
from jpsd.sensing.families import ConflictFamily
from jpsd.sensing.oracle import Oracle
from jpsd.world.generators import global_localisation
from jpsd.world.model import world_from_dict

_WORLDS = {}


def _world(seed):
    if seed not in _WORLDS:
        _WORLDS[seed] = world_from_dict(global_localisation(8, seed=seed, width=4, height=3))
    return _WORLDS[seed]


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 7), st.data())
def test_the_proofs_a_change_leaves_still_hold(seed, data):
    world = _world(seed)
    n = len(world.observations)
    full = (1 << n) - 1
    pairs = [1 << a | 1 << b for a, b in combinations(range(n), 2)]
    left_out = data.draw(st.sets(st.sampled_from(pairs), max_size=4))
    before = sorted(set(pairs) - left_out)
    oracle = Oracle(world)
    v = oracle.decide(ConflictFamily(before, full))
    assume(v.sufficient)
    # mostly coarser (conflicts dropped: where proofs break), a few added
    drop_some = data.draw(st.sets(st.sampled_from(before), min_size=1, max_size=10))
    add_some = data.draw(st.sets(st.sampled_from(pairs), max_size=2))
    after = sorted((set(before) - drop_some) | add_some)
    proofs = Proofs(oracle.dyn, v.proved())
    drop, replay = proofs.broken(before, after)
    kept = proofs.rests.keys() - drop
    dyn, fam = oracle.dyn, ConflictFamily(after, full)
    for m in kept:  # each kept proof's belief wins under the new family too
        assert isinstance(adversary_search(dyn, ConflictFamily(after, full), 10**6, root=m), Win)
        # and rests on kept proofs and goals only (the table's invariant)
        assert all(t in kept or dyn.classify(t)[0] == GOAL for t in proofs.rests[m])
    for m, rests in replay.items():  # a replayed belief reads the same readings
        assert m in drop
        got = {dyn.after(m, s) for s in fam.every(dyn.ymask(m))}
        assert got == set(rests)
    # and assuming what is kept changes no verdict
    plain = Oracle(world).decide(ConflictFamily(after, full)).sufficient
    assert Oracle(world).decide(ConflictFamily(after, full), assume_win=kept).sufficient == plain
