"""The local engine (SPEC section 9) against the general engine, brute force and the checker."""

import json
import time

import pytest
from helpers import brute_force, canon, jpsd_cli, random_worlds, reference_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.search.distinguish import distinctions, essential_distinctions, fatal_merges
from jpsd.search.engine import Enumeration
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import suffices
from jpsd.sensing.covers import maximal_members, minimal_nonmembers, normalize, properties
from jpsd.sensing.families import ConflictFamily
from jpsd.sensing.local import LocalSets, is_local_upper
from jpsd.world.generators import grid_localisation, random_world
from jpsd.world.model import load_world, world_from_dict

PLAIN = [(p, a) for p, a in reference_worlds() if not load_world(p).stipulations]
IDS = [f"{p.parent.name}/{p.name}" for p, _ in PLAIN]


def _both(world, backend="sat"):
    g = BeliefGraph(world)
    loc = Enumeration(world, graph=g, backend=backend)
    got = list(loc)
    gen = list(Enumeration(world, graph=g, backend=backend, engine="general"))
    assert loc.engine == "local" and loc.complete
    return g, loc, got, gen


def _agree(world, backend="sat"):
    g, loc, got, gen = _both(world, backend)
    assert canon(r.sets for r in got) == canon(r.sets for r in gen)
    ls = loc.enc.local_sets
    for r in got:
        explicit = r.cover
        assert explicit == normalize(explicit)  # members come out in output order
        assert is_local_upper(g, ls, r.local.local)
        # conflicts, maximal sets and properties read from the local form equal
        # the ones computed from the explicit sets
        assert r.conflicts == minimal_nonmembers(explicit)
        assert r.maximal(10**6) == maximal_members(explicit)
        assert r.properties == properties(explicit, world)
        # the local part is the explicit cover cut down to L
        assert set(r.local.local) == set(explicit) & ls.members
    return got


@pytest.mark.parametrize("path,answers", PLAIN, ids=IDS)
def test_local_equals_general_and_reference(path, answers):
    got = _agree(load_world(path))
    assert canon(r.sets for r in got) == canon(answers["none"])


@pytest.mark.parametrize("path,answers", PLAIN[::7], ids=IDS[::7])
def test_local_cpsat_equals_sat(path, answers):
    w = load_world(path)
    a = {r.local.local for r in Enumeration(w, backend="cpsat")}
    b = {r.local.local for r in Enumeration(w, backend="sat")}
    assert a == b


worlds = random_worlds()


@settings(max_examples=40)
@given(worlds)
def test_local_equals_general_on_random_worlds(world):
    _agree(world)


def _brute(world):
    g = BeliefGraph(world)
    _, upper = brute_force(g)
    return g, [set(u) for u in upper]


@settings(max_examples=25)
@given(
    st.builds(
        lambda n, k, seed: world_from_dict(random_world(n, k, seed=seed, n_initial=3)),
        st.integers(3, 8),
        st.integers(2, 4),
        st.integers(0, 10_000),
    )
)
def test_conflicts_and_distinctions_match_brute_force(world):
    g, upper = _brute(world)
    ls = LocalSets(g)
    full = g.full_y
    # conflicts: minimal sets outside each brute-force upper cover, all inside L
    for u in upper:
        mins = {
            m
            for m in range(1, full + 1)
            if m not in u
            and all(m ^ (1 << i) in u for i in range(m.bit_length()) if m >> i & 1 and m ^ (1 << i))
        }
        assert mins <= ls.members
        assert set(ConflictFamily.of(ls, u & ls.members).conflicts) == mins
    d = distinctions(world)
    if not upper:
        assert d.hopeless and d.essential == [] and d.free == []
        return
    in_none = {s for s in ls.sets if not any(s in u for u in upper)}
    minimal = {s for s in in_none if not any(o != s and o & s == o for o in in_none)}
    assert set(d.essential) == minimal
    in_all = {s for s in ls.sets if all(s in u for u in upper)}
    maximal = {s for s in in_all if not any(o != s and o & s == s for o in in_all)}
    assert set(d.free) == maximal and d.complete
    # every "why" ends where the merged reading loses
    for k, trail in d.why.items():
        assert "shows {" + ",".join(g.labels_of(k)) + "}" in "\n".join(trail)


@settings(max_examples=30)
@given(worlds, st.data())
def test_check_agrees_with_the_upper_covers_conflicts(world, data):
    """A cover suffices iff, for some upper cover, none of its sets holds a conflict."""
    g = BeliefGraph(world)
    uppers = [r.local for r in Enumeration(world, graph=g)]
    full = g.full_y
    fam = data.draw(st.sets(st.integers(1, full), min_size=1, max_size=6))
    fam |= {1 << i for i in range(full.bit_length())}  # a cover of Y
    cover = normalize(fam)
    expect = any(all(u.contains(m) for m in cover) for u in uppers)
    assert suffices(g, cover) == expect
    merges = fatal_merges(g, cover)
    if expect or not uppers:
        assert merges == []
    else:
        # the merges alone (finest sensor elsewhere) are fatal, and each one is needed
        ls = LocalSets(g)
        assert merges and not suffices(g, ls.down_closure(merges))
        for m in merges:
            rest = [o for o in merges if o != m]
            assert suffices(g, ls.down_closure(rest))
        assert all(any(m & c == m for c in cover) for m in merges)


