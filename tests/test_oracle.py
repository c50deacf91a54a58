"""The sensor-driven engine (SPEC section 10) against the all-sensors engine, brute force
and the solver-free checker on the all-sensors belief graph."""

import json
import sys
import time

import pytest
from helpers import jpsd_cli, random_worlds, reference_worlds, simulate
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.encode.partitions import blocks_of_pairs, forest_of
from jpsd.errors import TimeLimit
from jpsd.search.cheapest import CheapestPartition
from jpsd.search.coarsest import CoarsestPartitions, PartitionSearch
from jpsd.search.finest import finest_first
from jpsd.search.marco import LatticeLoop
from jpsd.search.optimizer import optimize
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import check, suffices
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.oracle import Oracle
from jpsd.world.generators import global_localisation, grid_localisation
from jpsd.world.model import load_world, world_from_dict

PLAIN = [p for p, _ in reference_worlds() if not load_world(p).stipulations]
IDS = [f"{p.parent.name}/{p.name}" for p in PLAIN]
SETTINGS = settings(max_examples=40)


def _closure_fails(graph, trap, n) -> bool:
    """The partition that keeps each trap reading in one block fails (the trap survives)."""
    return not suffices(graph, blocks_of_pairs(n, forest_of(trap)))


@SETTINGS
@given(random_worlds(labels=(2, 5)), st.data())
def test_oracle_decides_every_cover_as_the_checker_does(world, data):
    g = BeliefGraph(world)
    o = Oracle(world)
    n = len(world.observations)
    for p in set_partitions(n):
        v = o.decide(p)
        assert v.sufficient == suffices(g, p), p
        if not v.sufficient:
            assert v.trap is not None and _closure_fails(g, v.trap, n)
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=5))
    cover = sorted(fam | {1 << i for i in range(n)})
    assert o.decide(cover).sufficient == suffices(g, cover)


@SETTINGS
@given(random_worlds(labels=(2, 5)), st.data())
def test_lazy_graph_check_equals_the_all_sensors_check(world, data):
    """check() on the cover's own graph: same verdict; its plan walks the world to the goal."""
    n = len(world.observations)
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=5))
    cover = tuple(sorted(fam | {1 << i for i in range(n) if data.draw(st.booleans())}))
    full = 0
    for m in cover:
        full |= m
    cover += tuple(1 << i for i in range(n) if not full >> i & 1)
    lazy = BeliefGraph(world, cover=cover)
    assert len(lazy) <= len(BeliefGraph(world))
    res = check(lazy, cover)
    assert res.sufficient == suffices(BeliefGraph(world), cover)
    if res.sufficient:
        assert simulate(res.plan) is None
    else:
        assert res.reason.splitlines()[-1]


def test_assumptions_are_leaves():
    """An assumed loser makes the verdict lose; an assumed winner is never explored."""
    from jpsd.world.examples import door

    o = Oracle(door())
    finest = [0b01, 0b10]
    v = o.decide(finest)
    assert v.sufficient and v.plan_masks
    root = o.dyn.initial
    lost = o.decide(finest, assume_lose={root})
    assert not lost.sufficient and lost.trap is None  # rests on the assumption
    assert o.decide([0b11], assume_win={root}).sufficient


def _coarsest_by_brute_force(world):
    g = BeliefGraph(world)
    n = len(world.observations)
    good = [p for p in set_partitions(n) if suffices(g, p)]

    def coarser(q, p):  # every block of p inside a block of q, and q != p
        return q != p and all(any(b & c == b for c in q) for b in p)

    return sorted(p for p in good if not any(coarser(q, p) for q in good))


@settings(max_examples=60)
@given(random_worlds(labels=(2, 5)))
def test_coarsest_partitions_equal_brute_force_and_the_local_engine(world):
    run = LatticeLoop(PartitionSearch(world))
    found = sorted(f.point for f in run)
    assert run.complete
    assert found == _coarsest_by_brute_force(world)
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


