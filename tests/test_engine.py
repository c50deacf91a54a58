import json
import subprocess
import sys

import pytest
from helpers import REF, brute_force, canon, jpsd_cli, reference_worlds
from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.search.engine import Enumeration, count_covers
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import is_upper_cover, satisfies
from jpsd.sensing.covers import count_covering_subfamilies, from_labels
from jpsd.world.constraints import Constraints
from jpsd.world.generators import random_world
from jpsd.world.model import load_world, world_from_dict

VARIANTS = {
    "none": Constraints(),
    "partition": Constraints(partition=True),
    "contiguous": Constraints(contiguous=True),
    "overlap1": Constraints(overlap=1),
    "width2": Constraints(width=2),
    "outputs2": Constraints(outputs=2),
}
CASES = [
    (path, variant, want)
    for path, answers in reference_worlds()
    for variant, want in sorted(answers.items())
    if variant != "count"
]
IDS = [f"{p.parent.name}/{p.name}[{v}]" for p, v, _ in CASES]


def _run(path, variant, backend):
    w = load_world(path)
    run = Enumeration(w, VARIANTS[variant], backend=backend)
    found = list(run)
    assert run.complete
    return w, run, found


@pytest.mark.parametrize("path,variant,want", CASES, ids=IDS)
def test_sat_backend_reproduces_reference(path, variant, want):
    w, run, found = _run(path, variant, "sat")
    assert canon(f.sets for f in found) == canon(want)
    assert len({frozenset(f.cover) for f in found}) == len(found)  # never a duplicate
    for f in found:
        assert is_upper_cover(run.graph, f.cover, VARIANTS[variant])


@pytest.mark.parametrize("path,variant,want", CASES, ids=IDS)
def test_cpsat_backend_reproduces_reference(path, variant, want):
    _, _, found = _run(path, variant, "cpsat")
    assert canon(f.sets for f in found) == canon(want)


COUNTED = [(p, a["count"]) for p, a in reference_worlds() if a.get("count") is not None]


@pytest.mark.parametrize(
    "path,count", COUNTED, ids=[f"{p.parent.name}/{p.name}" for p, _ in COUNTED]
)
def test_counts_match_reference(path, count):
    res = count_covers(load_world(path))
    assert res.complete and res.count == count


SMALL_RANDOM = sorted((REF / "random").glob("rand-*.json"))[:6]


@pytest.mark.parametrize("path", SMALL_RANDOM, ids=[p.name for p in SMALL_RANDOM])
@pytest.mark.parametrize("variant", ["none", "overlap1", "outputs2"])
def test_all_mode_count_and_subcovers_agree(path, variant):
    w = load_world(path)
    c = VARIANTS[variant]
    every = {frozenset(r.cover) for r in Enumeration(w, c, mode="all")}
    uppers = [r.cover for r in Enumeration(w, c)]
    assert count_covers(w, c).count == len(every)
    full = (1 << len(w.observations)) - 1
    below = {s for s in every if any(s <= set(u) for u in uppers)}
    assert below == every  # every solution lies below an upper cover
    if c.closed_under_subcovers() and len(uppers) == 1:
        assert count_covering_subfamilies(uppers[0], full) == len(every)


worlds = st.builds(
    lambda n, k, seed: world_from_dict(random_world(n, k, seed=seed)),
    st.integers(3, 7),
    st.integers(2, 3),
    st.integers(0, 10_000),
)


@settings(max_examples=30)
@given(worlds, st.sampled_from(sorted(VARIANTS)), st.sampled_from(["sat", "cpsat"]))
def test_engine_equals_brute_force_on_random_worlds(world, variant, backend):
    c = VARIANTS[variant]
    g = BeliefGraph(world)
    sols, upper = brute_force(g, lambda cov: satisfies(cov, c, world))
    run = Enumeration(world, c, backend=backend, graph=g)
    got = {frozenset(r.cover) for r in run}
    assert got == set(upper)
    assert count_covers(world, c).count == len(sols)


def test_waiting_trap_has_only_the_finest_cover():
    path = REF / "waiting.json"
    w = load_world(path)
    assert [r.cover for r in Enumeration(w)] == [from_labels([["x"], ["y"]], w.observations)]


