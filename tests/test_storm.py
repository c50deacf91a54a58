"""jpsd import prism / drn through Storm: the world equals Storm's model state by state, and
jpsd's answers equal Storm's own (almost-sure: Storm's qualitative POMDP analysis, and its
MDP model checker where every state is seen; strong: a bounded worst-case search written
here, on Storm's model)."""

import json
import re
import sys
from functools import cache, lru_cache
from pathlib import Path

import pytest
import yaml
from helpers import jpsd_cli

stormpy = pytest.importorskip("stormpy")
pomdp = pytest.importorskip("stormpy.pomdp")

from jpsd.search.design import design, read_catalogue  # noqa: E402
from jpsd.sensing.certify import certified_check  # noqa: E402
from jpsd.world.importers import prism  # noqa: E402
from jpsd.world.model import world_from_dict  # noqa: E402

MODELS = Path(__file__).resolve().parent.parent / "instances" / "prism"
#: (file, N): a slippery grid with obstacles, a corridor with a hint that may not come, a
#: robot that must pass a wandering guard, a yard crossed beside a stray seen only when near
#: (named observables by expressions, with a negative default)
CASES = [("grid.nm", 5), ("grid.nm", 6), ("hint.nm", 5), ("hint.nm", 7), ("evade.nm", 4),
         ("evade.nm", 5), ("spotted.nm", 3), ("spotted.nm", 4)]  # fmt: skip


def _observed(name: str, v: dict) -> dict[str, str] | None:
    """What a state shows, written here from the model's text (``observable "x" = ...``),
    for the models whose observables are expressions; None for the others, whose
    observables are plain variables and whose Storm words are right."""
    if name != "spotted.nm":
        return None
    near = abs(v["sx"] - v["x"]) <= 1 and abs(v["sy"] - v["y"]) <= 1
    shown = {k: v[k] for k in ("x", "y", "turn")}
    shown |= {"seenx": v["sx"] if near else -1, "seeny": v["sy"] if near else -1}
    return {k: str(x).lower() for k, x in shown.items()}


REACH = 'Pmax=? [!"traps" U "goal"]'


def _storm(path: Path, n: int, mdp: bool = False):
    text = path.read_text()
    if mdp:  # the same program, every state seen: an MDP
        text = re.sub(r"observables.*?endobservables", "", text, flags=re.S)
        text = text.replace("pomdp", "mdp", 1)
    prog = stormpy.parse_prism_program(str(_write(path.stem + ("-mdp" if mdp else ""), text)))
    prog = stormpy.instantiate_constants(prog, f"N={n}")[0]
    opts = stormpy.BuilderOptions()
    opts.set_build_state_valuations()
    opts.set_build_choice_labels()
    opts.set_build_all_labels()
    if not mdp:
        opts.set_build_observation_valuations()
    return stormpy.build_model(prog, options=opts), stormpy.parse_properties(REACH, prog)[0]


@lru_cache
def _tmp() -> Path:
    import tempfile

    return Path(tempfile.mkdtemp())


def _write(stem: str, text: str) -> Path:
    p = _tmp() / f"{stem}.nm"
    p.write_text(text)
    return p


def _world(path: Path, n: int, **kw):
    doc = prism.read(path, const=[f"N={n}"], goal_label="goal", dead_label="traps", **kw)
    return world_from_dict(doc), doc


def _finest(world):
    return tuple(1 << i for i in range(len(world.observations)))


