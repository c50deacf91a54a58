"""Probability one (SPEC section 11) against an independent end-component algorithm, the
strong checker (strong => almost-sure) and a Markov-chain check of every plan."""

import json
import subprocess
import sys
from pathlib import Path

from helpers import jpsd_cli, random_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.sensing.almostsure import check_almost_sure
from jpsd.sensing.beliefs import GOAL, LOSE, OPEN, BeliefGraph
from jpsd.sensing.checker import check
from jpsd.sensing.covers import set_partitions
from jpsd.world.importers import grid
from jpsd.world.model import world_from_dict

SETTINGS = settings(max_examples=80)


def _pairs_step(graph: BeliefGraph, cover, pick):
    """Successor pairs (true vertex, belief id) when action belief B takes a choice among
    ``pick(B)`` (indices into its actions) at random."""
    by_label, yindex = graph.dyn.by_label, graph.yindex

    def step(p):
        v, b = p
        node = graph.beliefs[b]
        if node.status != OPEN:
            return []
        out = []
        if node.is_obs:
            for lab, tmask in by_label[v].items():
                for g in cover:
                    if g >> yindex[lab] & 1:
                        nb = node.readings[g & node.ymask]
                        out += [(t, nb) for t in range(tmask.bit_length()) if tmask >> t & 1]
            return out
        for k in pick(b):
            acts, nb = node.actions[k]
            tmask = 0
            for a in acts:
                tmask |= by_label[v].get(a, 0)
            out += [(t, nb) for t in range(tmask.bit_length()) if tmask >> t & 1]
        return out

    return step


def chain_wins(graph: BeliefGraph, cover, pick) -> bool:
    """The finite Markov chain on pairs: every pair it reaches can reach a goal belief,
    and none is lost (written apart from jpsd.sensing.almostsure on purpose)."""
    step = _pairs_step(graph, cover, pick)
    init = graph.beliefs[graph.initial].mask
    start = [(v, graph.initial) for v in range(init.bit_length()) if init >> v & 1]
    seen, todo, edges = set(start), list(start), {}
    while todo:
        p = todo.pop()
        if graph.beliefs[p[1]].status == LOSE:
            return False
        edges[p] = step(p)
        for q in edges[p]:
            if q not in seen:
                seen.add(q)
                todo.append(q)
    good = {p for p in seen if graph.beliefs[p[1]].status == GOAL}
    grew = True
    while grew:
        grew = False
        for p, qs in edges.items():
            if p not in good and any(q in good for q in qs):
                good.add(p)
                grew = True
    return good == seen


def brute_force(graph: BeliefGraph, cover) -> bool | None:
    """Some belief-support strategy that picks at random among a fixed set of actions per
    belief wins with probability 1 (every such strategy tried; None if too many)."""
    from itertools import combinations, product

    acts = [b for b in graph.beliefs if not b.is_obs and b.status == OPEN]
    options = []
    for b in acts:
        k = range(len(b.actions))
        options.append([c for r in range(1, len(k) + 1) for c in combinations(k, r)])
    total = 1
    for o in options:
        total *= len(o)
    if total > 200:
        return None
    for pick in product(*options):
        chosen = {b.id: c for b, c in zip(acts, pick, strict=True)}
        if chain_wins(graph, cover, chosen.__getitem__):
            return True
    return False


@settings(max_examples=40)
@given(random_worlds(labels=(2, 4)), st.data())
def test_almost_sure_matches_brute_force_over_randomised_strategies(world, data):
    n = len(world.observations)
    covers = list(set_partitions(n))
    fam = data.draw(st.sets(st.integers(1, (1 << n) - 1), min_size=1, max_size=4))
    covers.append(tuple(sorted(fam | {1 << i for i in range(n)})))
    for cover in covers:
        g = BeliefGraph(world, cover=cover)
        res = check_almost_sure(g, cover)
        want = brute_force(g, cover)
        if want is not None:
            assert res.sufficient == want, cover
        if check(g, cover).sufficient:  # strong => almost-sure
            assert res.sufficient
        if res.sufficient and res.plan is not None:  # a fixed choice per belief
            chosen = {}
            for b, st_ in res.plan.steps.items():
                if st_[0] == "action":
                    chosen[b] = [next(k for k, (a, t) in enumerate(g.beliefs[b].actions)
                                      if a == st_[1] and t == st_[2])]  # fmt: skip
            assert chain_wins(g, cover, lambda b, chosen=chosen: chosen.get(b, []))
        if not res.sufficient:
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


@settings(max_examples=40)
@given(random_worlds(labels=(2, 4)))
def test_coarsest_partitions_and_the_cheapest_by_brute_force(world):
    from jpsd.search.coarsest import CoarsestPartitions
    from jpsd.search.optimizer import optimize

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


