"""Probability one (SPEC section 11) against an independent end-component algorithm, the
strong checker (strong => almost-sure) and a Markov-chain check of every plan."""

import json
import subprocess
import sys

from helpers import random_worlds
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jpsd.almostsure import check_almost_sure
from jpsd.beliefs import GOAL, LOSE, OPEN, BeliefGraph
from jpsd.checker import check, required_successors
from jpsd.covers import set_partitions
from jpsd.importers import grid
from jpsd.world import world_from_dict

SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def reference_region(graph: BeliefGraph, cover) -> set[int]:
    """Almost-sure reachability the textbook way (de Alfaro): keep the beliefs that can
    reach a goal inside the kept set, then prune chance nodes with an edge out and robot
    nodes with no choice in, until nothing changes."""
    req = required_successors(graph, cover)
    succ = {}
    for b in graph.beliefs:
        if b.status == OPEN:
            succ[b.id] = set(req[b.id]) if b.is_obs else {t for _, t in b.actions}
    keep = {b.id for b in graph.beliefs if b.status != LOSE}
    while True:
        reach = {b.id for b in graph.beliefs if b.status == GOAL and b.id in keep}
        grew = True
        while grew:
            grew = False
            for i in keep - reach:
                if succ.get(i, set()) & reach:
                    reach.add(i)
                    grew = True
        new = set(reach)
        pruned = True
        while pruned:
            pruned = False
            for i in list(new):
                b = graph.beliefs[i]
                if b.status != OPEN:
                    continue
                out = succ[i]
                if (b.is_obs and not out <= new) or (not b.is_obs and not out & new):
                    new.discard(i)
                    pruned = True
        if new == keep:
            return keep
        keep = new


def plan_is_almost_sure(plan) -> bool:
    """A plan is a finite Markov chain over its beliefs: it reaches the goal with
    probability 1 iff it never meets a losing belief and every belief of it can reach a
    goal belief inside it."""
    g = plan.graph
    nxt = {}
    for b, step in plan.steps.items():
        if g.beliefs[b].status == LOSE:
            return False
        nxt[b] = [] if step[0] == "goal" else [step[2]] if step[0] == "action" else [
            t for _, t, _ in step[1]]  # fmt: skip
        if any(t not in plan.steps for t in nxt[b]):
            return False
    good = {b for b, s in plan.steps.items() if s[0] == "goal"}
    grew = True
    while grew:
        grew = False
        for b, ts in nxt.items():
            if b not in good and any(t in good for t in ts):
                good.add(b)
                grew = True
    return good == set(plan.steps)


@SETTINGS
@given(random_worlds(labels=(2, 4)), st.data())
def test_almost_sure_matches_the_textbook_algorithm(world, data):
    n = len(world.observations)
    covers = list(set_partitions(n))
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=4))
    covers.append(tuple(sorted(fam | {1 << i for i in range(n)})))
    for cover in covers:
        g = BeliefGraph(world, cover=cover)
        res = check_almost_sure(g, cover)
        assert res.sufficient == (g.initial in reference_region(g, cover)), cover
        assert set(res.winning) == reference_region(g, cover)
        if check(g, cover).sufficient:  # strong => almost-sure
            assert res.sufficient
        if res.sufficient:
            assert plan_is_almost_sure(res.plan)
        else:
            assert res.reason.splitlines()[-1]


SLIP = "....C....\n"  # the goal mid-corridor: a slip may carry the robot past it


def test_a_slippery_robot_gets_an_answer(tmp_path):
    """Slip may repeat forever: no strong plan even with the finest sensor, but one with
    probability 1; through the command line too."""
    doc = grid.parse_map(SLIP, "<m>", starts="all", slip=True)
    world = world_from_dict(doc)
    finest = tuple(1 << i for i in range(len(world.observations)))
    g = BeliefGraph(world, cover=finest)
    assert not check(g, finest).sufficient
    assert check_almost_sure(g, finest).sufficient
    w = tmp_path / "slip.json"
    w.write_text(json.dumps(doc))
    c = tmp_path / "finest.json"
    c.write_text(json.dumps([[y] for y in world.observations]))
    for sem, code in (("strong", 1), ("almost-sure", 0)):
        p = subprocess.run(
            [sys.executable, "-m", "jpsd", "check", str(w), "--cover", str(c), "--semantics",
             sem, "--format", "json"], capture_output=True, text=True)  # fmt: skip
        assert p.returncode == code, p.stderr
        assert json.loads(p.stdout)["semantics"] == sem


def _coarser(q, p) -> bool:
    """Partition q merges p's blocks (every block of p lies inside one of q)."""
    return all(any(b & ~c == 0 for c in q) for b in p)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_worlds(labels=(2, 4)))
def test_coarsest_partitions_and_the_cheapest_by_brute_force(world):
    from jpsd.explore import CoarsestPartitions
    from jpsd.optimizer import optimize

    n = len(world.observations)
    ok = []
    for p in set_partitions(n):
        g = BeliefGraph(world, cover=p)
        if check_almost_sure(g, p).sufficient:
            ok.append(tuple(sorted(p)))
    want = {p for p in ok if not any(q != p and _coarser(q, p) for q in ok)}
    run = CoarsestPartitions(world, semantics="almost-sure")
    got = {tuple(sorted(c.cover)) for c in run}
    assert run.complete and got == want
    best = optimize(world, semantics="almost-sure")
    if ok:
        assert best.optimal and best.cost == min(len(p) for p in ok)
    else:
        assert best.cover is None