@pytest.mark.parametrize("name,n", CASES)
def test_the_world_is_storms_model_state_by_state(name, n):
    model, _ = _storm(MODELS / name, n)
    world, doc = _world(MODELS / name, n)
    val = model.state_valuations
    names = {}
    for s in range(model.nr_states):
        v = json.loads(str(val.to_json(s)))
        names[s] = "/".join(f"{k}={str(x).lower()}" for k, x in v.items())
    goals = set(model.labeling.get_states("goal"))
    dead = set(model.labeling.get_states("traps")) - goals
    obs_val = model.observation_valuations
    seen = set(world.observation_vertices)
    assert {names[s] for s in model.initial_states} == set(world.initial)
    assert {names[s] for s in goals if names[s] in seen} == set(world.goal)
    for s in range(model.nr_states):
        v = names[s]
        if v not in seen:
            continue
        out = world.out_edges[v]
        if s in dead:
            assert not out  # a dead end
            continue
        (labs, _), *more = out
        (label,) = labs
        assert not more
        want = _observed(name, json.loads(str(val.to_json(s))))
        if want is None:  # plain variables: Storm's own words
            shown = json.loads(str(obs_val.to_json(model.observations[s])))
            want = {k: str(x).lower() for k, x in shown.items()}
        assert dict(w.split("=") for w in label.split("/")) == want  # what the state shows
        act = f"{v}/act"
        got = {(lab, t) for labs, t in world.out_edges[act] for lab in labs}
        if s in goals:  # absorbing: every action stays
            assert {t for _, t in got} == {v}
            continue
        want = set()
        for a in model.states[s].actions:
            row = model.get_choice_index(s, a.id)
            (lab,) = model.choice_labeling.get_labels_of_choice(row)
            want |= {(lab, names[tr.column]) for tr in a.transitions if tr.value > 0}
        assert got == want


@pytest.mark.parametrize("name,n", CASES)
def test_readings_are_storms_observation_ids_one_to_one(name, n):
    """A reading is Storm's observation id: same id, same reading, and the other way round;
    the count is Storm's, less the ids seen only where the robot sees nothing."""
    model, _ = _storm(MODELS / name, n)
    world, doc = _world(MODELS / name, n)
    index = {}
    for s in range(model.nr_states):
        v = json.loads(str(model.state_valuations.to_json(s)))
        index["/".join(f"{k}={str(x).lower()}" for k, x in v.items())] = s
    pairs = {(labs, model.observations[index[v]])
             for v in world.observation_vertices for labs, _ in world.out_edges[v]}  # fmt: skip
    assert len(pairs) == len({o for _, o in pairs}) == len({labs for labs, _ in pairs})
    assert len(world.observations) == len(pairs) <= model.nr_observations
    unseen = model.nr_observations - len(pairs)
    assert f"{len(pairs)} readings, one per Storm observation id" in doc["description"]
    assert (f"{unseen} seen only at dead ends" in doc["description"]) == (unseen > 0)
    if _observed(name, {"x": 0, "y": 0, "sx": 0, "sy": 0, "turn": True}) is not None:
        # the reason for it all: Storm 2.0 prints some of these ids alike
        printed = {str(model.observation_valuations.to_json(o)) for _, o in pairs}
        assert len(printed) < len(pairs) and "print alike" in doc["description"]


def test_without_the_programs_observables_ids_that_print_alike_get_their_id():
    """Storm's words alone (as for a DRN file, or a declaration Storm's parser refuses):
    still one reading per id, those printed alike told apart by ``#id``."""
    from jpsd.world.importers.storm import build_prism, to_world

    model, what, observables = build_prism(MODELS / "spotted.nm", ["N=3"])
    assert observables is not None and "seenx" in observables.names
    doc = to_world(model, source="spotted.nm", what=what, goal_label="goal",
                   dead_label="traps")  # fmt: skip
    world = world_from_dict(doc)
    suffixed = [w for w in world.observations if "#" in w]
    assert suffixed and "named by Storm's observation valuations" in doc["description"]
    named, _ = _world(MODELS / "spotted.nm", 3)
    assert len(world.observations) == len(named.observations)  # the same ids, other words
    for sem in ("strong", "almost-sure"):
        got = certified_check(world, _finest(world), semantics=sem)[0].sufficient
        assert got == certified_check(named, _finest(named), semantics=sem)[0].sufficient