def test_moves_that_may_fail_need_probability_one(tmp_path):
    """global_localisation(fail=True): no strong plan at all (a move can fail forever),
    said at once; with probability 1 the finest sensor suffices (24 colours, every cell a
    start) and the cheapest partition is proved (12 colours)."""
    from jpsd.world.generators import global_localisation

    w24 = tmp_path / "fail24.json"
    w24.write_text(json.dumps(global_localisation(24, seed=0, width=6, height=6, fail=True)))
    strong = jpsd_cli("optimize", str(w24), "--format", "json")
    assert strong.returncode == 0 and json.loads(strong.stdout)["cost"] is None
    assert "no sensor suffices" in json.loads(strong.stdout)["proof"]
    finest = tmp_path / "finest.json"
    finest.write_text(json.dumps([[f"k{i}"] for i in range(24)]))
    p = jpsd_cli("check", str(w24), "--cover", str(finest), "--semantics", "almost-sure")
    assert p.returncode == 0 and "probability 1" in p.stdout.splitlines()[0], p.stderr
    w12 = tmp_path / "fail12.json"
    w12.write_text(json.dumps(global_localisation(12, seed=1, width=5, height=5, fail=True)))
    p = jpsd_cli("optimize", str(w12), "--semantics", "almost-sure", "--format", "json")
    out = json.loads(p.stdout)
    assert p.returncode == 0 and out["optimal"] and out["semantics"] == "almost-sure"
    text = jpsd_cli("optimize", str(w12), "--semantics", "almost-sure").stdout
    assert "with probability 1" in text.splitlines()[0]


def test_upper_covers_are_refused_in_one_line(tmp_path):
    w = tmp_path / "slip.json"
    w.write_text(json.dumps(grid.parse_map(SLIP, "<m>", starts="all", slip=True)))
    p = jpsd_cli("enumerate", str(w), "--semantics", "almost-sure")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "--partition --coarsest" in p.stderr and "SPEC section 11" in p.stderr
    p = jpsd_cli("enumerate", str(w), "--partition", "--coarsest", "--semantics", "almost-sure",
             "--format", "json")  # fmt: skip
    out = json.loads(p.stdout)
    assert p.returncode == 0 and out["complete"] and out["covers"]
    assert out["constraints"]["semantics"] == "almost-sure"


def test_dropping_a_noisy_set_can_break_sufficiency():
    """SPEC section 11: {{a,b},{a}} lets the robot wait for the reading {a}, which
    {{a,b},{b}} never gives. In s the robot may see a or b; in t only b; waiting in t may
    end at the goal, going on from s reaches it, going on from t is fatal."""
    world = world_from_dict({
        "name": "wait-for-a",
        "observation_vertices": ["s", "t", "G", "X"],
        "action_vertices": ["as", "at", "aG"],
        "edges": [
            {"from": "s", "to": "as", "labels": ["a", "b"]},
            {"from": "t", "to": "at", "labels": ["b"]},
            {"from": "G", "to": "aG", "labels": ["g"]},
            {"from": "aG", "to": "G", "labels": ["wait", "go"]},
            {"from": "as", "to": "s", "labels": ["wait"]},
            {"from": "as", "to": "G", "labels": ["go"]},
            {"from": "at", "to": "t", "labels": ["wait"]},
            {"from": "at", "to": "G", "labels": ["wait"]},
            {"from": "at", "to": "X", "labels": ["go"]},
        ],
        "initial": ["s", "t"],
        "goal": ["G", "aG"],
    })  # fmt: skip
    a, b, g = (1 << world.observations.index(y) for y in "abg")
    wait_a, wait_b, noisy = (a | b, a, g), (a | b, b, g), (a | b, a, b, g)
    for cover, want in ((wait_a, True), (wait_b, False), (noisy, True)):
        cover = tuple(sorted(set(cover)))
        graph = BeliefGraph(world, cover=cover)
        assert check_almost_sure(graph, cover).sufficient is want, cover
        assert not check(graph, cover).sufficient  # the worst case never gives {a}


@settings(max_examples=30)
@given(random_worlds(labels=(2, 4)))
def test_distinctions_under_almost_sure_by_brute_force(world):
    """An essential pair's merge alone fails with probability 1 (the randomised-strategy
    brute force agrees where it decides); strong essential pairs include these."""
    from jpsd.search.distinguish import distinctions

    n = len(world.observations)
    d = distinctions(world, semantics="almost-sure", time_limit=20)
    finest = [1 << i for i in range(n)]
    if not check_almost_sure(BeliefGraph(world, cover=finest), finest).sufficient:
        assert d.hopeless and not d.essential
        return
    assert d.complete and d.semantics == "almost-sure"
    want = []
    for a in range(n):
        for b in range(a + 1, n):
            pair = 1 << a | 1 << b
            merged = [pair, *(m for m in finest if not m & pair)]
            g = BeliefGraph(world, cover=merged)
            ok = check_almost_sure(g, merged).sufficient
            assert brute_force(g, merged) in (None, ok)
            if not ok:
                want.append(pair)
    assert sorted(d.essential) == sorted(want)
    strong = distinctions(world, engine="oracle", time_limit=20)
    if not strong.hopeless:
        assert set(d.essential) <= set(strong.essential)