def _grid(n, seed, w, h, tmp_path):
    doc = grid_localisation(n, seed=seed, width=w, height=h, n_starts=4)
    p = tmp_path / f"grid{n}.json"
    p.write_text(json.dumps(doc))
    return p


def test_y24_enumerate_holds_its_time_limit_and_writes_valid_json(tmp_path):
    world = _grid(24, 2000, 8, 7, tmp_path)
    t0 = time.perf_counter()
    p = jpsd_cli("enumerate", str(world), "--format", "json", "--time-limit", "3")
    took = time.perf_counter() - t0
    doc = json.loads(p.stdout)
    assert took < 3 + 2 + 2  # the limit, 2 s slack, and interpreter start-up
    assert doc["stats"]["engine"] == "local" and doc["covers"]
    c = doc["covers"][0]
    assert "sets" not in c and c["conflicts"] and c["properties"]["outputs"] > 1000
    assert p.returncode in (0, 3)


def test_y24_general_path_refuses_in_one_line(tmp_path):
    world = _grid(24, 2000, 8, 7, tmp_path)
    p = jpsd_cli("enumerate", str(world), "--all", "--limit", "1")
    assert p.returncode == 2 and p.stdout == ""
    line = p.stderr.strip()
    assert "\n" not in line and "--all" in line and "local engine" in line


def test_y32_check_is_fast_and_names_a_fatal_merge(tmp_path):
    world_path = _grid(32, 2000, 9, 8, tmp_path)
    w = load_world(world_path)
    ys = w.observations
    finest = tmp_path / "finest.json"
    finest.write_text(json.dumps({y: [i] for i, y in enumerate(ys)}))
    t0 = time.perf_counter()
    p = jpsd_cli("check", str(world_path), "--cover", str(finest), "--format", "json")
    assert p.returncode == 0 and json.loads(p.stdout)["sufficient"]
    # merge an essential pair: the check fails and names it
    g = BeliefGraph(w)
    k = essential_distinctions(g, LocalSets(g))[0]
    pair = [ys[i] for i in range(len(ys)) if k >> i & 1]
    merged = {y: [0] if y in pair else [i + 1] for i, y in enumerate(ys)}
    bad = tmp_path / "merged.json"
    bad.write_text(json.dumps(merged))
    p = jpsd_cli("check", str(world_path), "--cover", str(bad), "--format", "json")
    out = json.loads(p.stdout)
    assert p.returncode == 1 and not out["sufficient"]
    assert [m["observations"] for m in out["fatal_merges"]] == [pair]
    assert time.perf_counter() - t0 < 20


def test_y32_upper_covers_are_upper_without_expansion(tmp_path):
    w = load_world(_grid(32, 5000, 9, 8, tmp_path))
    run = Enumeration(w, limit=5)
    got = list(run)
    assert got and run.engine == "local"
    for r in got:
        assert is_local_upper(run.graph, run.enc.local_sets, r.local.local)
        assert r.properties["outputs"] is not None
        with pytest.raises(ValueError):
            r.cover  # noqa: B018 - 2^32-sized families are never expanded


def test_time_limit_holds_while_building(tmp_path):
    w = load_world(_grid(32, 5000, 9, 8, tmp_path))
    run = Enumeration(w, time_limit=0.0)
    assert list(run) == [] and not run.complete and run.stop_reason == "time limit"
    assert run.stats.get("stopped_in")


def test_an_enumeration_runs_once():
    from jpsd.world.examples import door

    run = Enumeration(door())
    list(run)
    with pytest.raises(RuntimeError):
        list(run)


@pytest.mark.parametrize("flag", ["contiguous", "width2", "width3"])
def test_per_set_constraints_run_past_16_observations(flag):
    """--contiguous and --width at |Y| = 24: the general encoding over generated candidates.

    Independent check: the constrained upper covers are exactly the maximal
    families "the members of an unconstrained upper cover that meet the
    per-set constraint" (every constrained solution lies below some
    unconstrained upper cover), read off the local engine's conflicts.
    """
    from jpsd.encode.encoding import Encoding
    from jpsd.world.constraints import Constraints

    doc = random_world(40, 24, seed=0, n_initial=3)
    w = world_from_dict(doc)
    g = BeliefGraph(w)
    cons = (
        Constraints(contiguous=True) if flag == "contiguous" else Constraints(width=int(flag[-1]))
    )
    cands = Encoding(g, cons).candidates
    full = g.full_y
    filtered = set()
    for u in Enumeration(w, graph=g):
        fam = frozenset(m for m in cands if u.local.contains(m))
        union = 0
        for m in fam:
            union |= m
        if union == full:
            filtered.add(fam)
    want = {f for f in filtered if not any(f < o for o in filtered)}
    run = Enumeration(w, cons, graph=g)
    got = {frozenset(r.cover) for r in run}
    assert run.complete and run.engine == "general"
    assert got == want
