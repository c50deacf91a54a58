"""Regression tests for the hardening issue: each reproduced fault, fixed."""

import subprocess
import sys

import pytest
from helpers import REF, jpsd_cli

from jpsd.backends import Status, make_backend
from jpsd.encode.encoding import Encoding
from jpsd.search.engine import Enumeration
from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import is_upper_cover
from jpsd.world.constraints import Constraints
from jpsd.world.examples import door
from jpsd.world.model import load_world


def test_unknown_during_growth_stops_the_run_incomplete():
    """A solve that answers UNKNOWN while growing must never pass for UNSAT."""
    w = load_world(REF / "two-routes.json")

    def custom(enc):  # any custom clause makes growth go through the solver
        enc.add_clause([*enc.user_vars])

    run = Enumeration(w, custom=[custom])
    real = run.backend.solve

    def flaky(assumptions=(), time_limit=None):
        if assumptions:  # the growth solves
            return Status.UNKNOWN, set()
        return real(assumptions, time_limit)

    run.backend.solve = flaky
    found = list(run)
    assert not run.complete and run.stop_reason == "time limit"
    assert found == []  # the ungrown cover is not reported as an upper cover


def test_growth_by_solver_still_gives_upper_covers():
    w = load_world(REF / "two-routes.json")

    def custom(enc):
        enc.add_clause([*enc.user_vars])

    run = Enumeration(w, custom=[custom])
    found = list(run)
    assert run.complete and found
    assert all(is_upper_cover(run.graph, r.cover) for r in found)


@pytest.mark.parametrize(
    "kw", [{"width": 0}, {"outputs": 0}, {"overlap": -1}, {"width": True}, {"partition": "yes"}]
)
def test_library_validates_constraints_like_the_cli(kw):
    import jpsd

    with pytest.raises(ValueError):
        jpsd.enumerate(door(), **kw)


def test_missing_solver_package_is_one_line(monkeypatch):
    monkeypatch.setitem(sys.modules, "ortools", None)
    monkeypatch.setitem(sys.modules, "ortools.sat", None)
    monkeypatch.setitem(sys.modules, "ortools.sat.python", None)
    monkeypatch.delitem(sys.modules, "jpsd.backends.cpsat_backend", raising=False)
    enc = Encoding(BeliefGraph(door()))
    with pytest.raises(ValueError, match="pip install ortools"):
        make_backend("cpsat", enc)


@pytest.mark.parametrize(
    "args,field",
    [
        (["--outputs", "1000"], None),
        (["--limit", "0"], "--limit"),
        (["--limit", "-5"], "--limit"),
        (["--time-limit", "0"], "--time-limit"),
        (["--time-limit", "-1"], "--time-limit"),
        (["--backend", "cpsat", "--solver", "glucose3"], "--solver"),
        (["--solver", "foo"], "--solver"),
        (["--constraint", "README.md"], "--constraint"),
    ],
)
def test_bad_run_options_are_one_line(args, field):
    p = jpsd_cli("enumerate", str(REF / "door.json"), *args)
    if field is None:  # --outputs 1000: no cover exists, and the answer says why
        assert p.returncode == 0 and "admit no cover" in p.stdout
        return
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and field in p.stderr
    assert "Traceback" not in p.stderr


def test_unknown_solver_lists_the_valid_names():
    p = jpsd_cli("enumerate", str(REF / "door.json"), "--solver", "foo")
    assert "glucose3" in p.stderr and "cadical153" in p.stderr


def test_custom_constraint_naming_an_unknown_label_fails():
    root = REF.parent.parent.parent
    p = jpsd_cli(
        "enumerate",
        str(root / "instances" / "motivating" / "harmful.json"),
        "--constraint",
        str(root / "encodings" / "never_share.py"),
    )
    assert p.returncode == 2 and "'y0' is not an observation" in p.stderr


def test_an_empty_answer_says_why():
    p = jpsd_cli("enumerate", str(REF / "hopeless.json"))
    assert "no sensor suffices: even the finest sensor" in p.stdout
    p = jpsd_cli("enumerate", str(REF / "door.json"), "--width", "2")
    assert "too strict" in p.stdout


def test_unexpected_errors_exit_70_in_one_line(monkeypatch, capsys):
    from jpsd.cli import commands
    from jpsd.cli import main as cli

    def boom(args):
        raise RuntimeError("synthetic failure")

    monkeypatch.setitem(commands.HANDLERS, "enumerate", boom)
    rc = cli.main(["enumerate", str(REF / "door.json")])
    err = capsys.readouterr().err
    assert rc == 70 and err.count("\n") == 1 and "synthetic failure" in err
    assert "--debug" in err


