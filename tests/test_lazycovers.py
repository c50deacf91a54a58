"""Upper covers on the oracle engine (lazy local sets, no all-sensors graph) against the
reference answers, the local engine, brute force and the solver-free re-check."""

import json

import pytest
from helpers import brute_force, canon, jpsd_cli, random_worlds, reference_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.search.engine import Enumeration
from jpsd.search.lazycovers import LazyEnumeration
from jpsd.search.reference import verify_upper
from jpsd.sensing.beliefs import BeliefGraph, submasks
from jpsd.sensing.checker import suffices
from jpsd.sensing.families import join, maximal_sets
from jpsd.world.generators import global_localisation
from jpsd.world.model import load_world, world_from_dict

PLAIN = [(p, a) for p, a in reference_worlds() if not load_world(p).stipulations]
IDS = [f"{p.parent.name}/{p.name}" for p, _ in PLAIN]


def _lazy(world, **kw):
    run = LazyEnumeration(world, **kw)
    got = list(run)
    return run, got


@pytest.mark.parametrize("path,answers", PLAIN, ids=IDS)
def test_the_reference_answers(path, answers):
    world = load_world(path)
    run, got = _lazy(world)
    assert run.complete
    assert canon(r.sets for r in got) == canon(answers["none"])
    for r in got:
        assert verify_upper(world, r.conflicts)


def _members(conflicts, n):
    full = (1 << n) - 1
    return frozenset(s for m in maximal_sets(conflicts, full) for s in submasks(m))


@settings(max_examples=40)
@given(random_worlds(labels=(2, 4)))
def test_brute_force_and_the_local_engine_on_random_worlds(world):
    n = len(world.observations)
    run, got = _lazy(world)
    assert run.complete
    mine = {_members(r.conflicts, n) for r in got}
    _, upper = brute_force(BeliefGraph(world))
    assert mine == {frozenset(u) for u in upper}
    local = {tuple(sorted(r.conflicts)) for r in Enumeration(world)}
    assert {tuple(sorted(r.conflicts)) for r in got} == local


def test_small_global_localisation_worlds_equal_the_all_sensors_engine():
    """The 4x4 / 8-colour world of issue 32, and two more of the family."""
    for n, w, h, seed in [(8, 4, 4, 3), (6, 4, 3, 1), (7, 4, 3, 2)]:
        world = world_from_dict(global_localisation(n, seed=seed, width=w, height=h))
        run, got = _lazy(world)
        local = Enumeration(world)
        want = {tuple(sorted(r.conflicts)) for r in local}
        assert run.complete and local.complete
        assert {tuple(sorted(r.conflicts)) for r in got} == want, (n, seed)
        for r in got:
            assert verify_upper(world, r.conflicts)


def test_growth_jumps_to_the_coarsest_family_its_cores_allow():
    """Among harmful walls (24 upper covers), growths jump straight to the coarsest family
    the known cores allow and often win (so this test can fail if jumps break), and
    traps resting on assumed losers are checked alone into cores for later growths;
    growths from many conflicts first build a sufficient family up from the traps of
    coarser ones. The list is still the all-sensors engine's, each cover re-checked."""
    world = world_from_dict(global_localisation(12, seed=1, width=5, height=4, harmful_walls=True))
    run, got = _lazy(world)
    assert run.complete
    jumps = run.stats["growth_jumps"]
    assert 0 < jumps["won"] <= jumps["tried"], jumps
    assert run.stats["cores_alone"] > 0, run.stats
    assert run.stats["progress"]["checks"] > 0, run.stats
    want = {tuple(sorted(r.conflicts)) for r in Enumeration(world)}
    assert {tuple(sorted(r.conflicts)) for r in got} == want
    for r in got:
        assert verify_upper(world, r.conflicts)


@settings(max_examples=30)
@given(random_worlds(labels=(2, 4)))
def test_building_up_before_every_growth_keeps_the_answers(world):
    """With build-up before every growth (not only from many conflicts), the answers are
    the local engine's, each re-checked sufficient and maximal: a growth started from a
    family that does not suffice would report one that fails."""
    import jpsd.search.lazycovers as lc

    saved = lc.PROGRESS_FROM
    lc.PROGRESS_FROM = -1
    try:
        run, got = _lazy(world)
    finally:
        lc.PROGRESS_FROM = saved
    assert run.complete
    if got:
        assert run.stats["progress"]["checks"] + run.stats["progress"]["refused"] > 0
    for r in got:
        assert verify_upper(world, r.conflicts)
    local = {tuple(sorted(r.conflicts)) for r in Enumeration(world)}
    assert {tuple(sorted(r.conflicts)) for r in got} == local


