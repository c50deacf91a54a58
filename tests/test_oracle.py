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
from jpsd.search.coarsest import CoarsestPartitions, PartitionSearch
from jpsd.search.finest import finest_first
from jpsd.search.marco import LatticeLoop
from jpsd.search.optimizer import optimize
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import check, suffices
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.oracle import Oracle
from jpsd.world.generators import global_localisation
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
