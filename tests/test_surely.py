"""Probability one decided as plan search first (SPEC section 11): the almost-surely
doomed vertices against an MDP solver written here on the world's edges, and every
answer of the certified check and of the oracle against the plain fixpoint on the
sensor's whole belief-support graph, on random worlds and every partition."""

import json

import pytest
from helpers import jpsd_cli, random_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.sensing.almostsure import check_almost_sure
from jpsd.sensing.beliefs import BeliefGraph, Dynamics
from jpsd.sensing.certify import certified_check
from jpsd.sensing.covers import set_partitions
from jpsd.sensing.oracle import Oracle
from jpsd.sensing.surely import search
from jpsd.sensing.verdicts import Verdict
from jpsd.world.model import world_from_dict


def almost_sure_mdp(world) -> set[str]:
    """The vertices from which a robot that knows its vertex reaches a goal vertex with
    probability 1: observation vertices are chance over their edges, action vertices pick
    a label and chance picks among its edges; the textbook nested fixpoint, on names."""
    obs = set(world.observation_vertices)
    moves: dict[str, list[set[str]]] = {}
    for v in world.vertices:
        edges = world.out_edges[v]
        if v in obs:
            moves[v] = [{t for _, t in edges}] if edges else []
        else:
            labels = {lab for labs, _ in edges for lab in labs}
            moves[v] = [{t for labs, t in edges if lab in labs} for lab in sorted(labels)]
    zone = set(world.vertices)
    while True:
        win = set(world.goal) & zone
        grew = True
        while grew:
            grew = False
            for v in zone - win:
                if any(m <= zone and m & win for m in moves[v]):
                    win.add(v)
                    grew = True
        if win == zone:
            return zone
        zone = win


@settings(max_examples=150, deadline=None)
@given(random_worlds(vertices=(3, 12)))
def test_doomed_surely_is_the_mdp_losing_region(world):
    dyn = Dynamics(world)
    got = set(dyn.names_of_mask(dyn.doomed_surely))
    assert got == set(world.vertices) - almost_sure_mdp(world)
    assert not dyn.doomed_surely & ~dyn.doomed  # doomed surely: doomed in the worst case too


def _covers(world, noisy):
    n = len(world.observations)
    yield from set_partitions(n)
    yield tuple(sorted(noisy | {1 << i for i in range(n)}))


@settings(max_examples=300, deadline=None)
@given(random_worlds(labels=(2, 4)), st.data())
def test_plan_search_first_answers_as_the_whole_graph_fixpoint(world, data):
    """Every partition and a noisy cover: the certified check, and the oracle the lattice
    searches ask, say what the fixpoint on the whole graph says (no pruning, no strong
    plan first); a strong answer found first is a plan re-checked by the strong checker."""
    n = len(world.observations)
    noisy = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=3))
    oracle = Oracle(world, semantics="almost-sure")
    for cover in _covers(world, noisy):
        want = check_almost_sure(BeliefGraph(world, cover=cover), cover).sufficient
        res, graph, verdict = certified_check(world, cover, semantics="almost-sure")
        assert res.sufficient == want, cover
        if verdict is not None:  # the strong plan, re-checked on its own beliefs
            strong = certified_check(world, cover)[0].sufficient
            if len(cover) == 1:  # one reading: the worst case decides both ways
                assert strong == res.sufficient
            else:
                assert res.sufficient and res.plan is not None and strong
        v = oracle.decide(cover)
        assert v.sufficient == want, cover
        assert oracle.decide(cover) is v  # asked again: the kept verdict
        if v.sufficient and v.policy is not None:  # its plan re-checked, no search again
            again = certified_check(world, cover, semantics="almost-sure", known=v)[0]
            assert again.sufficient


def test_a_strong_plan_answers_at_once_and_says_so(tmp_path):
    """The finest sensor of a map where sliding is absent: the strong plan is the answer,
    and the text says that it holds with probability 1."""
    from jpsd.world.importers import grid

    doc = grid.parse_map("....\n.#..\n..#.\n...C\n", "g.txt", starts="all")
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc))
    r = jpsd_cli("check", path, "--cover", "finest", "--semantics", "almost-sure")
    assert r.returncode == 0, r.stderr
    assert "a strong plan, which reaches the goal with probability 1" in r.stdout


def test_a_start_doomed_surely_fails_every_sensor_at_once():
    """A start from which chance may lead to a dead end for good: no merge is to blame
    (the verdict's merged readings are none), and the check names the vertex."""
    world = world_from_dict({
        "name": "cliff", "observation_vertices": ["s", "G", "D"],
        "action_vertices": ["a", "aG"],
        "edges": [{"from": "s", "to": "a", "labels": ["y"]},
                  {"from": "a", "to": "G", "labels": ["go"]},
                  {"from": "a", "to": "D", "labels": ["go"]},
                  {"from": "G", "to": "aG", "labels": ["g"]},
                  {"from": "aG", "to": "G", "labels": ["go"]}],
        "initial": ["s"], "goal": ["G"]})  # fmt: skip
    dyn = Dynamics(world)
    assert set(dyn.names_of_mask(dyn.doomed_surely)) == {"s", "a", "D"}
    finest = (0b01, 0b10)
    got = Oracle(world, semantics="almost-sure").decide(finest)
    assert not got.sufficient and got.trap == ()
    res = certified_check(world, finest, semantics="almost-sure")[0]
    assert not res.sufficient and "probability 1" in res.reason


