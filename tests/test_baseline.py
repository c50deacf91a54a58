import json
import subprocess
import sys

import pytest
from helpers import REF, brute_force, canon, jpsd_cli, reference_worlds
from hypothesis import given, settings
from hypothesis import strategies as st
from test_engine import VARIANTS

from jpsd.search.baseline import explicit_search
from jpsd.search.engine import Enumeration
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import satisfies
from jpsd.sensing.covers import to_labels
from jpsd.world.generators import random_world
from jpsd.world.model import load_world, world_from_dict

HAND = [(p, a) for p, a in reference_worlds() if p.parent == REF]


@pytest.mark.parametrize("path,answers", HAND, ids=[p.name for p, _ in HAND])
def test_baseline_reproduces_hand_made_reference_worlds(path, answers):
    w = load_world(path)
    r = explicit_search(w, time_limit=30)
    assert r.complete
    assert canon(to_labels(c, w.observations) for c in r.covers) == canon(answers["none"])


RANDOM = [
    (p, v, want)
    for p, a in reference_worlds()
    if p.parent != REF and p.stem.rsplit("-", 1)[1] in ("0", "1", "2", "3", "4", "5")
    for v, want in sorted(a.items())
    if v != "count"
]


def test_baseline_agrees_with_reference_where_feasible():
    finished = 0
    for path, variant, want in RANDOM:
        w = load_world(path)
        r = explicit_search(w, VARIANTS[variant], time_limit=0.5)
        if r.complete:
            finished += 1
            got = canon(to_labels(c, w.observations) for c in r.covers)
            assert got == canon(want), (path.name, variant)
    assert finished >= 20  # the feasible part must be real, not empty


worlds = st.builds(
    lambda n, k, seed: world_from_dict(random_world(n, k, seed=seed, n_actions=2)),
    st.integers(2, 5),
    st.integers(2, 3),
    st.integers(0, 10_000),
)


@settings(max_examples=40)
@given(worlds, st.sampled_from(sorted(VARIANTS)))
def test_baseline_equals_engine_equals_brute_force(world, variant):
    c = VARIANTS[variant]
    g = BeliefGraph(world)
    r = explicit_search(world, c, time_limit=5, graph=g)
    if not r.complete:
        return
    _, upper = brute_force(g, lambda cov: satisfies(cov, c, world))
    engine = {frozenset(x.cover) for x in Enumeration(world, c, graph=g)}
    assert {frozenset(x) for x in r.covers} == set(upper) == engine


def test_literal_reading_of_projection_finds_nothing():
    # Read literally, the paper's projection keeps ∅ (G ∩ D for a G missing D), and
    # then no cover survives even on the door world, which SPEC solves with {a},{b}.
    w = load_world(REF / "door.json")
    from jpsd.search.baseline import ExplicitSearch

    assert ExplicitSearch(w, literal_projection=True).run().covers == []
    assert explicit_search(w).covers == [(1, 2)]


def test_baseline_time_limit_reports_not_finished():
    w = load_world(REF / "random5" / "rand-10-5-1.json")
    r = explicit_search(w, time_limit=0.2)
    assert not r.complete and r.tree_vertices > 0


def test_compare_cli():
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "jpsd",
            "compare",
            str(REF / "two-routes.json"),
            "--format",
            "json",
        ],
        capture_output=True,
        text=True,
    )
    out = json.loads(p.stdout)
    assert p.returncode == 0 and out["agree"] is True and out["baseline"]["upper_covers"] == 2
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "jpsd",
            "compare",
            str(REF / "random5" / "rand-10-5-1.json"),
            "--time-limit",
            "0.3",
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 3 and "NOT FINISHED" in p.stdout


def test_compare_says_which_was_faster_even_when_one_took_no_time():
    """A tiny world's baseline can take 0.1 ms against the engine's 50 ms: the ratio
    rounded to 0.0, and the text divided by it (found by a command sweep over random
    worlds). Under a millisecond there is no ratio worth printing."""
    from jpsd.cli.enumerate import _speed_words

    assert _speed_words(0.0001, 0.05) == "baseline faster (under a millisecond)"
    assert _speed_words(0.05, 0.0) == "engine faster (under a millisecond)"
    assert _speed_words(0.0, 0.0) == "level"
    assert _speed_words(2.0, 1.0) == "engine 2x faster"
    assert _speed_words(1.0, 4.0) == "baseline 4x faster"
    assert _speed_words(0.01, 5.0) == "baseline 500x faster"  # rounded to 0.0 before
    p = jpsd_cli("compare", REF / "door.json")
    assert p.returncode == 0 and "faster" in p.stdout and "agree" in p.stdout
