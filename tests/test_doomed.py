"""Doomed vertices (``Dynamics.doomed``): those even a robot that always knows its vertex
cannot take to the goal in the worst case. The plan search drops every belief holding
one, so each is held here against two independent answers: a game solved from the world's
edges by rounds, and the exhaustive checker on a world whose sensor names every vertex."""

import json
from pathlib import Path

from helpers import jpsd_cli, random_worlds
from hypothesis import given, settings

from jpsd.sensing.beliefs import BeliefGraph, Dynamics
from jpsd.sensing.checker import check
from jpsd.world.model import world_from_dict

MAPS = Path(__file__).resolve().parent.parent / "instances" / "maps"


def _by_rounds(world) -> set[str]:
    """The vertices that win the full-information game, round by round from the goal: a
    vertex wins at round r if it is a goal vertex, or an observation vertex with edges all
    of whose targets won before, or an action vertex with a label all of whose targets did."""
    obs = set(world.observation_vertices)
    won = set(world.goal)
    while True:
        more = set()
        for v in world.vertices:
            if v in won:
                continue
            targets: dict[str, set[str]] = {}
            for labels, t in world.out_edges[v]:
                for lab in labels:
                    targets.setdefault(lab, set()).add(t)
            if v in obs:
                ok = bool(targets) and all(ts <= won for ts in targets.values())
            else:
                ok = any(ts <= won for ts in targets.values())
            if ok:
                more.add(v)
        if not more:
            return won
        won |= more


def _names(dyn: Dynamics, mask: int) -> set[str]:
    return set(dyn.names_of_mask(mask))


@settings(max_examples=60)
@given(random_worlds(vertices=(3, 14), labels=(2, 5)))
def test_doomed_vertices_are_those_that_lose_the_full_information_game(world):
    dyn = Dynamics(world)
    assert _names(dyn, dyn.doomed) == set(world.vertices) - _by_rounds(world)
    assert not dyn.hopeless & ~dyn.doomed  # not connected to the goal: doomed too


@settings(max_examples=40)
@given(random_worlds(vertices=(3, 12), labels=(2, 4)))
def test_a_doomed_start_loses_with_every_vertex_named(world):
    """The exhaustive checker (no doomed pruning: it builds the sensor's whole graph) on
    the world with one start, its observations replaced by the vertex's own name: a
    doomed start loses even so."""
    doc = json.loads(json.dumps(world.to_dict()))
    obs = set(doc["observation_vertices"])
    for e in doc["edges"]:
        if e["from"] in obs:
            e["labels"] = [f"at {e['from']}"]
    doc.pop("observations", None)
    doc.pop("neighbors", None)
    dyn = Dynamics(world)
    for v in sorted(obs):
        named = world_from_dict({**doc, "initial": [v]})
        finest = tuple(1 << i for i in range(len(named.observations)))
        res = check(BeliefGraph(named, cover=finest), finest)
        if v in _names(dyn, dyn.doomed):
            assert not res.sufficient, v
        # (not the converse: naming the vertex reached still leaves the robot unsure among
        # an action's targets, and a belief holding a goal vertex with no way on loses)


def test_a_slippery_map_with_no_plan_is_said_at_once(tmp_path):
    """The shipped room map, every cell a start, moves that may slide one cell further
    (the worst case slides): from 118 of the 154 starts no robot forces the goal, so no
    sensor suffices, said from the starts (before, the finest sensor's check passed
    500 000 beliefs undecided)."""
    out = tmp_path / "w.json"
    r = jpsd_cli("import", "grid", MAPS / "rooms.map", "--goal", "11,15", "--starts", "all",
                 "--slip", "-o", out)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "note: 118 of 154 starts are doomed in the worst case" in r.stderr  # said at once
    got = json.loads(jpsd_cli("enumerate", out, "--format", "json").stdout)
    assert got["covers"] == [] and got["complete"]
    text = jpsd_cli("enumerate", out).stdout
    assert "118 of 154 start vertices lose whatever the sensor" in text
    r = jpsd_cli("check", out, "--cover", "blind")
    assert r.returncode == 1 and "cannot force a goal vertex" in r.stdout
    r = jpsd_cli("import", "grid", MAPS / "rooms.map", "--goal", "11,15", "--starts", "all",
                 "-o", out)  # fmt: skip
    assert r.returncode == 0 and "doomed" not in r.stderr  # no slides: none is doomed


def _partitions(items):
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for p in _partitions(rest):
        yield [[first], *p]
        for i in range(len(p)):
            yield [*p[:i], [first, *p[i]], *p[i + 1 :]]


def test_the_plan_search_with_doomed_beliefs_decides_as_the_exhaustive_check(tmp_path):
    """A room whose door lies mid-wall, moves that may slide one cell further: no robot
    stops at the door for sure unless it starts there, so the room's other cells are
    doomed though a path leads on from each. Every partition of the wall readings is
    decided by the plan search (certified) as by the exhaustive check of the sensor's
    whole graph, from the starts that can win and from all of them."""
    from jpsd.sensing.certify import certified_check
    from jpsd.world.model import load_world

    src = tmp_path / "door.txt"
    src.write_text("#######\n#.....#\n###.###\n#....C#\n#######\n")
    out = tmp_path / "w.json"
    assert jpsd_cli("import", "grid", src, "--starts", "all", "--slip", "-o", out).returncode == 0
    world = load_world(out)
    dyn = Dynamics(world)
    assert _names(dyn, dyn.doomed) == {f"{k}{x}_1" for k in "ct" for x in (1, 2, 4, 5)}
    assert not dyn.hopeless
    doc = world.to_dict()
    some = world_from_dict({**doc, "initial": [v for v in doc["initial"] if v.endswith("_3")]})
    n = len(world.observations)
    verdicts = {True: 0, False: 0}
    for w in (some, world):
        for p in _partitions(list(range(n))):
            cover = tuple(sum(1 << y for y in block) for block in p)
            want = check(BeliefGraph(w, cover=cover), cover).sufficient
            assert certified_check(w, cover)[0].sufficient == want, p
            verdicts[want] += 1
    assert verdicts[True] and verdicts[False], verdicts


@settings(max_examples=60)
@given(random_worlds(vertices=(3, 14), labels=(2, 5)))
def test_the_worst_cases_walk_names_only_doomed_vertices_and_ends(world):
    """From every doomed vertex the walk ends (a vertex again, or one cut off from the
    goal), each step it names is at a doomed vertex, and the vertex it ends at is doomed."""
    import re

    dyn = Dynamics(world)
    doomed = _names(dyn, dyn.doomed)
    for v in sorted(doomed):
        lines = dyn.doomed_walk(dyn.vindex[v])
        assert 1 <= len(lines) <= len(world.vertices) + 1, (v, lines)
        assert lines[-1].endswith(("never forcing the goal", "to a goal vertex")), lines
        for ln in lines[:-1]:
            assert re.match(r"at '([^']+)', ", ln).group(1) in doomed, ln
        assert re.search(r"'([^']+)'", lines[-1]).group(1) in doomed, lines[-1]