def test_observe_takes_named_observables(tmp_path):
    out = tmp_path / "s.json"
    r = jpsd_cli("import", "prism", MODELS / "spotted.nm", "--const", "N=3", "--goal-label",
                 "goal", "--observe", "seenx,x", "-o", out)  # fmt: skip
    assert r.returncode == 0, r.stderr
    labels = set(json.loads(out.read_text())["observations"])
    assert "seenx=-1/x=0" in labels and "seenx=1/x=0" in labels
    assert all(w.startswith("seenx=") and "/x=" in w for w in labels)
    r = jpsd_cli("import", "prism", MODELS / "spotted.nm", "--const", "N=3", "--goal-label",
                 "goal", "--observe", "seenz")  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "seenx" in r.stderr and "sx" in r.stderr  # both kinds are named as choices


def test_an_observable_named_like_a_variable_is_one_line(tmp_path):
    """Storm 2.0 refuses to build it (NotSupportedException): say which and what to do."""
    text = (MODELS / "spotted.nm").read_text().replace('"seenx"', '"sx"')
    r = jpsd_cli("import", "prism", _write("clash", text), "--const", "N=3",
                 "--goal-label", "goal")  # fmt: skip
    assert r.returncode == 2 and r.stdout == "", r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert 'observable "sx"' in r.stderr and "rename" in r.stderr and "Traceback" not in r.stderr


def test_a_constant_the_model_defines_is_one_line(tmp_path):
    text = (MODELS / "spotted.nm").read_text().replace("const int N;", "const int N = 3;")
    r = jpsd_cli("import", "prism", _write("fixed", text), "--const", "N=4",
                 "--goal-label", "goal")  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "'N' is defined in the model" in r.stderr


def _choices(model) -> dict[tuple[int, str], set[int]]:
    """Storm's model as (state, choice label) -> successors of positive probability."""
    succ = {}
    for s in range(model.nr_states):
        for a in model.states[s].actions:
            labs = model.choice_labeling.get_labels_of_choice(model.get_choice_index(s, a.id))
            succ[(s, min(labs) if labs else "")] = {t.column for t in a.transitions if t.value > 0}
    return succ


def _almost_sure(model) -> bool:
    """Almost-sure reach-avoid on Storm's POMDP, written here: the belief-support MDP
    (the robot picks a choice label, chance picks the successor, and so what is seen),
    then the greatest fixpoint of the beliefs that keep every outcome inside and reach
    the goal with positive probability inside (SPEC section 11)."""
    goals = set(model.labeling.get_states("goal"))
    traps = set(model.labeling.get_states("traps")) - goals
    obs, succ = model.observations, _choices(model)
    labels = sorted({lab for _, lab in succ})
    start = {}
    for s in model.initial_states:
        start.setdefault(obs[s], set()).add(s)
    graph: dict[frozenset, list[list[frozenset]]] = {}
    todo = [frozenset(p) for p in start.values()]
    while todo:
        b = todo.pop()
        if b in graph:
            continue
        graph[b] = []
        if b & traps or b <= goals:
            continue
        for lab in labels:
            if all((s, lab) in succ for s in b):
                parts = {}
                for t in set().union(*(succ[(s, lab)] for s in b)):
                    parts.setdefault(obs[t], set()).add(t)
                graph[b].append([frozenset(p) for p in parts.values()])
                todo += graph[b][-1]
    keep = {b for b in graph if not b & traps}
    while True:
        won = {b for b in keep if b <= goals}
        while True:
            more = {b for b in keep - won
                    if any(set(o) <= keep and not won.isdisjoint(o) for o in graph[b])}  # fmt: skip
            if not more:
                break
            won |= more
        if won == keep:
            return all(frozenset(p) in keep for p in start.values())
        keep = won


@pytest.mark.parametrize("name,n", CASES)
def test_almost_sure_is_storms_qualitative_answer(name, n):
    """The model's own observables: the belief-support fixpoint written here on Storm's
    model, and Storm's iterative policy search (almost-sure reach-avoid on the POMDP),
    which proves but does not refute: on the yard with a stray it finds no policy though
    one exists (Storm's own belief unfolding reaches the goal with probability 1.0 there;
    docs/import.md). Where the goal is not observable jpsd's target is stricter (SPEC
    section 11: the robot knows it arrived); in these models it is observable."""
    model, prop = _storm(MODELS / name, n)
    prepared = pomdp.prepare_for_qualitative_search(pomdp.make_canonic(model), prop)
    storm = pomdp.create_iterative_policy_search(prepared, prop)
    world, _ = _world(MODELS / name, n)
    res = certified_check(world, _finest(world), semantics="almost-sure")[0]
    assert res.sufficient == _almost_sure(model)
    if storm.analyze_for_initial_states(20):
        assert res.sufficient
    else:
        assert res.sufficient == (name == "spotted.nm")  # Storm's one miss, as documented