def test_the_first_growth_refuses_by_the_failed_seeds_cores():
    """The 4x4 / 8-colour world: seeds fail before one suffices, and their cores (each
    fatal on its own, re-checked solver-free: the finest sensor with the core's sets
    merged fails) refuse trials of the first growth with no check; the list is still the
    all-sensors engine's."""
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    run, got = _lazy(world)
    assert run.complete
    cores = run.setting.seed_cores
    assert cores and run.stats["growth_refused"]["seed cores"] > 0, run.stats
    g = BeliefGraph(world)
    n = len(world.observations)
    for core in cores:
        assert not suffices(g, tuple(sorted({*core, *(1 << i for i in range(n))}))), core
    want = {tuple(sorted(r.conflicts)) for r in Enumeration(world)}
    assert {tuple(sorted(r.conflicts)) for r in got} == want
    for r in got:
        assert verify_upper(world, r.conflicts)


def test_a_refused_first_growth_trial_is_split_by_the_core_that_refused_it():
    """The 4x4 / 8-colour world, seed 1: a chunk of conflicts whose dropping holds a failed
    seed's core is split by that core (the conflicts inside its sets come back first), not
    halved; the list is still the all-sensors engine's, each cover re-checked."""
    world = world_from_dict(global_localisation(8, seed=1, width=4, height=4))
    run, got = _lazy(world)
    assert run.complete and run.stats["growth_blamed"]["cores"] > 0, run.stats
    want = {tuple(sorted(r.conflicts)) for r in Enumeration(world)}
    assert {tuple(sorted(r.conflicts)) for r in got} == want
    for r in got:
        assert verify_upper(world, r.conflicts)


def test_join_and_maximal_sets():
    # {0,1} joins a family whose conflicts are {0,1} and {1,2}: {0,1,2} holds {1,2}, so
    # only {0,1,3} comes in
    assert join([0b0011, 0b0110], 0b0011, 0b1111) == (0b0110, 0b1011)
    assert sorted(maximal_sets([0b0110, 0b1011], 0b1111)) == sorted([0b0011, 0b1101, 0b1010])
    # a wide conflict {0,1,2} and a pair {0,3}: with 0, one of 1 and 2 and never 3
    assert sorted(maximal_sets([0b0111, 0b1001], 0b1111)) == [0b0011, 0b0101, 0b1110]


def test_the_command_line_where_no_all_sensors_graph_fits(tmp_path):
    """24 colours, every cell a start: the refusal "a belief sees more than 20
    observations" is gone; upper covers stream, each re-checked here."""
    doc = global_localisation(24, seed=0, width=6, height=6)
    w = tmp_path / "g24.json"
    w.write_text(json.dumps(doc))
    p = jpsd_cli("enumerate", w, "--time-limit", "20", "--limit", "1", "--format", "json")
    out = json.loads(p.stdout)
    assert p.returncode == 3 and out["stopped_by"] == "limit", p.stderr  # --limit: partial
    assert len(out["covers"]) == 1 and "sets" not in out["covers"][0]
    ys = doc["observations"]
    world = world_from_dict(doc)
    ks = [sum(1 << ys.index(y) for y in k) for k in out["covers"][0]["conflicts"]]
    assert verify_upper(world, ks)
    assert "oracle" in out["stats"]["engine"]
    text = jpsd_cli("enumerate", w, "--time-limit", "20", "--limit", "1").stdout
    assert "must " in text and "every other merge is fine" in text
    bad = jpsd_cli("enumerate", w, "--engine", "oracle", "--outputs", "3")
    assert bad.returncode == 2 and "plain upper covers" in bad.stderr


def test_count_over_the_oracle_engines_upper_covers():
    """Inclusion–exclusion over the lazily found upper covers equals the local engine's
    count; on a world past the all-sensors graph, ``count`` takes that way by itself."""
    import time

    from jpsd.search.engine import _count_lazily, count_covers

    for n, w, h, seed in [(8, 4, 4, 3), (6, 4, 3, 1)]:
        world = world_from_dict(global_localisation(n, seed=seed, width=w, height=h))
        lazy = _count_lazily(world, None, time.perf_counter(), {})
        local = count_covers(world)
        assert lazy.complete and lazy.count == local.count
        assert (
            _count_lazily(world, 3, time.perf_counter(), {}).count
            == count_covers(world, outputs=3).count
        )
    big = world_from_dict(global_localisation(12, seed=1, width=5, height=5))
    res = count_covers(big, time_limit=60)
    assert res.complete and "oracle engine" in res.method and res.count > 0


