"""The coarsest sufficient partitions (jpsd.search.coarsest): the oracle engine's
MARCO over partitions against brute force, the local engine and the reference worlds;
its cores, its backends, and an answer the re-check could not finish."""

import json

import pytest
from helpers import coarsest_by_brute_force, jpsd_cli, random_worlds, reference_worlds, simulate
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.encode.partitions import blocks_of_pairs
from jpsd.search.coarsest import CoarsestPartitions, PartitionSearch
from jpsd.search.marco import LatticeLoop
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import suffices
from jpsd.sensing.covers import set_partitions
from jpsd.world.generators import global_localisation
from jpsd.world.model import load_world, world_from_dict

PLAIN = [p for p, _ in reference_worlds() if not load_world(p).stipulations]
IDS = [f"{p.parent.name}/{p.name}" for p in PLAIN]


@settings(max_examples=60)
@given(random_worlds(labels=(2, 5)))
def test_coarsest_partitions_equal_brute_force_and_the_local_engine(world):
    run = LatticeLoop(PartitionSearch(world))
    found = sorted(f.point for f in run)
    assert run.complete
    assert found == coarsest_by_brute_force(world)
    assert found == sorted(r.cover for r in CoarsestPartitions(world, engine="local"))


@pytest.mark.parametrize("path", PLAIN, ids=IDS)
def test_coarsest_partitions_on_the_reference_worlds(path):
    """Both engines agree; each answer suffices on the all-sensors graph and no merge of two
    of its blocks does."""
    world = load_world(path)
    g = BeliefGraph(world)
    run = CoarsestPartitions(world)
    found = []
    for item in run:
        p = item.cover
        found.append(p)
        assert suffices(g, p)
        for i in range(len(p)):
            for j in range(i + 1, len(p)):
                merged = [b for k, b in enumerate(p) if k not in (i, j)] + [p[i] | p[j]]
                assert not suffices(g, merged)
        assert simulate(item.plan) is None
    assert run.complete
    assert sorted(found) == sorted(
        r.cover for r in CoarsestPartitions(world, engine="local", graph=g)
    )


def test_coarsest_on_a_global_localisation_world_equals_the_local_engine():
    """The family of the issue, small enough for the all-sensors engine (4x4, 8 colours)."""
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    assert len(BeliefGraph(world)) > 1000  # every sensor's beliefs at once
    mine = sorted(f.point for f in LatticeLoop(PartitionSearch(world)))
    assert mine == sorted(r.cover for r in CoarsestPartitions(world, engine="local"))
    assert len(mine) > 10


def test_coarsest_on_cpsat_both_engines():
    """The issue's crash: --coarsest --backend cpsat reached into pysat internals."""
    for engine in ("oracle", "local"):
        p = jpsd_cli(
            "enumerate", "instances/motivating/benign.json", "--partition", "--coarsest",
            "--backend", "cpsat", "--engine", engine, "--format", "json",
        )  # fmt: skip
        assert p.returncode == 0, p.stderr
        assert json.loads(p.stdout)["complete"]


@settings(max_examples=40)
@given(random_worlds(labels=(3, 5)), st.data())
def test_shrink_gives_a_minimal_fatal_core(world, data):
    """A failing partition shrinks to merges that fail together, each of them needed."""
    n = len(world.observations)
    g = BeliefGraph(world)
    finest = [1 << i for i in range(n)]
    parts = [p for p in set_partitions(n) if not suffices(g, p)]
    if not parts or not suffices(g, finest):
        return
    p = data.draw(st.sampled_from(parts))
    s = PartitionSearch(world)
    core = s.shrink(p, s.oracle.decide(p))
    assert core and not suffices(g, blocks_of_pairs(n, core))
    for i in range(len(core)):
        assert suffices(g, blocks_of_pairs(n, core[:i] + core[i + 1 :]))
    # every merge of the core is one the failing partition makes
    block = {y: k for k, m in enumerate(p) for y in range(n) if m >> y & 1}
    assert all(block[a] == block[b] for a, b in core)
    assert s.never_merge() and all(len(c) >= 1 for c in s.never_merge())


def test_a_partition_not_rechecked_in_time_is_not_reported(monkeypatch):
    """Every answer is re-checked: one the re-check could not finish within the run's
    time (plus a second) is held back, and the run says it stopped on time."""
    from jpsd.errors import TimeLimit
    from jpsd.search import coarsest
    from jpsd.search.coarsest import CoarsestPartitions
    from jpsd.world.examples import door

    def too_slow(*args, **kwargs):
        raise TimeLimit("the re-check")

    monkeypatch.setattr(coarsest, "certified_check", too_slow)
    run = CoarsestPartitions(door(), engine="oracle")
    assert list(run) == [] and not run.complete and run.stop_reason == "time limit"
