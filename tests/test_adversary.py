"""The adversary's depth-first search (jpsd.sensing.adversary): the exhaustive check's
verdict, and certificates that re-check solver-free on their own beliefs."""

from __future__ import annotations

import random

import pytest
from helpers import random_worlds, simulate
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.errors import TimeLimit
from jpsd.sensing import oracle as oracle_mod
from jpsd.sensing.adversary import Trap, Win, adversary_search
from jpsd.sensing.beliefs import BeliefGraph, Dynamics
from jpsd.sensing.checker import check
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.exhaustive import decide_exhaustive
from jpsd.sensing.families import maximal_sets
from jpsd.sensing.oracle import Oracle, _plan_walk, walk_of_win
from jpsd.world.generators import global_localisation
from jpsd.world.model import world_from_dict


def recheck(world, sets, got) -> None:
    """The certificate alone decides as the search did (the checker, on its beliefs)."""
    dyn = Dynamics(world)
    if isinstance(got, Win):
        keep, _, _, inside = _plan_walk(*walk_of_win(dyn, got, sets, frozenset()), beliefs=True)
        graph = BeliefGraph(world, cover=sets, dynamics=dyn, plan=keep, inside=inside)
        res = check(graph, sets)
        assert res.sufficient
        assert simulate(res.plan) is None  # every execution of the plan reaches the goal
        return
    trap = set(got.beliefs) | set(got.holds)
    graph = BeliefGraph(world, cover=sets, dynamics=dyn, trap=trap, holds=got.holds)
    res = check(graph, sets)
    assert not res.sufficient
    assert not any(graph.index[h] in res.winning for h in got.holds.values())
    assert len(graph) <= len(trap) + 1 + len(got.holds) + len(set(got.holds.values()))


@settings(max_examples=60)
@given(random_worlds(labels=(2, 5)), st.data())
def test_decides_as_the_exhaustive_check(world, data):
    n = len(world.observations)
    o = Oracle(world)
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=5))
    sensors = [*set_partitions(n), sorted(fam | {1 << i for i in range(n)})]
    for sets in sensors:
        got = adversary_search(o.dyn, sets, 10**6)
        assert got is not None
        assert isinstance(got, Win) == decide_exhaustive(o, sets).sufficient, sets
        recheck(world, sets, got)


def test_a_near_blind_sensor_is_refuted_by_a_small_trap():
    """The 32-colour global-localisation world: a sensor of 24 readings (seven conflicts),
    which the plan search refuted only after 0.89 M beliefs, falls to a trap of a few
    dozen beliefs; the trap's merged readings fail wherever they stay together."""
    world = world_from_dict(global_localisation(32, seed=0, width=7, height=6))
    conflicts = [24672, 24896, 8405088, 8405312, 9977923, 33579051, 170000482]
    sets = maximal_sets(conflicts, (1 << 32) - 1)
    assert len(sets) == 24
    got = adversary_search(Dynamics(world), sets, 5_000)
    assert isinstance(got, Trap) and len(got.beliefs) < 200 and got.touched < 5_000
    recheck(world, sets, got)
    # a finer family keeping each merged reading inside a set fails too
    finer = sorted(set(got.merged) | {1 << y for y in range(32)})
    assert isinstance(adversary_search(Dynamics(world), finer, 10**5), Trap)


@pytest.mark.parametrize("seed", range(4))
def test_noisy_sensors_on_a_small_map(seed):
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    rng = random.Random(seed)
    o = Oracle(world)
    kinds = set()
    for _ in range(12):
        pairs = [sum(1 << y for y in rng.sample(range(8), 2)) for _ in range(rng.randint(2, 24))]
        sets = maximal_sets(pairs, 0xFF)
        got = adversary_search(o.dyn, sets, 10**6)
        assert isinstance(got, Win) == decide_exhaustive(o, sets).sufficient
        recheck(world, sets, got)
        kinds.add(type(got))
    assert kinds == {Trap, Win}  # both outcomes were tried


def test_assumed_losers_mark_the_trap():
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    o = Oracle(world)
    blind = [0xFF]
    v = decide_exhaustive(o, blind)
    assert not v.sufficient
    got = adversary_search(o.dyn, blind, 10**6, assume_lose={o.dyn.initial})
    assert isinstance(got, Trap) and got.assumed and got.beliefs == [o.dyn.initial]
    got = adversary_search(o.dyn, blind, 10**6)
    assert isinstance(got, Trap) and not got.assumed


def test_budget_and_deadline():
    world = world_from_dict(global_localisation(32, seed=0, width=7, height=6))
    sets = maximal_sets([24672, 24896, 8405088, 8405312, 9977923, 33579051, 170000482],
                        (1 << 32) - 1)  # fmt: skip
    dyn = Dynamics(world)
    assert adversary_search(dyn, sets, 3) is None
    with pytest.raises(TimeLimit):
        adversary_search(dyn, sets, 10**6, deadline=0.0)


@pytest.mark.parametrize("first", [0, 10**9])
def test_the_oracle_either_way_round(monkeypatch, first):
    """The plan search alone (the adversary never first, never between) and the adversary
    first: the same verdicts on random noisy sensors of a small map."""
    monkeypatch.setattr(oracle_mod, "ADVERSARY_FIRST", first)
    if not first:
        monkeypatch.setattr(oracle_mod, "REFUTE_FROM", 10**12)
    world = world_from_dict(global_localisation(8, seed=1, width=4, height=4))
    o = Oracle(world)
    rng = random.Random(first)
    for _ in range(12):
        pairs = [sum(1 << y for y in rng.sample(range(8), 2)) for _ in range(rng.randint(2, 24))]
        sets = maximal_sets(pairs, 0xFF)
        assert o.decide(sets).sufficient == decide_exhaustive(Oracle(world), sets).sufficient
    assert (o.by_adversary > 0) == bool(first)