def test_the_numbers_of_an_upper_cover_mean_one_thing():
    """Issue 33 item 7: the text counts the largest readings (the sensor a user builds) and
    calls the count of every member ``sets``; the member count equals a brute-force count
    on either side of |Y| = 16."""

    from jpsd.sensing.results import members_count

    for mx in ([0b011, 0b110], [0b111], [0b1011, 0b0111, 0b1100]):
        brute = {s for m in mx for s in submasks(m)}
        assert members_count(mx) == len(brute)
    assert members_count([1 << i for i in range(20)]) is None  # past 16 sets
    p = jpsd_cli("enumerate", "tests/data/reference/door.json")
    assert "largest readings=2 sets=2 (with every subset)" in p.stdout
    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    _, got = _lazy(world)
    local = list(Enumeration(world))
    assert got[0].properties["outputs"] == local[0].properties["outputs"]


_small_families = st.lists(st.lists(st.integers(1, 31), max_size=4), min_size=1, max_size=4)


def _family(conflicts):
    return {g for g in range(1, 32) if not any(not k & ~g for k in conflicts)}


@settings(max_examples=200)
@given(_small_families, _small_families)
def test_coarser_than_a_failed_family_means_every_set_of_it(failed, trials):
    """Growth skips a trial coarser than a family that failed: the test on conflicts is
    exactly "every set the failed family allows, this one allows" (|Y| = 5, all sets),
    trial after trial, with the witnesses kept from one trial to the next."""
    from jpsd.search.refusals import FailedFamilies

    known = FailedFamilies()
    for a in failed:
        known.add(a)
    for b in trials:
        want = any(_family(a) <= _family(b) for a in failed)
        assert known.below(b) == want


@settings(max_examples=200)
@given(st.lists(st.lists(st.integers(1, 31), min_size=1, max_size=3), max_size=3), _small_families)
def test_a_family_holds_a_core_when_it_holds_each_of_its_sets(cores, trials):
    """A trial holding every set of a core fails unasked: the test, trial after trial with
    the witnesses kept, is exactly "each set of some core holds no conflict"."""
    from jpsd.search.refusals import held_core as _held

    seen: dict = {}
    for b in trials:
        held = [tuple(c) for c in cores if all(r in _family(b) for r in c)]
        # the core named is the first held (the growth's blame for a refused trial), with
        # the witnesses kept or not
        assert _held(b, cores, seen) == (held[0] if held else None)
        assert _held(b, cores) == (held[0] if held else None)


_conflict_lists = st.lists(st.integers(1, 127).filter(lambda k: k.bit_count() >= 2), max_size=9)


@settings(max_examples=300)
@given(_conflict_lists)
def test_maximal_sets_are_the_largest_sets_holding_no_conflict(conflicts):
    """Brute force over every subset of |Y| = 7 (wide conflicts mixed with pairs)."""
    full = 127
    free = [g for g in range(1, full + 1) if not any(not k & ~g for k in conflicts)]
    want = {g for g in free if not any(h != g and not g & ~h for h in free)}
    assert set(maximal_sets(conflicts, full)) == want


@settings(max_examples=300)
@given(_conflict_lists)
def test_the_partition_below_a_family_lies_below_it(conflicts):
    """Its blocks cover Y, are disjoint and hold no conflict; its conflicts are the pairs
    across blocks (so its family is every subset of a block)."""
    from jpsd.sensing.families import partition_below

    full = 127
    pairs = partition_below(conflicts, full)
    blocks = maximal_sets(pairs, full)
    assert sum(blocks) == full and all(not a & b for a in blocks for b in blocks if a != b)
    assert not any(not k & ~b for k in conflicts for b in blocks)


