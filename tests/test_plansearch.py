"""The per-sensor check as plan search (Oracle.decide) against the exhaustive check it
replaced (jpsd.sensing.exhaustive), the solver-free checker, and its own certificates."""

import json
import subprocess
import sys

import pytest
from helpers import random_worlds, reference_worlds
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jpsd.errors import MemoryLimit, Undecided
from jpsd.search.coarsest import CoarsestPartitions
from jpsd.sensing import beliefs
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.certify import certified_check
from jpsd.sensing.checker import suffices
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.exhaustive import decide_exhaustive
from jpsd.sensing.oracle import Oracle
from jpsd.world.generators import global_localisation, grid_localisation
from jpsd.world.importers import grid
from jpsd.world.model import load_world, world_from_dict

# the search-order fixture is set once per test, for every example: as meant
SETTINGS = settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
PLAIN = [p for p, _ in reference_worlds() if not load_world(p).stipulations]

#: a floor plan of rooms joined by doors, as in the MovingAI room maps: every cell a start
ROOMS = """\
.....#......
.....#......
..........##
.....#......
##.###......
.....###.###
.....#......
...........#
.....#......
###.####.###
.....#......
..##......C.
"""


@pytest.fixture(params=["adversary first", "plan search only"])
def search_order(request, monkeypatch):
    """The oracle as it runs (the adversary's search first), and its plan search alone."""
    from jpsd.sensing import oracle

    if request.param == "plan search only":
        monkeypatch.setattr(oracle, "ADVERSARY_FIRST", 0)
        monkeypatch.setattr(oracle, "REFUTE_FROM", 10**12)
    return request.param


def _same(world, sets, o_plan: Oracle, o_full: Oracle) -> None:
    """Same verdict; what the plan search proves won/lost is so; its certificate re-checks."""
    v = o_plan.decide(sets)
    ex = decide_exhaustive(o_full, sets)
    assert v.sufficient == ex.sufficient, sets
    # never a belief proved both ways; where the exhaustive check saw everything (it
    # stops at the first loss that sinks the root), it knows every fate
    assert not v.win & ex.lose and not v.lose & ex.win, sets
    if ex.sufficient:
        # (the adversary's lemma may decide beliefs outside the sensor's graph: the
        # successor of ignoring an observation)
        nodes = set(BeliefGraph(world, cover=sets).index)
        assert v.win & nodes <= ex.win and v.lose & nodes <= ex.lose, sets
    res, graph, _ = certified_check(world, sets)
    assert res.sufficient == ex.sufficient
    assert len(graph) <= ex.beliefs or not ex.sufficient


@SETTINGS
@given(random_worlds(labels=(2, 5)), st.data())
def test_plan_search_decides_as_the_exhaustive_check(search_order, world, data):
    o_plan, o_full = Oracle(world), Oracle(world)
    n = len(world.observations)
    for p in set_partitions(n):
        _same(world, p, o_plan, o_full)
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=5))
    cover = sorted(fam | {1 << i for i in range(n)})
    _same(world, cover, o_plan, o_full)
    g = BeliefGraph(world)
    assert o_plan.decide(cover).sufficient == suffices(g, cover)


@SETTINGS
@given(random_worlds(labels=(2, 4)), st.data())
def test_assumptions_keep_their_meaning(world, data):
    """Assumed winners and losers are leaves, exactly as in the exhaustive check."""
    o = Oracle(world)
    n = len(world.observations)
    finest = [1 << i for i in range(n)]
    ex = decide_exhaustive(o, finest)
    pool = sorted(ex.win | ex.lose)
    won = set(data.draw(st.lists(st.sampled_from(pool), max_size=3))) & ex.win if pool else set()
    lost = set(data.draw(st.lists(st.sampled_from(pool), max_size=3))) & ex.lose if pool else set()
    for p in set_partitions(n):
        # coarser than the finest: its losers stay lost; the finest's own winners are no
        # assumption a coarser sensor may use, so those are tried on the finest only
        a = o.decide(p, assume_lose=lost)
        b = decide_exhaustive(o, p, assume_lose=lost)
        assert a.sufficient == b.sufficient
    assert o.decide(finest, assume_win=won).sufficient == ex.sufficient