def test_constraints_are_validated_at_construction():
    with pytest.raises(ValueError, match="width"):
        Constraints(width=0)
    assert Constraints(overlap=0).as_dict() == {"overlap": 0}


@pytest.mark.parametrize(
    "name", ["two-routes.json", "random/rand-8-4-0.json", "random5/rand-10-5-2.json"]
)
def test_partition_runs_say_up_front_how_many_there_are(name):
    import json as _json
    import re

    p = jpsd_cli("enumerate", str(REF / name), "--partition", "--format", "json")
    doc = _json.loads(p.stdout)
    m = re.search(r"(\d+) sufficient partitions? in all", doc["note"])
    assert m and int(m.group(1)) == len(doc["covers"])


# -- small defects a new user met (issue 21), each held by a test -------------------------


def test_a_larger_conflict_reads_with_its_verb():
    from jpsd.sensing.words import conflict_words

    assert conflict_words([0b111], ("k1", "k5", "k6")) == "never show k1, k5 and k6 in one reading"


def test_report_table_says_yes_or_no():
    from jpsd.tasks.page import build_report
    from jpsd.world.model import load_world

    page, _ = build_report(load_world("instances/motivating/harmful.json"), pictures=0)
    table = page.split("<table", 1)[1].split("</table>", 1)[0]
    assert "True" not in table and "False" not in table


def test_outputs_past_the_observations_says_only_that_no_cover_fits():
    import subprocess
    import sys

    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "jpsd",
            "enumerate",
            "tests/data/reference/door.json",
            "--outputs",
            "1000",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "thousands" not in p.stdout and "admit no cover" in p.stdout


def test_distinctions_say_one_reading_suffices_and_list_no_single_observation():
    from jpsd.search.distinguish import distinctions
    from jpsd.world.model import load_world

    benign = load_world("instances/motivating/benign.json")
    d = distinctions(benign)
    assert d.one_reading and d.to_json(benign)["one_reading_suffices"]
    harmful = load_world("instances/motivating/harmful.json")
    free = distinctions(harmful).to_json(harmful)["free"]
    assert free and all(len(m) > 1 for m in free)


def test_distinctions_stop_cleanly_when_the_time_limit_ends_while_building():
    import json

    from jpsd.search.distinguish import distinctions
    from jpsd.world.generators import global_localisation
    from jpsd.world.model import world_from_dict

    world = world_from_dict(global_localisation(12, seed=1, width=5, height=5))
    d = distinctions(world, engine="local", time_limit=0.5)
    assert not d.complete and d.stats["stopped_in"]
    json.dumps(d.to_json(world))