@pytest.mark.parametrize("name,n", CASES)
def test_every_state_seen_is_storms_mdp_answer(name, n):
    model, prop = _storm(MODELS / name, n, mdp=True)
    result = stormpy.model_checking(model, prop)
    storm = all(result.get_value(s) > 1 - 1e-9 for s in model.initial_states)
    world, _ = _world(MODELS / name, n, observe="state")
    assert certified_check(world, _finest(world), semantics="almost-sure")[0].sufficient == storm


def _worst_case(model, horizon: int) -> bool:
    """A strong plan of at most ``horizon`` steps on Storm's model, by exhaustive search
    over belief sets: the robot picks a choice label, the world picks the successor and so
    what is seen; every branch must end in a goal belief, never in a trap."""
    goals = set(model.labeling.get_states("goal"))
    traps = set(model.labeling.get_states("traps")) - goals
    obs, succ = model.observations, _choices(model)
    labels = sorted({lab for _, lab in succ})

    @cache
    def win(belief: frozenset, h: int) -> bool:
        if belief & traps:
            return False
        if belief <= goals:
            return True
        if h == 0:
            return False
        for lab in labels:
            if any((s, lab) not in succ for s in belief):
                continue
            nxt = set().union(*(succ[(s, lab)] for s in belief))
            parts = {}
            for t in nxt:
                parts.setdefault(obs[t], set()).add(t)
            if all(win(frozenset(p), h - 1) for p in parts.values()):
                return True
        return False

    start = {}
    for s in model.initial_states:
        start.setdefault(obs[s], set()).add(s)
    return all(win(frozenset(p), horizon) for p in start.values())


@pytest.mark.parametrize(
    "name,n,slip",
    [
        *((m, k, None) for m, k in CASES if (m, k) != ("spotted.nm", 4)),  # 30 s: N = 3 is 0.7 s
        ("grid.nm", 5, "0"),
        ("grid.nm", 6, "0"),
    ],  # fmt: skip
)
def test_strong_is_a_bounded_worst_case_search(name, n, slip):
    """Every family as written, and the grid without slipping too (then a strong plan
    exists), against a worst-case search written here on Storm's own model."""
    path = MODELS / name
    if slip is not None:
        path = _write(f"{path.stem}-noslip", path.read_text().replace("slip = 0.2", "slip = 0"))
    model, _ = _storm(path, n)
    world, _ = _world(path, n)
    depth = sys.getrecursionlimit()
    sys.setrecursionlimit(max(depth, 20 * model.nr_states))  # a frame or three per step
    try:
        want = _worst_case(model, 4 * model.nr_states)
    finally:
        sys.setrecursionlimit(depth)
    assert certified_check(world, _finest(world))[0].sufficient == want
    if slip is not None:
        assert want  # not slipping, the robot is sure to get there