def test_finest_first_says_why_nothing_suffices():
    doc = {
        "name": "pit",
        "observation_vertices": ["o", "pit"],
        "action_vertices": ["a"],
        "edges": [
            {"from": "o", "to": "a", "labels": ["y"]},
            {"from": "a", "to": "pit", "labels": ["go"]},
        ],
        "initial": ["o"],
        "goal": [],
    }
    f = finest_first(world_from_dict(doc))
    # the pit is a dead end, so the start cannot reach any goal: said in one line
    assert not f.sufficient and "1 of 1 start vertices are not connected" in f.reason


# -- the command line, at sizes the all-sensors engine refuses -----------------


@pytest.fixture(scope="module")
def g32(tmp_path_factory):
    path = tmp_path_factory.mktemp("g") / "g32.json"
    path.write_text(json.dumps(global_localisation(32, seed=0, width=7, height=6)))
    return path


def test_y32_global_localisation_coarsest_partitions(g32):
    t0 = time.perf_counter()
    p = jpsd_cli(
        "enumerate", str(g32), "--partition", "--coarsest", "--limit", "5", "--format", "json"
    )
    assert p.returncode == 3, p.stderr  # stopped by --limit
    out = json.loads(p.stdout)
    assert len(out["covers"]) == 5
    assert out["stats"]["engine"].startswith("oracle")
    w = load_world(str(g32))
    for c in out["covers"]:
        sets = c["sets"]
        assert sorted(y for s in sets for y in s) == sorted(w.observations)  # a partition
        cover = [sum(1 << w.observations.index(y) for y in s) for s in sets]
        assert check(BeliefGraph(w, cover=cover), cover).sufficient
    assert time.perf_counter() - t0 < 60


def test_y32_the_all_sensors_engine_is_refused_up_front(g32):
    p = jpsd_cli("enumerate", str(g32), "--partition", "--coarsest", "--engine", "local")
    assert p.returncode == 2
    assert "oracle engine" in p.stderr and len(p.stderr.splitlines()) == 1


def test_y32_oracle_engine_lists_plain_upper_covers(g32):
    """Upper covers on the oracle engine (issue 32) take no constraint; they hold the
    time limit, and say which engine ran."""
    p = jpsd_cli("enumerate", str(g32), "--engine", "oracle", "--outputs", "3")
    assert p.returncode == 2 and "--partition --coarsest" in p.stderr
    p = jpsd_cli("enumerate", str(g32), "--engine", "oracle", "--time-limit", "3",
                 "--format", "json")  # fmt: skip
    out = json.loads(p.stdout)
    assert p.returncode in (0, 3) and "upper covers" in out["stats"]["engine"]
    assert out["complete"] or out["stopped_by"] == "time limit"


