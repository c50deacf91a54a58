import json
from pathlib import Path

import pytest
from helpers import brute_force, canon, jpsd_cli, reference_worlds, simulate
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.errors import InputError
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import check, suffices
from jpsd.sensing.covers import covers_all, from_labels, parse_cover, to_labels
from jpsd.world.generators import random_world
from jpsd.world.model import load_world, world_from_dict

REFS = reference_worlds()
ROOT = Path(__file__).resolve().parent.parent
MOTIV = ROOT / "instances" / "motivating"


@pytest.mark.parametrize("path,answers", REFS, ids=[str(p.name) for p, _ in REFS])
def test_reference_upper_covers_suffice_and_are_maximal(path, answers):
    w = load_world(path)
    g = BeliefGraph(w)
    full = (1 << len(w.observations)) - 1
    for sets in answers["none"]:
        cover = from_labels(sets, w.observations)
        res = check(g, cover)
        assert res.sufficient
        assert simulate(res.plan) is None
        for extra in range(1, full + 1):
            if extra not in cover:
                assert not suffices(g, cover + (extra,)), (sets, extra)


SMALL = [(p, a) for p, a in REFS if len(load_world(p).observations) <= 3]


@pytest.mark.parametrize("path,answers", SMALL, ids=[p.name for p, _ in SMALL])
def test_brute_force_reproduces_reference(path, answers):
    w = load_world(path)
    g = BeliefGraph(w)
    sols, upper = brute_force(g)
    assert canon(to_labels(u, w.observations) for u in upper) == canon(answers["none"])
    assert len(sols) == answers["count"]


def test_waiting_is_not_winning_by_cycling():
    w = load_world(next(p for p, _ in REFS if p.name == "waiting.json"))
    g = BeliefGraph(w)
    res = check(g, from_labels([["x", "y"]], w.observations))
    assert not res.sufficient


@pytest.mark.parametrize(
    "variant,sensor,expected",
    [
        ("harmful", "camera", True),
        ("harmful", "distance", True),
        ("harmful", "lidar", True),
        ("harmful", "vacuous", False),
        ("harmful", "south-bumper", False),
        ("benign", "camera", True),
        ("benign", "distance", True),
        ("benign", "lidar", True),
        ("benign", "vacuous", True),
    ],
)
def test_motivating_example_sensors(variant, sensor, expected):
    w = load_world(MOTIV / f"{variant}.json")
    cover = parse_cover(
        json.loads((MOTIV / "sensors" / f"{sensor}.json").read_text()), w.observations
    )
    res = check(BeliefGraph(w), cover)
    assert res.sufficient is expected
    if expected:
        assert simulate(res.plan) is None


def test_motivating_distance_sensor_is_an_overlapping_cover():
    w = load_world(MOTIV / "harmful.json")
    cover = parse_cover(
        json.loads((MOTIV / "sensors" / "distance.json").read_text()), w.observations
    )
    assert any(a & b for i, a in enumerate(cover) for b in cover[i + 1 :])


def test_sensor_map_input_equals_cover_input():
    ys = ("a", "b", "c")
    assert parse_cover({"a": [1], "b": [1, 2], "c": ["x"]}, ys) == from_labels(
        [["a", "b"], ["b"], ["c"]], ys
    )


@pytest.mark.parametrize(
    "doc", [[["a"]], [["a"], ["nope"]], [[]], {"a": [1]}, {"a": [], "b": [1]}, "text"]
)
def test_bad_covers_are_input_errors(doc):
    with pytest.raises(InputError):
        parse_cover(doc, ("a", "b"), source="c.json")


def test_check_cli_exit_codes_and_json(tmp_path):
    door = str(next(p for p, _ in REFS if p.name == "door.json"))
    good, bad, broken = tmp_path / "g.json", tmp_path / "b.json", tmp_path / "x.json"
    good.write_text('[["a"], ["b"]]')
    bad.write_text('{"a": [1], "b": [1]}')
    broken.write_text('[["a"]]')
    p = jpsd_cli("check", door, "--cover", str(good), "--format", "json")
    assert p.returncode == 0
    out = json.loads(p.stdout)
    assert out["sufficient"] and out["plan"]["initial"] == "{pL,pR}"
    p = jpsd_cli("check", door, "--cover", str(bad))
    assert p.returncode == 1 and "does NOT suffice" in p.stdout
    p = jpsd_cli("check", door, "--cover", str(broken))
    assert p.returncode == 2 and "does not cover Y" in p.stderr


# -- property tests on random worlds -------------------------------------------

worlds = st.builds(
    lambda n, k, seed: world_from_dict(random_world(n, k, seed=seed)),
    st.integers(3, 7),
    st.integers(2, 3),
    st.integers(0, 10_000),
)


def _random_cover(data, n):
    full = (1 << n) - 1
    fam = data.draw(st.sets(st.integers(1, full), min_size=1, max_size=full))
    if not covers_all(fam, full):
        fam = set(fam) | {full}
    return tuple(sorted(fam))


@settings(max_examples=60)
@given(worlds, st.data())
def test_sufficiency_closed_under_sub_covers(world, data):
    g = BeliefGraph(world)
    n = len(world.observations)
    cover = _random_cover(data, n)
    full = (1 << n) - 1
    if suffices(g, cover):
        for i in range(len(cover)):
            sub = cover[:i] + cover[i + 1 :]
            if sub and covers_all(sub, full):
                assert suffices(g, sub)


@settings(max_examples=60)
@given(worlds, st.data())
def test_returned_plans_reach_the_goal_in_every_execution(world, data):
    g = BeliefGraph(world)
    cover = _random_cover(data, len(world.observations))
    res = check(g, cover)
    if res.sufficient:
        assert simulate(res.plan) is None
    else:
        assert res.reason


@settings(max_examples=25)
@given(worlds)
def test_finest_sensor_decides_like_brute_force_on_small_worlds(world):
    # brute force and the checker agree that some cover suffices iff the finest does
    g = BeliefGraph(world)
    n = len(world.observations)
    finest = tuple(1 << i for i in range(n))
    sols, upper = brute_force(g)
    assert bool(sols) == suffices(g, finest)
    for u in upper:
        assert suffices(g, tuple(u))


def test_a_plan_thousands_of_steps_deep_prints_without_recursion():
    """A 3 000-step corridor: the plan's text is walked with a stack (the report and
    ``check`` print it; recursion stopped at Python's limit)."""
    from jpsd.sensing.certify import certified_check
    from jpsd.world.model import world_from_dict

    n = 3000
    obs = [f"c{i}" for i in range(n)] + ["G"]
    edges = [e for i in range(n) for e in (
        {"from": f"c{i}", "to": f"t{i}", "labels": ["y"]},
        {"from": f"t{i}", "to": obs[i + 1], "labels": ["go"]},
    )]  # fmt: skip
    acts = [f"t{i}" for i in range(n)]
    w = world_from_dict({"observation_vertices": obs, "action_vertices": acts, "edges": edges,
                         "initial": ["c0"], "goal": ["G"]})  # fmt: skip
    lines = certified_check(w, [1])[0].plan.lines()
    assert len(lines) == 2 * n + 1 and lines[-1].strip().endswith("goal")
    assert lines[1] == "  sees {y} -> {t0}  do go" and lines[2].startswith("    -> {c1}")