def test_a_partition_below_a_found_cover_is_not_grown_again(monkeypatch):
    """A seed left undecided is decided by a partition below it; where that partition lies
    inside an upper cover already found, growth could end there again, so the seed is
    left undecided instead (blocked alone)."""
    from jpsd.search.lazycovers import LazyUpperCovers
    from jpsd.sensing.families import partition_below
    from jpsd.sensing.oracle import Undecided

    world = world_from_dict(global_localisation(8, seed=3, width=4, height=4))
    setting = LazyUpperCovers(world)
    seed = tuple(sorted(1 << a | 1 << b for a in range(8) for b in range(a + 1, 8)))
    finer = partition_below(seed, setting.full)  # the finest partition: it suffices here
    real = setting.decide
    calls: list[int] = []

    def decide(conflicts, **assume):
        calls.append(1)
        if len(calls) % 2:  # the seed's own check, each time
            raise Undecided("as if past the belief bounds")
        return real(conflicts, **assume)

    monkeypatch.setattr(setting, "decide", decide)
    assert setting.check(seed).sufficient and setting._instead == (seed, finer)
    setting.upper.append(())  # the blind sensor found: every partition lies inside it
    assert setting.check(seed).sufficient is None and setting._instead is None


def test_a_cover_with_more_readings_than_a_check_lists_is_reported():
    """A family read belief by belief may suffice with more than MAX_READINGS readings
    over Y (13 disjoint pairs apart: 8 192); its report lists them, and says "too many to
    print" for the largest readings rather than failing."""
    from jpsd.sensing.beliefs import Dynamics
    from jpsd.sensing.families import ConflictFamily
    from jpsd.sensing.results import LazyResult

    world = world_from_dict(global_localisation(26, seed=0, width=6, height=5))
    pairs = tuple(0b11 << 2 * i for i in range(13))
    res = LazyResult(
        world, ConflictFamily(pairs, (1 << len(world.observations)) - 1), Dynamics(world), 0.0
    )
    assert len(res.cover) == 2**13 and res.maximal() is None
    assert res.conflicts == pairs


def _growth_checked_against_the_exhaustive_check(world, monkeypatch):
    """Run the engine with every seed's and growth trial's verdict compared with the
    exhaustive check's, and every proof kept after it checked to win under that family
    (the checker on the sensor's own graph; a proof's belief outside that graph, such as
    a lemma's, by a search with nothing assumed) and to rest on kept proofs and goals."""
    import copy

    from jpsd.search.lazycovers import LazyUpperCovers, Proofs
    from jpsd.sensing.adversary import Win, adversary_search
    from jpsd.sensing.beliefs import GOAL, Dynamics
    from jpsd.sensing.checker import check
    from jpsd.sensing.exhaustive import decide_exhaustive
    from jpsd.sensing.oracle import Oracle

    full = (1 << len(world.observations)) - 1
    seen = {"trials": 0, "seeds": 0, "kept": 0, "assumed": 0}
    dyn = Dynamics(world)

    def all_win(conflicts, proofs):
        sets = maximal_sets(conflicts, full)
        graph = BeliefGraph(world, cover=sets)
        winning = {graph.beliefs[i].mask for i in check(graph, sets).winning}
        for m, rests in proofs.rests.items():
            assert all(t in proofs.rests or dyn.classify(t)[0] == GOAL for t in rests)
            if m in graph.index:
                assert m in winning, (conflicts, m)
            else:
                assert isinstance(adversary_search(dyn, sets, 10**6, root=m), Win)
            seen["kept"] += 1

    def truth(conflicts):
        return decide_exhaustive(Oracle(world), maximal_sets(conflicts, full)).sufficient

    revise, decide_seed = LazyUpperCovers._revise, LazyUpperCovers.check

    def checked(self, trial, now, proofs, lost):
        v, drop, new = revise(self, trial, now, proofs, lost)
        assert v.sufficient == truth(trial), trial
        seen["trials"] += 1
        seen["assumed"] += len(proofs.rests.keys() - drop)
        if v.sufficient:
            after = copy.copy(proofs)
            after.rests, after.ys = dict(proofs.rests), dict(proofs.ys)
            Proofs.update(after, drop, new)
            all_win(trial, after)
        return v, drop, new

    def seed_checked(self, point):
        v = decide_seed(self, point)
        if v.sufficient is not None and self._instead is None:
            assert v.sufficient == truth(point), point
            seen["seeds"] += 1
        if self._seeds is not None:
            all_win(*self._seeds)
        return v

    monkeypatch.setattr(LazyUpperCovers, "_revise", checked)
    monkeypatch.setattr(LazyUpperCovers, "check", seed_checked)
    run, got = _lazy(world)
    assert run.complete
    for r in got:
        assert verify_upper(world, r.conflicts)
    return seen


@settings(max_examples=40, deadline=None)
@given(random_worlds(vertices=(6, 14), labels=(4, 6)))
def test_growth_trials_read_the_proofs_they_keep(world):
    with pytest.MonkeyPatch.context() as mp:
        _growth_checked_against_the_exhaustive_check(world, mp)