def test_limit_and_time_limit_mark_incomplete():
    w = load_world(REF / "two-routes.json")
    run = Enumeration(w, limit=1)
    assert len(list(run)) == 1 and not run.complete and run.stop_reason == "limit"
    run = Enumeration(w, time_limit=0.0)
    assert list(run) == [] and not run.complete


def test_enumerate_cli_json_matches_spec_shape():
    p = jpsd_cli("enumerate", str(REF / "door.json"), "--format", "json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["mode"] == "upper" and out["complete"] is True and out["constraints"] == {}
    assert out["covers"][0]["sets"] == [["a"], ["b"]]
    # SPEC section 8: the plan and the sensor map only when asked for
    assert "sensor_map" not in out["covers"][0] and "plan" not in out["covers"][0]
    assert "beliefs" in out["stats"] and "seconds" in out["stats"]
    p = jpsd_cli(
        "enumerate", str(REF / "door.json"), "--format", "json", "--sensor-maps", "--plans"
    )
    out = json.loads(p.stdout)
    assert out["covers"][0]["sensor_map"] == {"a": [1], "b": [2]}
    assert out["covers"][0]["plan"]["initial"]


def test_json_sets_written_from_the_conflicts_equal_the_expanded_cover():
    seen = 0
    for path, _ in reference_worlds():
        world = load_world(path)
        if world.stipulations or len(world.observations) > 12:
            continue
        for item in Enumeration(world, limit=20):
            if item.local is not None:
                ys = world.observations
                assert json.loads(item.local.sets_json(ys)) == item.sets
                seen += 1
    assert seen > 20


def test_enumerate_cli_limit_is_partial_json():
    p = jpsd_cli("enumerate", str(REF / "two-routes.json"), "--format", "json", "--limit", "1")
    out = json.loads(p.stdout)
    assert out["complete"] is False and len(out["covers"]) == 1


def test_contiguous_without_neighbors_is_clear_error():
    p = jpsd_cli("enumerate", str(REF / "door.json"), "--contiguous")
    assert p.returncode == 2 and "neighbors" in p.stderr and "Traceback" not in p.stderr


def test_count_cli_json():
    p = jpsd_cli("count", str(REF / "sensorless.json"), "--format", "json")
    out = json.loads(p.stdout)
    assert out["count"] == 5 and "method" in out


def test_encode_dimacs(tmp_path):
    f = tmp_path / "door.cnf"
    p = jpsd_cli("encode", str(REF / "door.json"), "--dimacs", str(f))
    assert p.returncode == 0, p.stderr
    text = f.read_text()
    assert "c var 1 = cover set {a}" in text and "\np cnf " in text
    # any SAT solver can read it back: every model's cover sets suffice
    from pysat.formula import CNF
    from pysat.solvers import Solver

    cnf = CNF(from_file=str(f))
    with Solver(bootstrap_with=cnf.clauses) as s:
        assert s.solve()


def _slow_world(tmp_path):
    from jpsd.world.generators import grid_localisation

    # (thousands of upper covers, still searching after 15 s; the 11-colour 7x6 map this
    # was, 737 covers, now ends in 2-3 s)
    p = tmp_path / "grid16.json"
    p.write_text(json.dumps(grid_localisation(16, seed=0, width=8, height=7, n_starts=4)))
    return p


def test_ctrl_c_writes_partial_json_marked_incomplete(tmp_path):
    import signal
    import time

    world = _slow_world(tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-m", "jpsd", "enumerate", str(world), "--format", "json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(4)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    doc = json.loads(out)
    assert doc["complete"] is False and doc["stopped_by"] == "interrupted"
    assert len(doc["covers"]) >= 1


def test_time_limit_cli_streams_text_and_marks_incomplete(tmp_path):
    world = _slow_world(tmp_path)
    p = jpsd_cli("enumerate", str(world), "--time-limit", "3")
    assert p.returncode == 3
    assert "stopped: time limit" in p.stdout and "[1]" in p.stdout


def test_unknown_solver_is_one_line_input_error():
    p = jpsd_cli("enumerate", str(REF / "door.json"), "--solver", "nope")
    assert p.returncode == 2 and p.stdout == "" and "--solver" in p.stderr