def test_y32_optimize_runs_on_the_oracle_engine(g32):
    p = jpsd_cli("optimize", str(g32), "--minimize", "distinctions", "--format", "json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["optimal"] and out["stats"]["engine"].startswith("oracle")
    assert "proved" in out["proof"]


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
@given(random_worlds(labels=(2, 5)))
def test_partition_distinctions_match_the_local_engine_and_brute_force(world):
    """Essential pairs are the local engine's essential sets of two; free merges are the
    blocks of what every coarsest partition (by brute force) merges."""
    from jpsd.search.distinguish import distinctions

    n = len(world.observations)
    local = distinctions(world, engine="local", why_limit=0)
    mine = distinctions(world, engine="oracle", why_limit=2)
    assert mine.complete
    if local.hopeless:
        assert mine.hopeless
        return
    assert mine.essential == [k for k in local.essential if k.bit_count() == 2]
    coarsest = _coarsest_by_brute_force(world)
    together = {
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if all(any(m >> a & 1 and m >> b & 1 for m in p) for p in coarsest)
    }
    expect = [m for m in blocks_of_pairs(n, sorted(together)) if m.bit_count() > 1]
    assert sorted(mine.free) == sorted(expect)
    for pair in list(mine.why):
        assert mine.why[pair][-1]  # the trail ends where the goal cannot be forced


def test_a_new_backend_is_one_adapter_and_one_registry_line(monkeypatch):
    """The registry is the one list: a new entry reaches names(), the CLI and make_backend."""
    import types

    from jpsd import backends
    from jpsd.backends.pysat_backend import PysatBackend
    from jpsd.cli.parser import build_parser
    from jpsd.world.examples import door

    class ToyBackend(PysatBackend):
        def __init__(self, enc) -> None:
            super().__init__(enc, "minisat22")
            self.name = "toy"

    mod = types.ModuleType("jpsd.backends.toy_backend")
    mod.ToyBackend = ToyBackend
    monkeypatch.setitem(sys.modules, "jpsd.backends.toy_backend", mod)
    monkeypatch.setattr(
        backends,
        "REGISTRY",
        [*backends.REGISTRY, backends.Entry("toy", "toy_backend", "ToyBackend", "toy")],
    )
    assert "toy" in backends.names()
    args = build_parser().parse_args(["enumerate", "w.json", "--backend", "toy"])
    assert args.backend == "toy"
    run = LatticeLoop(PartitionSearch(door(), backend="toy"))
    assert [f.point for f in run] == [(1, 2)] and run.stats["backend"] == "toy"
    with pytest.raises(ValueError, match="takes no --solver"):
        backends.lookup("toy", "glucose3")


def test_one_guard_for_worlds_with_stipulations(tmp_path):
    """Every entry point that needs monotonicity refuses in the same words, exit 2 on the CLI."""
    from jpsd.errors import InputError
    from jpsd.search.distinguish import distinctions

    world = load_world("tests/data/reference/privacy.json")
    calls = [
        lambda: Oracle(world),
        lambda: distinctions(world),
        lambda: optimize(world, engine="oracle"),
        lambda: CoarsestPartitions(world, engine="local"),
        lambda: LatticeLoop(PartitionSearch(world)),
    ]
    for call in calls:
        with pytest.raises(InputError, match="needs a world without stipulations") as err:
            call()
        assert err.value.field == "stipulations"
    for args in (
        ["distinctions"],
        ["enumerate", "--partition", "--coarsest", "--engine", "oracle"],
        ["optimize", "--engine", "oracle"],
    ):
        p = jpsd_cli(args[0], "tests/data/reference/privacy.json", *args[1:])
        assert p.returncode == 2 and "needs a world without stipulations" in p.stderr, args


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


def test_finest_sensor_first_answers_at_once_on_a_world_too_large_for_all_sensors(tmp_path):
    """A robot that may start anywhere and meets a harmful wall at once: nothing suffices, and
    every command says so without the all-sensors graph (which would be refused here)."""
    from jpsd.search.engine import count_covers

    doc = global_localisation(24, seed=0, width=6, height=6)
    # every action from every start crashes: the stairs swallow each move
    pit = {"from": None, "to": "pit", "labels": ["N", "E", "S", "W"]}
    doc["edges"] = [e for e in doc["edges"] if e["from"] not in set(doc["action_vertices"])]
    doc["edges"] += [dict(pit, **{"from": a}) for a in doc["action_vertices"]]
    doc["observation_vertices"].append("pit")
    world = world_from_dict(doc)
    assert not finest_first(world).sufficient
    assert count_covers(world).count == 0
    assert optimize(world).cover is None and optimize(world).optimal
    path = tmp_path / "pit.json"
    path.write_text(json.dumps(doc))
    t0 = time.perf_counter()
    for args in (["enumerate"], ["enumerate", "--partition", "--coarsest"], ["distinctions"]):
        p = jpsd_cli(args[0], str(path), *args[1:], "--format", "json")
        assert p.returncode == 0, p.stderr
        out = json.loads(p.stdout)
        assert out.get("covers", []) == [] and out["complete"]
        assert "no sensor suffices" in json.dumps(out) or out.get("hopeless")
    assert time.perf_counter() - t0 < 30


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