@settings(max_examples=300, deadline=None)
@given(random_worlds(labels=(2, 4)), st.data())
def test_the_almost_sure_plan_search_answers_as_the_whole_graph(world, data):
    """jpsd.sensing.surely with no budget, on every partition and a noisy cover: it always
    answers, as the fixpoint on the whole graph does; a win's graph is the plan's own
    beliefs (a policy's graph, where the pair fixpoint wins again), a loss's the explored
    beliefs with the frontier taken as won (where the root still loses)."""
    n = len(world.observations)
    noisy = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=3))
    dyn = Dynamics(world)
    for cover in _covers(world, noisy):
        whole = BeliefGraph(world, cover=cover)
        want = check_almost_sure(whole, cover).sufficient
        got = search(world, cover, dyn, budget=None)
        assert got is not None, cover
        res, graph = got
        assert res.sufficient == want, cover
        assert len(graph) <= len(whole) + 1
        if want:
            assert graph.policy and not graph.optimistic
            assert check_almost_sure(graph, cover).sufficient
        else:
            assert not graph.policy  # the explored beliefs, the frontier as won leaves


def test_a_known_plan_that_does_not_reach_the_goal_is_caught():
    """certified_check(known=...) re-checks the verdict's plan on its own graph ("go" may
    slip back, so only chance wins, and no strong plan answers first): a plan
    that keeps the looping action fails the pair fixpoint there, and that is an error,
    never a "suffices"."""

    world = world_from_dict({
        "name": "loop", "observation_vertices": ["s", "G"], "action_vertices": ["a", "aG"],
        "edges": [{"from": "s", "to": "a", "labels": ["y"]},
                  {"from": "a", "to": "G", "labels": ["go"]},
                  {"from": "a", "to": "s", "labels": ["go", "stay"]},
                  {"from": "G", "to": "aG", "labels": ["g"]},
                  {"from": "aG", "to": "G", "labels": ["go"]}],
        "initial": ["s"], "goal": ["G"]})  # fmt: skip
    cover = (0b01, 0b10)

    def stay(mask, actions):
        return [at for at in actions if at[0] == ("stay",)] or actions

    good = Verdict(True, policy="whole")
    assert certified_check(world, cover, semantics="almost-sure", known=good)[0].sufficient
    bad = Verdict(True, policy=stay)
    try:
        certified_check(world, cover, semantics="almost-sure", known=bad)
    except AssertionError as err:
        assert "did not re-check" in str(err)
    else:
        raise AssertionError("a plan that loops forever was taken as a plan")


ROOM = "......\n..C...\n......\n"  # slippery: a move may slide one cell further


def _room():
    """The slippery room, every cell a start, and a sensor of two readings that suffices
    with probability one only."""
    from jpsd.world.importers import grid

    world = world_from_dict(grid.parse_map(ROOM, "<m>", starts="all", slip=True))
    n = len(world.observations)
    return world, Dynamics(world), (0b11, ((1 << n) - 1) ^ 0b11)


def test_subsumption_forgets_into_larger_beliefs_and_the_plan_rechecks():
    """A belief inside an explored one of its kind is forgotten into it (the graph's
    ``rep``): each is strictly inside, of the same kind; the answer is the whole graph's,
    and the re-check of the verdict's plan (``certified_check(known=...)``) runs on the
    chain of remembered beliefs and wins again."""
    world, dyn, cover = _room()
    res, graph = search(world, cover, dyn, budget=None)
    assert res.sufficient
    assert check_almost_sure(BeliefGraph(world, cover=cover), cover).sufficient
    assert graph.rep, "no belief was forgotten: the test world no longer exercises it"
    for small, big in graph.rep.items():
        assert small != big and not small & ~big
        assert dyn.is_obs(small) == dyn.is_obs(big)
        assert small not in graph.index  # every edge into it goes to ``big``
    known = Verdict(True, policy=graph.pick, rep=dict(graph.rep))
    assert certified_check(world, cover, semantics="almost-sure", known=known)[0].sufficient


def test_forgetting_too_much_is_caught_by_the_recheck():
    """The re-check checks the forgetting too: the same plan, with every observation
    belief forgotten into the initial one (the robot learns nothing), does not win."""
    world, dyn, cover = _room()
    _, graph = search(world, cover, dyn, budget=None)
    root = dyn.initial
    forget = {b.mask: root for b in graph.beliefs if b.is_obs and b.mask != root}
    bad = Verdict(True, policy=graph.pick, rep=forget)
    try:
        certified_check(world, cover, semantics="almost-sure", known=bad)
    except AssertionError as err:
        assert "did not re-check" in str(err)
    else:
        raise AssertionError("a plan that forgets every reading was taken as a plan")