def test_enumerate_passes_its_progress_on(monkeypatch, capsys):
    from jpsd.cli import main as cli
    from jpsd.runtime.progress import Progress

    monkeypatch.setattr(Progress, "QUIET_START", 0.0)
    monkeypatch.setattr(Progress, "EVERY", 0.0)
    assert cli.main(["enumerate", "instances/motivating/harmful.json", "--format", "json"]) == 0
    err = capsys.readouterr().err
    assert "jpsd:" in err and "covers" in err
    assert cli.main(["enumerate", "instances/motivating/harmful.json", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_action_sets_expand_by_distinct_successors_not_by_subsets():
    """Issue 21: 24 common actions under a stipulation were 2^24 action sets in one list."""
    import time as _time

    from jpsd.sensing.beliefs import BeliefGraph
    from jpsd.sensing.checker import check
    from jpsd.world.model import world_from_dict

    acts = [f"a{i}" for i in range(24)]
    doc = {
        "name": "many-actions",
        "observation_vertices": ["o", "p", "G"],
        "action_vertices": ["u", "v"],
        "edges": [
            {"from": "o", "to": "u", "labels": ["y"]},
            {"from": "p", "to": "v", "labels": ["z"]},
            {"from": "u", "to": "G", "labels": acts[:12]},
            {"from": "u", "to": "p", "labels": acts[12:]},
            {"from": "v", "to": "G", "labels": acts},
            {"from": "G", "to": "v", "labels": ["y"]},
        ],
        "initial": ["o"],
        "goal": ["G"],
        "stipulations": ["not known(p)"],
    }
    w = world_from_dict(doc)
    t = _time.perf_counter()
    g = BeliefGraph(w)
    assert _time.perf_counter() - t < 5  # 2^24 subsets took minutes
    choices = g.dyn.actions(1 << g.dyn.vindex["u"])
    names = {frozenset(g.dyn.names_of_mask(t)) for _, t in choices}
    assert names == {frozenset({"G"}), frozenset({"p"}), frozenset({"G", "p"})}
    # the plan must never know it is at p: from u take an action set reaching {G, p}
    assert check(g, [0b11]).sufficient


def test_max_memory_sizes_are_parsed_and_bad_ones_refused():
    from jpsd.errors import InputError
    from jpsd.runtime.interrupts import default_memory_bound, parse_size

    assert parse_size("2G") == 2 << 30 and parse_size("500M") == 500 << 20
    assert parse_size("1.5GiB") == 3 << 29 and parse_size("800") == 800 << 20
    assert parse_size("none") is None and parse_size(None) == default_memory_bound()
    assert default_memory_bound() <= 4 << 30
    for bad in ("lots", "-1G", "G"):
        with pytest.raises(InputError, match="--max-memory"):
            parse_size(bad)


def test_max_memory_stops_cleanly_with_partial_json_and_exit_3(tmp_path):
    """Issue 21: the all-sensors graph of a robot that may start anywhere took gigabytes;
    under --max-memory it stops inside the bound, says so, and the JSON is valid."""
    import json as _json

    from jpsd.world.generators import global_localisation

    world = tmp_path / "global.json"
    world.write_text(_json.dumps(global_localisation(12, seed=3)))
    probe = (
        "import resource, subprocess, sys\n"
        "r = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
        "sys.stdout.write(r.stdout); sys.stderr.write(r.stderr)\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr)\n"
        "sys.exit(r.returncode)\n"
    )
    cmd = [sys.executable, "-c", probe, sys.executable, "-m", "jpsd", "enumerate", str(world),
           "--engine", "local", "--format", "json", "--max-memory", "250M", "--max-beliefs",
           "5000000"]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 3, r.stderr[-800:]
    doc = _json.loads(r.stdout)
    assert doc["complete"] is False and doc["stopped_by"] == "memory"
    peak_kib = int(r.stderr.strip().splitlines()[-1])
    assert peak_kib <= 250 * 1024 * 1.1
    assert "memory bound" in r.stderr


def test_an_all_sensors_graph_far_past_the_memory_bound_is_refused_up_front(tmp_path):
    """Issue 21: estimate before building, and refuse in one line pointing to the oracle."""
    import json as _json
    import time as _time

    n = 18  # one belief sees 18 observations: 2^18 readings, about 256 MiB at least
    doc = {
        "name": "wide",
        "observation_vertices": [f"s{i}" for i in range(n)] + ["G", "T"],
        "action_vertices": [f"u{i}" for i in range(n)],
        "edges": [
            e
            for i in range(n)
            for e in (
                {"from": f"s{i}", "to": f"u{i}", "labels": [f"y{i}"]},
                {"from": f"u{i}", "to": "G", "labels": ["a" if i % 2 else "b"]},
                {"from": f"u{i}", "to": "T", "labels": ["b" if i % 2 else "a"]},
            )
        ],  # fmt: skip
        "initial": [f"s{i}" for i in range(n)],
        "goal": ["G"],
    }
    world = tmp_path / "wide.json"
    world.write_text(_json.dumps(doc))
    t = _time.monotonic()
    r = subprocess.run([sys.executable, "-m", "jpsd", "enumerate", str(world), "--max-memory",
                        "100M", "--engine", "local"], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert r.returncode == 2 and _time.monotonic() - t < 10
    assert "far past the memory bound of 100 MiB" in r.stderr and "oracle" in r.stderr
    assert r.stderr.count("\n") == 1
    # under auto the upper covers come from the oracle engine instead (issue 32): tell
    # the odd observations from the even ones, in well under the bound
    r = subprocess.run([sys.executable, "-m", "jpsd", "enumerate", str(world), "--max-memory",
                        "100M", "--format", "json"], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    out = _json.loads(r.stdout)
    assert r.returncode == 0 and out["complete"] and len(out["covers"]) == 1
    assert sorted(map(sorted, out["covers"][0]["maximal"])) == sorted(
        [sorted(f"y{i}" for i in range(p, n, 2)) for p in (0, 1)]
    )


@pytest.mark.parametrize(
    "name,words",
    [
        ("example:maps/rooms", "this is a MovingAI map: jpsd import grid example:maps/rooms"),
        ("example:maps/two-rooms", "this is a floor plan: jpsd import grid"),
        ("example:prism/grid", "this is a PRISM program: jpsd import prism"),
        ("example:rosmap/office", "this is a ROS map: jpsd import rosmap"),
    ],
)
def test_a_file_of_another_format_names_the_import_to_run(name, words):
    r = jpsd_cli("enumerate", name)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert words in r.stderr and "not valid JSON" not in r.stderr, r.stderr


def test_an_empty_file_says_so(tmp_path):
    for body in ("", "  \n\n"):
        (tmp_path / "w.json").write_text(body)
        r = jpsd_cli("check", tmp_path / "w.json", "--cover", "finest")
        assert r.returncode == 2 and "the file is empty" in r.stderr, r.stderr
