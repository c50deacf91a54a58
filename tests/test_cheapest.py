"""The cheapest sufficient partition (jpsd.search.cheapest): implicit hitting sets
against the local engine's optimum, weighted on CP-SAT, and its bound under a time limit."""

import time

import pytest
from helpers import random_worlds
from hypothesis import given, settings

from jpsd.errors import TimeLimit
from jpsd.search.cheapest import CheapestPartition
from jpsd.search.marco import LatticeLoop
from jpsd.search.optimizer import optimize
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import suffices
from jpsd.world.generators import global_localisation, grid_localisation
from jpsd.world.model import world_from_dict


@pytest.mark.parametrize("minimize", ["readings", "distinctions"])
@settings(max_examples=40)
@given(world=random_worlds(labels=(2, 6)))
def test_hitting_sets_find_the_local_engines_optimum(minimize, world):
    expect = optimize(world, minimize=minimize, engine="local")
    got = optimize(world, minimize=minimize, engine="oracle")
    assert got.cost == expect.cost
    assert got.optimal and expect.optimal
    if got.cover is not None:
        assert suffices(BeliefGraph(world), got.cover)
        assert got.stats["engine"].startswith("oracle")


def test_weighted_hitting_sets_on_cpsat():
    import random
    from itertools import combinations

    for seed in range(8):
        world = world_from_dict(grid_localisation(6, seed=seed))
        rng = random.Random(seed)
        w = {frozenset(p): rng.randrange(0, 5) for p in combinations(world.observations, 2)}
        expect = optimize(world, minimize="distinctions", weights=w, engine="local")
        got = optimize(world, minimize="distinctions", weights=w, engine="oracle")
        assert (got.cost, got.optimal) == (expect.cost, expect.optimal)


def test_cheapest_partition_holds_its_bound_under_a_time_limit():
    world = world_from_dict(global_localisation(24, seed=0, width=6, height=6))
    s = CheapestPartition(world, minimize="distinctions")
    run = LatticeLoop(s, algorithm="hitting sets", time_limit=1e-9)
    with pytest.raises(TimeLimit):  # even the finest sensor's check is bounded now
        s.start()
    s = CheapestPartition(world, minimize="distinctions")
    run = LatticeLoop(s, algorithm="hitting sets", time_limit=30)
    s.start()  # the finest sensor takes milliseconds here: the first upper bound
    assert s.deadline is run.deadline  # one clock, shared
    run.deadline.at = s.oracle.deadline = time.monotonic()  # then time runs out
    list(run)
    assert not run.complete and run.stop_reason == "time limit"
    assert s.best is not None and s.lower <= s.best_cost