def test_design_names_the_variables_that_must_be_sensed(tmp_path):
    out, parts = tmp_path / "g.json", tmp_path / "parts.yaml"
    r = jpsd_cli("import", "prism", MODELS / "grid.nm", "--const", "N=6", "--goal-label",
                 "goal", "--dead-label", "traps", "--observe", "ax,ay,done", "-o", out,
                 "--catalogue-out", parts, "--cost", "done=3")  # fmt: skip
    assert r.returncode == 0, r.stderr
    world = world_from_dict(json.loads(out.read_text()))
    cat = read_catalogue(yaml.safe_load(parts.read_text()), world, str(parts))
    assert [(p.name, p.cost) for p in cat] == [("ax", 1), ("ay", 1), ("done", 3)]
    d = design(world, cat, semantics="almost-sure")
    assert d.complete and not d.hopeless
    minimal = sorted(sorted(c.components) for c in d.minimal)
    # knowing both coordinates, or one and when it has arrived, with probability one
    assert minimal == [["ax", "ay"], ["ax", "done"], ["ay", "done"]]
    assert d.cheapest.components == ("ax", "ay") and d.cheapest.optimal
    assert design(world, cat).hopeless  # it may slip forever: no strong plan at all
    r = jpsd_cli("design", out, "--catalogue", parts, "--semantics", "almost-sure", "--format",
                 "json")  # fmt: skip
    assert r.returncode == 0 and json.loads(r.stdout)["semantics"] == "almost-sure"


def test_drn_is_the_same_model(tmp_path):
    model, _ = _storm(MODELS / "hint.nm", 5)
    drn = tmp_path / "hint.drn"
    opts = stormpy.developer.DirectEncodingExporterOptions()
    stormpy.developer.export_sparse_model_as_drn(model, str(drn), opts)
    r = jpsd_cli("import", "drn", drn, "--goal-label", "goal", "--dead-label", "traps",
                 "-o", tmp_path / "d.json")  # fmt: skip
    assert r.returncode == 0, r.stderr
    world = world_from_dict(json.loads((tmp_path / "d.json").read_text()))
    mine, _ = _world(MODELS / "hint.nm", 5)
    assert len(world.observation_vertices) == len(mine.observation_vertices)
    assert len(world.observations) == len(mine.observations)
    for sem in ("strong", "almost-sure"):
        got = certified_check(world, _finest(world), semantics=sem)[0].sufficient
        assert got == certified_check(mine, _finest(mine), semantics=sem)[0].sufficient


@pytest.mark.parametrize(
    "args,field",
    [
        (["--goal-label", "goal"], "--const"),  # N undefined
        (["--const", "N=5", "--goal-label", "nowhere"], "--goal-label"),
        (["--const", "N=5", "--goal-label", "goal", "--dead-label", "x"], "--dead-label"),
        (["--const", "M=5", "--goal-label", "goal"], "--const"),
        (["--const", "N=5", "--goal-label", "goal", "--observe", "speed"], "--observe"),
        (["--const", "N=2000", "--goal-label", "goal"], "--max-states"),
    ],
)
def test_bad_options_are_one_line(args, field):
    r = jpsd_cli("import", "prism", MODELS / "grid.nm", *args)
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and field in r.stderr, r.stderr


def test_a_model_without_labels_says_what_to_add(tmp_path):
    bare = tmp_path / "bare.nm"
    bare.write_text("mdp\nmodule m\n  x : [0..2] init 0;\n  [a] x<2 -> (x'=x+1);\nendmodule\n")
    r = jpsd_cli("import", "prism", bare, "--goal-label", "goal")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert 'declares no labels: add label "goal"' in r.stderr and "none" not in r.stderr


def test_a_parse_error_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.nm"
    bad.write_text("pomdp\nmodule m\n  x : [0..2] init 0;\n  [a] x<2 -> (x'=x+1;\nendmodule\n")
    r = jpsd_cli("import", "prism", bad, "--goal-label", "goal")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "bad.nm" in r.stderr and "line 4" in r.stderr


def test_without_stormpy_the_command_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "stormpy", None)  # import stormpy raises ImportError
    r = jpsd_cli("import", "prism", MODELS / "grid.nm", "--goal-label", "goal")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "jpsd[storm]" in r.stderr


def test_a_model_that_is_not_a_pomdp_or_mdp_is_refused(tmp_path):
    ctmc = tmp_path / "rates.sm"
    ctmc.write_text("ctmc\nmodule m\n  x : [0..1] init 0;\n  [] x=0 -> 2 : (x'=1);\nendmodule\n")
    r = jpsd_cli("import", "prism", ctmc, "--goal-label", "goal")
    assert r.returncode == 2 and "CTMC" in r.stderr and "rates.sm" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and r.stdout == ""