@pytest.mark.parametrize("path", PLAIN, ids=[f"{p.parent.name}/{p.name}" for p in PLAIN])
def test_reference_worlds(search_order, path):
    world = load_world(path)
    n = len(world.observations)
    o_plan, o_full = Oracle(world), Oracle(world)
    sensors = [[1 << i for i in range(n)], [(1 << n) - 1]]
    if n <= 6:
        sensors += list(set_partitions(n))
    for s in sensors:
        _same(world, s, o_plan, o_full)


@pytest.mark.parametrize("seed", range(6))
def test_global_localisation_family(seed):
    world = world_from_dict(
        global_localisation(4, seed=seed, width=4, height=4, harmful_walls=seed % 2 == 0)
    )
    o_plan, o_full = Oracle(world), Oracle(world)
    for p in set_partitions(4):
        _same(world, p, o_plan, o_full)
    world = world_from_dict(grid_localisation(5, seed=seed))
    for p in list(set_partitions(5))[::7]:
        _same(world, p, Oracle(world), Oracle(world))


def _rooms_doc(harmful: bool = False) -> dict:
    return grid.parse_map(ROOMS.replace("C", "."), "<rooms>", goal=["10,11"], sensor="walls",
                          starts="all", harmful_walls=harmful)  # fmt: skip


def _rooms(harmful: bool = False):
    return world_from_dict(_rooms_doc(harmful))


def test_a_blind_robot_localises_on_a_room_map():
    """Every cell a start, benign walls: one reading suffices, found without the power set
    (the exhaustive check passes its belief bound here)."""
    world = _rooms()
    n = len(world.observations)
    o = Oracle(world)
    v = o.decide([(1 << n) - 1])
    assert v.sufficient and v.beliefs < 5_000
    res, graph, _ = certified_check(world, [(1 << n) - 1])
    assert res.sufficient and len(graph) < 2_000
    old = beliefs.MAX_BELIEFS
    beliefs.MAX_BELIEFS = 20_000
    try:
        with pytest.raises(MemoryLimit):  # the old check: every belief, past 20 000
            decide_exhaustive(o, [(1 << n) - 1])
    finally:
        beliefs.MAX_BELIEFS = old


def test_harmful_walls_room_map_needs_a_sensor():
    world = _rooms(harmful=True)
    n = len(world.observations)
    o = Oracle(world)
    assert o.decide([1 << i for i in range(n)]).sufficient
    v = o.decide([(1 << n) - 1])
    assert not v.sufficient and v.trap
    res, _, _ = certified_check(world, [(1 << n) - 1])
    assert not res.sufficient and "losing" in res.reason


