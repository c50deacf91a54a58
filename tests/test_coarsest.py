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


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=6),
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=4),
)
def test_merges_undecided_at_first_wait_and_the_result_is_still_maximal(apart, hard):
    """merge_blocks with a first answer that may be None (undecided within a smaller
    budget): the whole budget (``again``) is asked only where no other merge of the same
    blocks held, and the result is maximal: no merge of two of its blocks holds."""
    from jpsd.search.coarsest import merge_blocks

    apart = [(a, b) for a, b in apart if a != b]
    hard = [(a, b) for a, b in hard if a != b]

    def together(trial, pairs):
        return any(any(m >> a & 1 and m >> b & 1 for m in trial) for a, b in pairs)

    def ok(trial):  # sufficient: no pair kept apart shares a block (monotone)
        return not together(trial, apart)

    def first(trial):
        return None if together(trial, hard) else ok(trial)  # None: too hard at first

    asked = []

    def again(trial):
        asked.append(trial)
        return ok(trial)

    start = [1 << i for i in range(6)]
    got = merge_blocks(start, first, tick=lambda: None, again=again)
    assert sorted(m for m in got) == sorted(set(got)) and sum(got) == 63  # a partition
    assert ok(got)
    for i, x in enumerate(got):
        for y in got[i + 1 :]:
            assert not ok([b for b in got if b not in (x, y)] + [x | y])
    # the whole budget goes to what waited, or to a step's last merge when none waited
    assert sum(not together(t, hard) for t in asked) <= 6
    if not hard:
        assert len(asked) <= 6  # (at most one a step: the start has six blocks)
