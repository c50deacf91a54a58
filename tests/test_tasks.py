"""One task, every front end: the CLI's JSON, jpsd.tasks and ``batch --run`` agree."""

import contextlib
import io
import json
import random

import pytest
from helpers import REF

from jpsd.batch import make_settings, run_batch
from jpsd.cli.main import main
from jpsd.encode.partitions import blocks_of_pairs, subforest
from jpsd.search.optimizer import optimize
from jpsd.tasks import run_task
from jpsd.world.generators import global_localisation
from jpsd.world.model import load_world

#: wall-clock fields: the only ones two runs of one task may differ in
CLOCKS = {"seconds", "encode_seconds", "minimal_search_seconds", "first_seconds"}


def _cli_json(*argv: str) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.suppress(SystemExit):
        main([*argv, "--format", "json"])
    return json.loads(buf.getvalue())


def _no_clocks(doc):
    if isinstance(doc, dict):
        return {k: _no_clocks(v) for k, v in doc.items() if k not in CLOCKS}
    if isinstance(doc, list):
        return [_no_clocks(v) for v in doc]
    return doc


@pytest.mark.parametrize(
    "task,argv",
    [
        ("optimize", ["optimize"]),
        ("coarsest", ["enumerate", "--partition", "--coarsest"]),
        ("distinctions", ["distinctions"]),
    ],
)
@pytest.mark.parametrize("name", ["door.json", "two-routes.json", "waiting.json"])
def test_a_task_is_the_commands_own_json(task, argv, name):
    world = load_world(REF / name)
    got = run_task(task, world, time_limit=30)
    want = _cli_json(*argv, str(REF / name), "--time-limit", "30")
    # trace: when each bound was found (a clock too)
    for d in (got.doc, want):
        for step in d.get("trace", []):
            step.pop("seconds", None)
    assert _no_clocks(got.doc) == _no_clocks(want)
    assert got.complete == want.get("complete", want.get("optimal"))


def test_batch_runs_optimize_with_the_commands_costs(tmp_path):
    src = tmp_path / "worlds"
    src.mkdir()
    for k, seed in ((12, 0), (16, 1), (24, 2)):
        doc = global_localisation(k, seed=seed, width=7, height=6)
        (src / f"gl{k}.json").write_text(json.dumps(doc))
    out = tmp_path / "out"
    settings = make_settings(time_limit=60, run="optimize")
    results, finished = run_batch([str(src)], out, settings, workers=2, progress=False)
    assert finished and len(results) == 3
    for r in results:
        want = optimize(load_world(r["world"]), time_limit=60)
        assert r["status"] == "ok" and r["complete"] and want.optimal
        assert r["result"]["cost"] == want.cost
        assert r["answer"] == f"{want.cost} reading{'' if want.cost == 1 else 's'} (optimal)"
    summary = (out / "summary.md").read_text()
    assert "answer" in summary and "readings (optimal)" in summary


def test_batch_run_is_part_of_the_key_only_when_it_is_not_enumerate():
    assert "run" not in make_settings(time_limit=5)
    assert make_settings(time_limit=5, run="coarsest")["run"] == "coarsest"


def test_batch_refuses_constraints_a_task_does_not_take(tmp_path, capsys):
    code = main(["batch", str(REF / "door.json"), "--out", str(tmp_path), "--run", "coarsest",
                 "--contiguous"])  # fmt: skip
    assert code == 2
    assert "--run" in capsys.readouterr().err


def test_subforest_keeps_exactly_the_paths_that_join_each_set():
    rng = random.Random(7)
    for _ in range(300):
        n = rng.randint(2, 9)
        forest = []
        for b in range(1, n):  # a random forest: each vertex joins an earlier one, or not
            if rng.random() < 0.8:
                forest.append((rng.randrange(b), b))
        blocks = blocks_of_pairs(n, forest)
        sets = []
        for blk in blocks:
            ys = [y for y in range(n) if blk >> y & 1]
            if len(ys) > 1 and rng.random() < 0.7:
                sets.append(sum(1 << y for y in rng.sample(ys, rng.randint(2, len(ys)))))
        got = subforest(forest, sets)
        assert set(got) <= set(forest)

        assert _holds(n, got, sets)
        assert all(not _holds(n, [p for p in got if p != q], sets) for q in got)  # none spare


def _holds(n, pairs, sets):
    bl = blocks_of_pairs(n, pairs)
    return all(any(s & b == s for b in bl) for s in sets)


def test_batch_world_set_by_run_optimize_on_a_world_with_stipulations_is_bad_input(tmp_path):
    worlds = [p for p in sorted(REF.glob("*.json")) if p.name != "expected.json"]
    stip = next((p for p in worlds if _has_stipulations(p)), None)
    if stip is None:
        pytest.skip("no reference world with stipulations")
    settings = make_settings(time_limit=20, run="coarsest")
    results, _ = run_batch([str(stip)], tmp_path / "o", settings, workers=1, progress=False)
    assert results[0]["status"] == "bad input" and "stipulation" in results[0]["error"]


def _has_stipulations(path) -> bool:
    try:
        return bool(load_world(path).stipulations)
    except Exception:  # noqa: BLE001 - a file that is not a world
        return False


def test_upper_run_chooses_the_engine_once_and_the_cli_lists_its_covers():
    """``tasks.upper_run`` is what ``enumerate`` iterates: nothing can suffice (the finest
    sensor fails), past the all-sensors graph (the oracle engine's lazy covers), or the
    all-sensors enumeration; the CLI's covers are the run's own."""
    from jpsd.search.engine import Enumeration
    from jpsd.search.finest import finest
    from jpsd.search.lazycovers import LazyEnumeration
    from jpsd.tasks import NoSensor, upper_run
    from jpsd.world.model import world_from_dict

    door = load_world(REF / "door.json")
    run = upper_run(door, finest=finest(door))
    assert isinstance(run, Enumeration)
    got = [c.sets for c in run]
    assert (
        got and [c["sets"] for c in _cli_json("enumerate", str(REF / "door.json"))["covers"]] == got
    )
    wide = world_from_dict(global_localisation(12, seed=1, width=5, height=4, harmful_walls=True))
    assert isinstance(upper_run(wide, finest=finest(wide), limit=1), LazyEnumeration)
    failing = world_from_dict(global_localisation(12, seed=0, width=5, height=5, fail=True))
    run = upper_run(failing, finest=finest(failing))
    assert isinstance(run, NoSensor) and run.complete and list(run) == []
