"""A family read belief by belief (jpsd.sensing.families): its readings against brute
force, and its verdicts against the same sensor listed as an explicit cover."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_adversary import recheck

from jpsd.sensing import adversary as adversary_mod
from jpsd.sensing import families
from jpsd.sensing import oracle as oracle_mod
from jpsd.sensing.adversary import Trap, Win, adversary_search
from jpsd.sensing.exhaustive import decide_exhaustive
from jpsd.sensing.families import ConflictFamily, iter_maximal, maximal_sets
from jpsd.sensing.oracle import Oracle
from jpsd.world.generators import global_localisation
from jpsd.world.model import world_from_dict

_conflicts = st.lists(st.integers(1, 127).filter(lambda k: k.bit_count() >= 2), max_size=9)


def brute(conflicts, within):
    free = [g for g in range(1, within + 1) if not g & ~within]
    free = [g for g in free if not any(not k & ~g for k in conflicts)]
    return {g for g in free if not any(h != g and not g & ~h for h in free)}


@settings(max_examples=300)
@given(_conflicts, st.integers(1, 127), st.integers(1, 4))
def test_readings_are_the_largest_subsets_holding_no_conflict(conflicts, within, first):
    """At any Y(B), listed at once or a few first and the rest lazily: every maximal
    conflict-free subset of Y(B), each once."""
    want = brute(conflicts, within)
    for listed in (0, 64):  # transversals inside Y(B); or read off the readings over Y
        with pytest.MonkeyPatch.context() as m:
            m.setattr(families, "LISTED", listed)
            head, rest = ConflictFamily(conflicts, 127).readings(within, first)
        got = head + (list(rest) if rest is not None else [])
        assert len(got) == len(set(got)) and set(got) == want
    assert set(iter_maximal(conflicts, within)) == want


def test_too_many_readings_to_list():
    pairs = [0b11 << 2 * i for i in range(13)]  # 13 disjoint pairs: 2^13 readings
    with pytest.raises(Exception, match="more than 4096 readings"):
        maximal_sets(pairs, (1 << 26) - 1)
    head, rest = ConflictFamily(pairs, (1 << 26) - 1).readings((1 << 26) - 1, 5)
    assert len(head) == 5 and rest is not None  # lazily, none past the ones asked for


def test_a_shared_memo_gives_the_same_readings(monkeypatch):
    monkeypatch.setattr(families, "LISTED", 0)  # (a family of few readings needs none)
    rng = random.Random(0)
    memo: dict = {}
    for _ in range(50):
        ks = [sum(1 << y for y in rng.sample(range(10), rng.randint(2, 4))) for _ in range(8)]
        ym = rng.randrange(1, 1 << 10)
        a, _ = ConflictFamily(ks, 1023, memo=memo).readings(ym, 1 << 12)
        b, _ = ConflictFamily(ks, 1023).readings(ym, 1 << 12)
        assert sorted(a) == sorted(b) == sorted(brute(ks, ym))


def test_blocks_of_a_partition():
    # blocks {0, 1}, {2}, {3, 4}: the pairs across them
    blocks = [0b00011, 0b00100, 0b11000]
    pairs = [1 << a | 1 << b for a in range(5) for b in range(a + 1, 5)
             if not any(blk >> a & 1 and blk >> b & 1 for blk in blocks)]  # fmt: skip
    assert ConflictFamily(pairs, 0b11111).blocks() == blocks
    assert ConflictFamily(pairs[1:], 0b11111).blocks() is None  # one pair less: not a partition
    assert ConflictFamily([0b00111], 0b11111).blocks() is None  # a wide conflict


@pytest.mark.parametrize("listed", [0, 64])
@pytest.mark.parametrize("first", [1, 256])
@pytest.mark.parametrize("seed", range(3))
def test_decides_as_the_listed_cover(seed, first, listed, monkeypatch):
    """The oracle and the adversary's search on a ConflictFamily, readings listed a few at a time
    (``first``): the verdict of the exhaustive check on the listed cover; a trap re-checks
    solver-free on that cover's own beliefs."""
    monkeypatch.setattr(adversary_mod, "FIRST_READINGS", first)
    monkeypatch.setattr(families, "LISTED", listed)
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    rng = random.Random(seed)
    o = Oracle(world)
    kinds = set()
    for _ in range(12):
        ks = [sum(1 << y for y in rng.sample(range(8), rng.choice((2, 2, 3))))
              for _ in range(rng.randint(2, 16))]  # fmt: skip
        sets = maximal_sets(ks, 0xFF)
        want = decide_exhaustive(o, sets).sufficient
        fam = ConflictFamily(ks, 0xFF)
        assert o.decide(fam).sufficient == want
        with monkeypatch.context() as m:  # the plan search alone, every reading listed
            m.setattr(oracle_mod, "ADVERSARY_FIRST", 0)
            assert o.decide(ConflictFamily(ks, 0xFF)).sufficient == want
        got = adversary_search(o.dyn, fam, 10**6)
        assert isinstance(got, Win) == want
        if isinstance(got, Trap):
            recheck(world, sets, got)
        kinds.add(type(got))
    assert kinds == {Trap, Win}  # both outcomes were tried