def test_batch_runs_optimize_under_almost_sure(tmp_path):
    from jpsd.batch import make_settings, run_batch
    from jpsd.search.optimizer import optimize
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import load_world

    src = tmp_path / "w"
    src.mkdir()
    (src / "fail.json").write_text(json.dumps(global_localisation(8, seed=0, fail=True)))
    settings = make_settings(time_limit=60, run="optimize", semantics="almost-sure")
    results, _ = run_batch([str(src)], tmp_path / "out", settings, workers=1, progress=False)
    (r,) = results
    want = optimize(load_world(src / "fail.json"), semantics="almost-sure", time_limit=60)
    strong = optimize(load_world(src / "fail.json"), time_limit=60)
    assert strong.cover is None  # a move may fail forever: no strong plan
    assert r["status"] == "ok" and r["result"]["cost"] == want.cost and want.optimal
    assert r["result"]["semantics"] == "almost-sure"
    p = jpsd_cli("batch", str(src), "--out", str(tmp_path / "o2"), "--semantics", "almost-sure")
    assert p.returncode == 2 and "--semantics" in p.stderr


def test_the_world_file_may_ask_for_almost_sure_and_the_flag_overrides_it(tmp_path):
    doc = grid.parse_map(SLIP, "<m>", starts="all", slip=True)
    world = world_from_dict(doc)
    c = tmp_path / "finest.json"
    c.write_text(json.dumps([[y] for y in world.observations]))
    w = tmp_path / "slip.json"
    w.write_text(json.dumps({**doc, "semantics": "almost-sure"}))
    assert world_from_dict(json.loads(w.read_text())).to_dict()["semantics"] == "almost-sure"
    p = jpsd_cli("check", w, "--cover", c, "--format", "json")
    assert p.returncode == 0 and json.loads(p.stdout)["semantics"] == "almost-sure"
    p = jpsd_cli("check", w, "--cover", c, "--format", "json", "--semantics", "strong")
    assert p.returncode == 1 and json.loads(p.stdout)["semantics"] == "strong"
    p = jpsd_cli("optimize", w, "--format", "json")
    assert p.returncode == 0 and json.loads(p.stdout)["semantics"] == "almost-sure"
    w.write_text(json.dumps({**doc, "semantics": "surely"}))
    p = jpsd_cli("check", w, "--cover", c)
    assert p.returncode == 2 and "semantics" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_the_plan_picture_under_almost_sure(tmp_path):
    """The cheapest sensor with probability 1, and its (looping) plan, drawn; upper covers
    are refused in one line, as everywhere under this semantics."""
    w = tmp_path / "slip.json"
    w.write_text(json.dumps(grid.parse_map(SLIP, "<m>", starts="all", slip=True)))
    out = tmp_path / "plan.dot"
    p = jpsd_cli("render", w, "-o", out, "--what", "plan", "--semantics", "almost-sure")
    assert p.returncode == 0, p.stderr
    assert "probability 1" in out.read_text() and "cheapest sufficient sensor" in p.stdout
    strong = tmp_path / "strong.dot"
    assert jpsd_cli("render", w, "-o", strong, "--what", "plan").returncode == 0
    assert "does NOT suffice" in strong.read_text()  # no sensor suffices in the worst case
    p = jpsd_cli("render", w, "-o", out, "--what", "plan", "--upper", "1", "--semantics",
                 "almost-sure")  # fmt: skip
    assert p.returncode == 2 and "upper covers" in p.stderr