def test_a_lattice_search_gives_each_sensor_a_budget_then_undecided():
    """Oracle.decide with probability one (what optimize and --coarsest ask): past the
    plan search's budget the sensor is undecided, never "fails"; within it, the answer."""
    from jpsd.errors import Undecided
    from jpsd.sensing import surely_oracle

    world, dyn, cover = _room()
    oracle = Oracle(world, dyn, semantics="almost-sure")
    oracle._too_large = surely_oracle.TOO_LARGE  # not the small world's whole graph
    oracle.bound = 10
    try:
        oracle.decide(cover)
    except Undecided as err:
        assert "budget of 10 beliefs" in str(err)
    else:
        raise AssertionError("a check past its budget answered")
    assert oracle.undecided == 1
    oracle.bound = None
    assert oracle.decide(cover).sufficient


def test_forgetting_answers_as_the_whole_graph_on_random_slippery_maps():
    """scripts/fuzz_surely.py's campaign, a fast slice: random slippery maps, every cell a
    start, their partitions; the search with forgetting and the oracle say what the
    whole graph's fixpoint says (the script ran 4,712 worlds, 171,190 sensors, at its
    writing)."""
    import importlib.util
    import random
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "scripts" / "fuzz_surely.py"
    spec = importlib.util.spec_from_file_location("fuzz_surely", path)
    fuzz = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fuzz)
    rng = random.Random(7)
    sensors = 0
    for _ in range(80):
        done, bad = fuzz.one_world(rng, most=12)
        assert not bad, bad
        sensors += done
    assert sensors > 200


@settings(max_examples=300, deadline=None)  # (issue 47: 300 worlds, every partition, both)
@given(random_worlds(labels=(2, 4)))
def test_the_exhaustive_twin_answers_as_the_oracle_under_both_semantics(world):
    """decide_exhaustive is the naive twin of Oracle.decide under either semantics: the
    same call, the same verdict on every partition; a probability-one win holds the
    initial belief among its won ones, and a loss among its lost ones."""
    from jpsd.sensing.beliefs import Dynamics
    from jpsd.sensing.exhaustive import decide_exhaustive

    initial = Dynamics(world).initial
    for semantics in ("strong", "almost-sure"):
        for cover in set_partitions(len(world.observations)):
            twin = decide_exhaustive(Oracle(world, semantics=semantics), cover)
            assert twin.sufficient == Oracle(world, semantics=semantics).decide(cover).sufficient
            if semantics == "almost-sure":
                assert (initial in twin.win) == twin.sufficient != (initial in twin.lose)


@settings(max_examples=150, deadline=None)
@given(random_worlds(labels=(2, 4)), st.data())
def test_beliefs_known_to_win_or_lose_change_no_verdict(world, data):
    """A lattice search hands probability one's search beliefs it knows to win or lose
    under the sensor (by monotonicity): leaves there, the same verdict. A verdict resting
    on them is not kept for callers that assume nothing (its trap or plan is not its own)."""
    for cover in set_partitions(len(world.observations)):
        whole = BeliefGraph(world, cover=cover)
        res = check_almost_sure(whole, cover, converge=True)
        masks = [b.mask for b in whole.beliefs]
        winners = sorted(masks[i] for i in res.winning)
        losers = sorted(set(masks) - set(winners))
        won = set(data.draw(st.lists(st.sampled_from(winners), max_size=4))) if winners else set()
        lost = set(data.draw(st.lists(st.sampled_from(losers), max_size=4))) if losers else set()
        got = search(world, cover, Dynamics(world), budget=None, won=won, lost=lost)
        assert got is not None and got[0].sufficient == res.sufficient, cover
        oracle = Oracle(world, semantics="almost-sure")
        v = oracle.decide(cover, assume_lose=lost, assume_win=won)
        assert v.sufficient == res.sufficient, cover
        alone = oracle.decide(cover)
        assert alone.sufficient == res.sufficient
        if not alone.sufficient:
            assert alone.trap is not None  # a core of its own, never one resting on `lost`


@pytest.mark.parametrize("seed", range(12))
def test_a_search_stopped_at_a_budget_goes_on_to_the_same_answer(seed):
    """search(paused=...): stopped at a small budget and resumed with a larger one, the
    probability-one search answers as a fresh one does, within the larger budget's work."""
    import random

    from jpsd.world.generators import global_localisation

    world = world_from_dict(global_localisation(12, seed=5, width=5, height=5, fail=True))
    n = len(world.observations)
    rng = random.Random(seed)
    lab = [rng.randrange(3) for _ in range(n)]
    cover = sorted({sum(1 << i for i in range(n) if lab[i] == k) for k in set(lab)})
    fresh = search(world, cover, Dynamics(world), budget=100_000)
    assert fresh is not None
    paused: dict = {}
    dyn = Dynamics(world)
    stopped = search(world, cover, dyn, budget=60, paused=paused)
    if stopped is not None:  # decided within the small budget: nothing to resume
        assert stopped[0].sufficient == fresh[0].sufficient
        return
    assert "state" in paused
    again = search(world, cover, dyn, budget=100_000, paused=paused)
    assert again is not None and again[0].sufficient == fresh[0].sufficient
    assert "state" not in paused