def test_growth_trials_assume_proofs_on_a_global_localisation_world(monkeypatch):
    """A robot that may start anywhere, among harmful walls (24 upper covers): growth
    trials assume kept proofs (so this test can fail), each verdict is the exhaustive
    check's, each kept proof wins."""
    world = world_from_dict(global_localisation(12, seed=1, width=5, height=4, harmful_walls=True))
    seen = _growth_checked_against_the_exhaustive_check(world, monkeypatch)
    assert seen["trials"] > 10 and seen["seeds"] > 10, seen
    assert seen["kept"] > 0 and seen["assumed"] > 0, seen


def test_a_growth_stopped_on_the_way_names_the_sufficient_sensor_it_had(monkeypatch, tmp_path):
    """Stopped in the middle of a growth (here: the time limit at the run's second growth
    trial), the run still knows a sufficient sensor: the family coarsened so far. It is given as
    ``unfinished`` (conflicts in labels, not proved maximal), suffices on the solver-free
    re-check, lies above the seed growth began from, and is none of the covers found."""
    import jpsd.search.lazycovers as lc
    from jpsd.errors import TimeLimit
    from jpsd.report.reporters import JsonReporter
    from jpsd.sensing.certify import certified_check

    world = world_from_dict(global_localisation(12, seed=1, width=5, height=4, harmful_walls=True))
    started: list[tuple[int, ...]] = []
    trials = [0]
    grow, revise = lc.LazyUpperCovers._grow, lc.LazyUpperCovers._revise

    def _grow(self, point, verdict):
        started.append(point)
        return grow(self, point, verdict)

    def _revise(self, *a, **k):
        trials[0] += 1
        if trials[0] == 2:
            raise TimeLimit("growth")
        return revise(self, *a, **k)

    monkeypatch.setattr(lc.LazyUpperCovers, "_grow", _grow)
    monkeypatch.setattr(lc.LazyUpperCovers, "_revise", _revise)
    run, got = _lazy(world)
    assert run.stop_reason == "time limit" and started
    ks = run.setting.unfinished
    assert ks is not None and ks not in run.covers
    full = (1 << len(world.observations)) - 1
    assert certified_check(world, maximal_sets(ks, full))[0].sufficient
    # coarser than (or the same as) the seed: each of its conflicts holds one of the seed's
    assert all(any(not c & ~k for c in started[-1]) for k in ks)
    ys = world.observations
    assert run.unfinished == {
        "conflicts": [[ys[y] for y in range(len(ys)) if k >> y & 1] for k in ks],
        "maximal": False,
    }
    out: list[str] = []
    rep = JsonReporter(out.append, sets=None)
    rep.head(world, run, "upper", {})
    for i, item in enumerate(got, 1):
        rep.cover(i, item)
    rep.tail(run, len(got), "upper")
    doc = json.loads("".join(out))
    assert doc["complete"] is False and doc["unfinished"] == run.unfinished
    # and the command line says it, in words and in JSON
    w = tmp_path / "hw.json"
    w.write_text(json.dumps(global_localisation(12, seed=1, width=5, height=4, harmful_walls=True)))
    trials[0] = 0
    p = jpsd_cli("enumerate", w, "--engine", "oracle")
    assert p.returncode == 3 and "stopped while coarsening a sufficient sensor" in p.stdout
    assert "must " in p.stdout.split("coarsening")[1], p.stdout
    trials[0] = 0
    p = jpsd_cli("enumerate", w, "--engine", "oracle", "--format", "json")
    doc = json.loads(p.stdout)
    assert p.returncode == 3 and doc["unfinished"]["maximal"] is False
    assert doc["unfinished"]["conflicts"] == run.unfinished["conflicts"]
    # and the report's page for worlds past the all-sensors graph
    from jpsd.runtime.run import Budget
    from jpsd.tasks import page as report_page

    trials[0] = 0
    page, data = report_page._oracle_page(world, "(a test)", Budget(60, False), 1000)
    assert data["unfinished"] == run.unfinished and "None yet" in page
    assert "A sufficient sensor was reached on the way to one" in page
    # and a batch run's record of the world
    import time

    from jpsd.batch.task import _lazy_upper

    trials[0] = 0
    rec = _lazy_upper(world, {"backend": "sat", "name": "hw.json"}, {}, time.perf_counter(), {})
    assert rec["status"] == "time-out" and rec["unfinished"] == run.unfinished