def test_the_report_under_almost_sure(tmp_path):
    """Partitions, not upper covers: each one listed suffices with probability 1 (checked
    here on its own whole graph), no merge of two of its blocks does, and the cheapest is
    optimize's."""
    from jpsd.search.optimizer import optimize
    from jpsd.tasks.page import build_report

    doc = grid.parse_map(SLIP, "<m>", starts="all", slip=True)
    world = world_from_dict(doc)
    ys = world.observations
    page, data = build_report(world, time_limit=60, semantics="almost-sure")
    assert data["semantics"] == "almost-sure" and data["complete"] and data["partitions"]
    assert "probability 1" in page and "<h2>Upper covers" not in page
    for sets in data["partitions"]:
        cover = tuple(sum(1 << ys.index(y) for y in s) for s in sets)
        assert check_almost_sure(BeliefGraph(world, cover=cover), cover).sufficient
        for i in range(len(cover)):
            for j in range(i + 1, len(cover)):
                merged = [m for k, m in enumerate(cover) if k not in (i, j)]
                merged.append(cover[i] | cover[j])
                graph = BeliefGraph(world, cover=merged)
                assert not check_almost_sure(graph, merged).sufficient
    best = optimize(world, semantics="almost-sure")
    assert data["cheapest"]["cost"] == best.cost and data["cheapest"]["optimal"]
    w = tmp_path / "slip.json"
    w.write_text(json.dumps(doc))
    p = jpsd_cli("report", w, "-o", tmp_path / "r.html", "--semantics", "almost-sure")
    assert p.returncode == 0 and "with probability 1" in p.stdout


def test_report_puts_both_semantics_side_by_side(tmp_path):
    """``--semantics both``: each column is what the commands answer on their own, the
    almost-sure essentials are among the strong ones (strong => almost-sure), and
    ``only_worst_case`` is their difference. A slipping robot has no strong plan, so the
    page goes on under almost-sure."""
    from jpsd.search.distinguish import partition_distinctions
    from jpsd.search.optimizer import optimize
    from jpsd.tasks.page import build_report
    from jpsd.world.model import load_world

    retry = Path(__file__).parent.parent / "instances" / "probability" / "retry-or-know.json"
    for world in (world_from_dict(grid.parse_map(SLIP, "<m>", starts="all", slip=True)),
                  load_world(retry)):  # fmt: skip
        ys = world.observations
        page, data = build_report(world, time_limit=120, semantics="both")
        both = data["both"]
        assert "Worst case beside probability 1" in page
        # the column heads say what a user reads, not sections of a spec they do not have
        assert "worst case (<code>strong</code>)" in page and "SPEC section" not in page
        for sem in ("strong", "almost-sure"):
            fin = check(BeliefGraph(world, cover=tuple(1 << i for i in range(len(ys)))),
                        tuple(1 << i for i in range(len(ys))))  # fmt: skip
            if sem == "strong":
                assert both[sem]["finest"] == fin.sufficient
            if not both[sem]["finest"]:
                continue
            d = partition_distinctions(world, semantics=sem)
            want = sorted(sorted(ys[i] for i in range(len(ys)) if m >> i & 1) for m in d.essential)
            assert sorted(map(sorted, both[sem]["essential"])) == want
            assert both[sem]["cheapest"] == optimize(world, semantics=sem, partition=True).cost
        if both["strong"]["finest"]:
            sure = {tuple(sorted(p)) for p in both["almost-sure"]["essential"]}
            strong = {tuple(sorted(p)) for p in both["strong"]["essential"]}
            assert sure <= strong
            assert {tuple(sorted(p)) for p in both["only_worst_case"]} == strong - sure
            assert data["semantics"] == "strong"
            assert both["only_worst_case"] == [["a", "b"]]  # the one world that has some
        else:
            assert data["semantics"] == "almost-sure" and both["almost-sure"]["finest"]
    w = tmp_path / "slip.json"
    w.write_text(json.dumps(grid.parse_map(SLIP, "<m>", starts="all", slip=True)))
    p = jpsd_cli("report", w, "-o", tmp_path / "r.html", "--semantics", "both")
    assert p.returncode == 0 and "with probability 1" in p.stdout, p.stderr
    p = jpsd_cli("check", w, "--cover", "finest", "--semantics", "both")
    assert p.returncode == 2  # only report takes both


def test_named_covers_finest_and_blind(tmp_path):
    """``--cover finest`` and ``--cover blind`` answer as the files they stand for."""
    from jpsd.world.generators import global_localisation

    w = tmp_path / "w.json"
    doc = global_localisation(6, seed=3, width=4, height=3, fail=True)
    w.write_text(json.dumps(doc))
    ys = doc["observations"]
    files = {"finest": [[y] for y in ys], "blind": [list(ys)]}
    for name, sets in files.items():
        f = tmp_path / f"{name}.json"
        f.write_text(json.dumps(sets))
        for sem in ("strong", "almost-sure"):
            by_name = jpsd_cli("check", w, "--cover", name, "--semantics", sem, "--format", "json")
            by_file = jpsd_cli("check", w, "--cover", f, "--semantics", sem, "--format", "json")
            assert by_name.returncode == by_file.returncode in (0, 1)
            a, b = json.loads(by_name.stdout), json.loads(by_file.stdout)
            assert a["sufficient"] == b["sufficient"] and a["cover"] == b["cover"]