def test_past_the_belief_bound_a_check_is_undecided(tmp_path):
    world = _rooms()
    n = len(world.observations)
    old = beliefs.MAX_BELIEFS
    beliefs.MAX_BELIEFS = 10
    try:
        with pytest.raises(Undecided):
            Oracle(world).decide([(1 << n) - 1])
    finally:
        beliefs.MAX_BELIEFS = old
    cover = tmp_path / "one.json"
    cover.write_text(json.dumps([list(world.observations)]))
    wpath = tmp_path / "w.json"
    wpath.write_text(json.dumps(_rooms_doc()))
    for fmt in ("json", "text"):
        p = subprocess.run(
            [sys.executable, "-m", "jpsd", "check", str(wpath), "--cover", str(cover),
             "--max-beliefs", "10", "--format", fmt],
            capture_output=True, text=True,
        )  # fmt: skip
        assert p.returncode == 3, p.stderr
        assert "Traceback" not in p.stderr
    p = subprocess.run(
        [sys.executable, "-m", "jpsd", "check", str(wpath), "--cover", str(cover),
         "--max-beliefs", "10", "--format", "json"],
        capture_output=True, text=True,
    )  # fmt: skip
    out = json.loads(p.stdout)
    assert out["sufficient"] is None and out["complete"] is False
    assert out["stopped_by"] == "belief bound"
    p = subprocess.run(
        [sys.executable, "-m", "jpsd", "check", str(wpath), "--cover", str(cover)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert p.returncode == 0 and "suffices" in p.stdout.splitlines()[0]


def test_a_start_that_cannot_reach_the_goal_loses_at_once():
    """Two islands: no sensor helps a robot that may start where the goal is unreachable."""
    doc = {
        "name": "islands",
        "observation_vertices": ["p", "q", "G"],
        "action_vertices": ["ap", "aq"],
        "edges": [
            {"from": "p", "to": "ap", "labels": ["a"]},
            {"from": "ap", "to": "G", "labels": ["go"]},
            {"from": "q", "to": "aq", "labels": ["b"]},
            {"from": "aq", "to": "q", "labels": ["go"]},
        ],
        "initial": ["p", "q"],
        "goal": ["G"],
    }
    world = world_from_dict(doc)
    o = Oracle(world)
    v = o.decide([0b01, 0b10])
    assert not v.sufficient and v.beliefs <= 3
    res, _, _ = certified_check(world, [0b01, 0b10])
    assert not res.sufficient and "no path of the world leads from 'q'" in res.reason
    assert not decide_exhaustive(o, [0b01, 0b10]).sufficient


def test_undecided_checks_are_skipped_not_blocked():
    """Past a small belief bound the partition search still reports only sufficient
    partitions, counts what it could not decide, and says it is not complete."""
    doc = grid.parse_map("....#..\n.#.....\n...#...\n.......", "<m>", goal=["0,0"],
                         sensor="walls", starts="all", harmful_walls=True)  # fmt: skip
    world = world_from_dict(doc)
    old = beliefs.MAX_BELIEFS
    beliefs.MAX_BELIEFS = 100
    try:
        run = CoarsestPartitions(world, time_limit=3)
        found = list(run)
    finally:
        beliefs.MAX_BELIEFS = old
    assert run.stats.get("undecided") and not run.complete
    assert found
    for c in found:
        assert certified_check(world, c.cover)[0].sufficient
        assert suffices(BeliefGraph(world, cover=c.cover), c.cover)


def test_cli_past_the_belief_bound_exits_3_with_what_was_proved(tmp_path):
    wpath = tmp_path / "rooms.json"
    wpath.write_text(json.dumps(_rooms_doc()))
    for cmd in (["enumerate", "--partition", "--coarsest"], ["optimize"]):
        p = subprocess.run(
            [sys.executable, "-m", "jpsd", cmd[0], str(wpath), *cmd[1:], "--max-beliefs", "50",
             "--time-limit", "2", "--format", "json"],
            capture_output=True, text=True,
        )  # fmt: skip
        assert p.returncode == 3, (cmd, p.stderr)
        out = json.loads(p.stdout)
        if cmd[0] == "optimize":
            assert not out["optimal"] and "belief bound" in out["proof"]
        else:
            assert out["complete"] is False and out["stats"]["undecided"]


def test_a_map_in_pieces_is_said_in_one_line(tmp_path):
    """Some starts cannot reach the goal: one line, not a walk through beliefs."""
    wpath = tmp_path / "islands.json"
    doc = grid.parse_map("C....\n.###.\n.#.#.\n.###.\n.....\n", "<m>", starts="all")
    wpath.write_text(json.dumps(doc))
    for cmd in ("optimize", "enumerate", "distinctions"):
        p = subprocess.run([sys.executable, "-m", "jpsd", cmd, str(wpath)],
                           capture_output=True, text=True)  # fmt: skip
        assert p.returncode == 0, p.stderr
        assert "1 of 16 start vertices are not connected to the goal (e.g. 'c2_2')" in p.stdout


@pytest.mark.parametrize("seed", range(4))
def test_a_belief_inside_a_won_one_wins_by_its_plan(search_order, seed):
    """Noisy sensors (covers that are not partitions) read nested beliefs: a belief inside
    a won one wins at once, its plan following the holder's on its own vertices. The
    verdict is the exhaustive check's, and the walked plan re-checks solver-free."""
    import random

    from jpsd.sensing.families import maximal_sets

    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    rng = random.Random(seed)
    held = 0
    for _ in range(8):
        pairs = [sum(1 << y for y in rng.sample(range(8), 2)) for _ in range(rng.randint(8, 24))]
        cover = maximal_sets(pairs, 0xFF)
        o = Oracle(world)
        _same(world, cover, o, Oracle(world))
        held += o.held_wins
    assert held  # the path under test was taken