@pytest.mark.parametrize("lemma", [0, 4])
def test_the_lemma_ignore_this_observation(monkeypatch, lemma):
    """With and without the lemma (a belief with many readings first tries the successor
    of ignoring its observation): the exhaustive check's verdicts on random noisy
    families, read belief by belief and listed, and certificates that re-check solver-free;
    with it, some observation beliefs are won by the lemma."""
    from jpsd.sensing import adversary as adversary_mod
    from jpsd.sensing.families import ConflictFamily

    monkeypatch.setattr(adversary_mod, "LEMMA", lemma)
    won_by_lemma = 0
    for seed in range(4):
        world = world_from_dict(global_localisation(8, seed=seed, width=4, height=4))
        o = Oracle(world)
        rng = random.Random(seed)
        for _ in range(20):
            ks = {sum(1 << y for y in rng.sample(range(8), rng.randint(2, 3)))
                  for _ in range(rng.randint(1, 8))}  # fmt: skip
            ks = {k for k in ks if not any(j != k and not j & ~k for j in ks)}
            sets = maximal_sets(sorted(ks), 0xFF)
            want = decide_exhaustive(o, sets).sufficient
            got = adversary_search(o.dyn, ConflictFamily(sorted(ks), 0xFF), 10**6)
            assert isinstance(got, Win) == want, (seed, ks)
            won_by_lemma += getattr(got, "lemmas", 0)
            got = adversary_search(o.dyn, sets, 10**6)
            assert isinstance(got, Win) == want, (seed, ks)
            recheck(world, sets, got)  # (the checker reads a listed cover's beliefs)
            won_by_lemma += getattr(got, "lemmas", 0)
    assert (won_by_lemma > 0) == bool(lemma)


def test_the_lemma_stands_down_where_it_loses(monkeypatch):
    """A world whose record says the lemma mostly loses tries it once in LEMMA_PROBE."""
    from jpsd.sensing import adversary as adversary_mod

    monkeypatch.setattr(adversary_mod, "LEMMA", 2)
    world = world_from_dict(global_localisation(8, seed=1, width=4, height=4))
    sets = maximal_sets([80, 129, 6], 0xFF)  # a family that the lemma helps to win
    for record, probe in (([8, 1, 0], 16), ([1, 10**6, 0], 10**9)):
        monkeypatch.setattr(adversary_mod, "LEMMA_PROBE", probe)
        dyn = Dynamics(world)
        dyn.lemma_record = record
        got = adversary_search(dyn, sets, 10**6)
        assert isinstance(got, Win)
        assert (got.lemmas > 0) == (probe == 16), record
        recheck(world, sets, got)


def test_a_plan_through_lemmas_inside_wins_re_checks():
    """The first upper cover of the hard 32-colour map (seed 3): its plan passes through
    lemmas whose beliefs lie inside other wins (a chain of holders the plan's ranks must
    follow to its end), and its certificate re-checks solver-free."""
    world = world_from_dict(global_localisation(32, seed=3, width=7, height=6))
    cover = [143665666, 143761922, 145850882, 680536066, 682657794, 2156134912, 2157453824,
             2290090496, 2290680193, 2306871426, 2307392898, 2307461504, 2684954760,
             2685730944, 2686001280, 2693005312, 2693277704, 2694324224, 2695897128,
             2695921704, 2701985800, 2752096257, 2752839680, 2753110016, 2826960896,
             2953119872, 3020228608, 3020259328, 3221586050, 3222175746, 3238887426,
             3758424192, 3759015938, 3759079424, 3775725568, 3825532928, 3960242178]  # fmt: skip
    from jpsd.sensing.certify import certified_check
    from jpsd.sensing.covers import normalize

    sets = normalize(maximal_sets(cover, (1 << 32) - 1))
    got = adversary_search(Dynamics(world), sets, 10**6)
    assert isinstance(got, Win)
    assert any(h in got.holder for h in got.by_lemma.values())
    assert certified_check(world, sets)[0].sufficient  # (the oracle's own plan, re-checked)


@settings(max_examples=80)
@given(random_worlds(labels=(2, 5)), st.data())
def test_replayed_proofs_decide_as_the_exhaustive_check(world, data):
    """A search handed the proofs of a search under a finer sensor for the beliefs whose
    readings the two share (``replay``: searched on the successors those proofs list,
    none of their readings listed) decides as the exhaustive check, and its certificate
    re-checks; a trap's merged readings (looked up for a replayed belief only when one of
    its successors closes) fail wherever they stay together."""
    from jpsd.sensing.oracle import proofs_of_win

    n = len(world.observations)
    o = Oracle(world)
    dyn = o.dyn
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=5))
    finest = [1 << y for y in range(n)]

    def readings(sets, m):
        return {g & dyn.ymask(m) for g in sets} - {0}

    first = adversary_search(dyn, finest, 10**6)
    proofs = proofs_of_win(dyn, first)
    for sets in [*set_partitions(n), sorted(fam | set(finest))]:
        replay = {
            m: on
            for m, (reads, on) in proofs.items()
            if reads and readings(sets, m) == readings(finest, m)
        }
        got = adversary_search(dyn, sets, 10**6, replay=replay, hints=replay)
        assert isinstance(got, Win) == decide_exhaustive(o, sets).sufficient, sets
        recheck(world, sets, got)
        if isinstance(got, Trap):
            assert all(any(not r & ~g for g in sets) for r in got.merged)
            finer = sorted(set(got.merged) | set(finest))
            assert not decide_exhaustive(o, finer).sufficient, (sets, got.merged)
