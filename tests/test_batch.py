import json
import shutil
import subprocess
import sys
from pathlib import Path

from helpers import REF

from jpsd.batch import find_worlds, make_settings, run_batch

SETTINGS = make_settings(time_limit=20)
BAD = Path(__file__).parent / "bad_worlds"


def _folder(tmp_path):
    src = tmp_path / "worlds"
    src.mkdir()
    for name in ("door.json", "two-routes.json", "waiting.json", "expected.json"):
        shutil.copy(REF / name, src / name)
    shutil.copy(BAD / "not-json.json", src / "broken.json")
    return src


def _by_name(results):
    return {Path(r["world"]).name: r for r in results}


def test_bad_file_among_good_ones_is_recorded_not_fatal(tmp_path):
    src = _folder(tmp_path)
    out = tmp_path / "out"
    results, finished = run_batch([str(src)], out, SETTINGS, workers=2, progress=False)
    r = _by_name(results)
    assert finished and set(r) == {"door.json", "two-routes.json", "waiting.json", "broken.json"}
    assert r["broken.json"]["status"] == "bad input" and "broken.json" in r["broken.json"]["error"]
    assert r["door.json"]["covers"] == [[["a"], ["b"]]] and r["door.json"]["count"] == 1
    assert r["two-routes.json"]["count"] == 16512441
    summary = (out / "summary.csv").read_text().splitlines()
    assert len(summary) == 5 and "upper covers" in summary[0]
    assert "bad input" in (out / "summary.md").read_text()


def test_rerun_skips_complete_unchanged_and_reruns_changed(tmp_path):
    src = _folder(tmp_path)
    out = tmp_path / "out"
    run_batch([str(src)], out, SETTINGS, workers=2, progress=False)
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")}
    # change one world: only it reruns
    door = json.loads((src / "door.json").read_text())
    door["description"] = "edited"
    (src / "door.json").write_text(json.dumps(door))
    results, _ = run_batch([str(src)], out, SETTINGS, workers=2, progress=False)
    after = {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")}
    changed = {n for n in after if after[n] != stamps.get(n)}
    assert len(changed) == 2  # door (edited) and broken.json (never complete)
    assert any(n.startswith("worlds__door") or "door" in n for n in changed)
    # changed settings rerun everything
    s2 = {**SETTINGS, "constraints": {**SETTINGS["constraints"], "partition": True}}
    results, _ = run_batch([str(src)], out, s2, workers=2, progress=False)
    assert _by_name(results)["two-routes.json"]["upper_covers"] == 47  # partitions now
    assert _by_name(results)["two-routes.json"]["settings"]["constraints"]["partition"]


def test_parallel_equals_serial(tmp_path):
    paths = [str(REF / "random")]
    r1, _ = run_batch(paths, tmp_path / "a", SETTINGS, workers=1, progress=False)
    r2, _ = run_batch(paths, tmp_path / "b", SETTINGS, workers=2, progress=False)

    def strip(rs):
        return {r["world"]: (r["covers"], r["count"], r["upper_covers"]) for r in rs}

    assert strip(r1) == strip(r2) and len(r1) == len(find_worlds(paths))


def test_time_out_is_recorded(tmp_path):
    s = {**SETTINGS, "time_limit": 0.0}
    results, _ = run_batch([str(REF / "two-routes.json")], tmp_path / "o", s, progress=False)
    (r,) = results
    assert r["complete"] is False and r["status"] == "time-out"


def _batch(*args):
    return subprocess.run(
        [sys.executable, "-m", "jpsd", "batch", *args], capture_output=True, text=True
    )


def test_batch_cli(tmp_path):
    src = _folder(tmp_path)
    p = _batch(str(src), "--out", str(tmp_path / "o"), "--quiet", "--workers", "2")
    assert p.returncode == 3  # one world not complete (the broken file)
    assert "4 worlds: 3 complete, 1 not" in p.stdout


def test_batch_render_draws_world_and_first_plan(tmp_path):
    s = {**SETTINGS, "render": True}
    paths = [str(REF / "door.json"), str(REF / "hopeless.json")]
    results, _ = run_batch(paths, tmp_path / "o", s, progress=False)
    r = _by_name(results)
    assert set(r["door.json"]["pictures"]) == {"world", "plan"}
    assert set(r["hopeless.json"]["pictures"]) == {"world"}  # no sufficient sensor: no plan
    for msg in r["door.json"]["pictures"].values():
        assert msg.startswith("wrote") or "not found" in msg


def test_batch_with_custom_constraint(tmp_path):
    enc = Path(__file__).resolve().parent.parent / "encodings" / "at_most_k_readings.py"
    s = {**SETTINGS, "custom": [str(enc)]}
    results, _ = run_batch([str(REF / "two-routes.json")], tmp_path / "o", s, progress=False)
    (r,) = results
    assert r["complete"] and all(len(c) <= 3 for c in r["covers"])
    assert r["count_method"] == "enumeration of every solution"


def _slow_folder(tmp_path, n=2):
    import json as _json

    from jpsd.world.generators import grid_localisation

    d = tmp_path / "slow"
    d.mkdir()
    for i in range(n):
        doc = grid_localisation(11, seed=0, width=7, height=6, n_starts=4)
        doc["name"] = f"slow{i}"
        (d / f"slow{i}.json").write_text(_json.dumps(doc))
    return d


def _children(pid):
    import subprocess as sp

    out = sp.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _alive(pid):
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is dead for our purposes
        return "Z" not in open(f"/proc/{pid}/stat").read().split()[2]
    except OSError:
        return False


def test_workers_die_with_a_killed_parent(tmp_path):
    import signal
    import subprocess as sp
    import time

    folder = _slow_folder(tmp_path)
    parent = sp.Popen(
        [
            sys.executable,
            "-m",
            "jpsd",
            "batch",
            str(folder),
            "--out",
            str(tmp_path / "o"),
            "--quiet",
            "--workers",
            "2",
            "--compare",
        ],
        stdout=sp.DEVNULL,
        stderr=sp.DEVNULL,
    )
    kids = []
    for _ in range(50):
        time.sleep(0.1)
        kids = _children(parent.pid)
        if kids:
            break
    assert kids, "no worker started"
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    time.sleep(5)
    assert not [k for k in kids if _alive(k)]


def test_a_second_batch_on_the_same_out_is_refused(tmp_path):
    import subprocess as sp
    import time

    folder = _slow_folder(tmp_path, 1)
    out = tmp_path / "o"
    first = sp.Popen(
        [
            sys.executable,
            "-m",
            "jpsd",
            "batch",
            str(folder),
            "--out",
            str(out),
            "--quiet",
            "--compare",
        ],
        stdout=sp.DEVNULL,
        stderr=sp.DEVNULL,
    )
    try:
        for _ in range(100):
            time.sleep(0.1)
            if (out / ".jpsd-batch.lock").exists():
                break
        time.sleep(0.3)
        second = sp.run(
            [sys.executable, "-m", "jpsd", "batch", str(folder), "--out", str(out)],
            capture_output=True,
            text=True,
        )
        assert second.returncode == 2 and f"process {first.pid}" in second.stderr
    finally:
        first.kill()
        first.wait()


def test_unwritable_out_is_one_line_before_any_work(tmp_path):
    import subprocess as sp

    f = tmp_path / "a-file"
    f.write_text("x")
    for out in (f, f / "below"):
        p = sp.run(
            [sys.executable, "-m", "jpsd", "batch", str(REF), "--out", str(out)],
            capture_output=True,
            text=True,
        )
        assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--out" in p.stderr


def test_non_world_json_is_skipped_with_a_note(tmp_path):
    import shutil
    import subprocess as sp

    d = tmp_path / "mixed"
    d.mkdir()
    shutil.copy(REF / "door.json", d / "door.json")
    (d / "cover.json").write_text('[["a"], ["b"]]')
    (d / "sensor.json").write_text('{"a": [1], "b": [2]}')
    p = sp.run(
        [
            sys.executable,
            "-m",
            "jpsd",
            "batch",
            str(d),
            "--out",
            str(tmp_path / "o"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    assert p.stderr.count("note: skipped") == 2 and "1 world: 1 complete" in p.stdout


def test_batch_json_names_what_is_not_complete(tmp_path):
    src = _folder(tmp_path)
    p = _batch(str(src), "--out", str(tmp_path / "o"), "--quiet", "--format", "json")
    doc = json.loads(p.stdout)
    assert p.returncode == 3 and doc["worlds"] == 4 and doc["complete"] == 3
    assert doc["finished"] and doc["stopped"] is None
    (bad,) = doc["incomplete"]
    assert bad["world"].endswith("broken.json") and bad["status"] == "bad input"
    assert all(Path(f).is_file() for f in doc["summary"])


def test_a_world_named_twice_runs_once_and_no_worlds_is_one_line(tmp_path):
    src = _folder(tmp_path)
    door = str(src / "door.json")
    p = _batch(
        door, door, str(src), "--out", str(tmp_path / "o"), "--format", "json", "--workers", "2"
    )
    assert json.loads(p.stdout)["worlds"] == 4
    assert p.stderr.splitlines()[0] == "jpsd batch: 4 of 4 worlds to run, on 2 local processes"
    empty = tmp_path / "empty"
    empty.mkdir()
    p = _batch(str(empty), "--out", str(tmp_path / "o2"))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "no world files" in p.stderr
    assert not (tmp_path / "o2").exists()


def test_a_world_too_big_to_read_is_recorded_without_a_worker(tmp_path):
    src = tmp_path / "w"
    src.mkdir()
    shutil.copy(REF / "door.json", src / "door.json")
    with open(src / "huge.json", "wb") as f:  # sparse: 65 MiB of nothing, past the 64 MiB cap
        f.truncate(65 << 20)
    results, finished = run_batch([str(src)], tmp_path / "o", SETTINGS, workers=1, progress=False)
    r = _by_name(results)
    assert finished and r["door.json"]["complete"]
    assert r["huge.json"]["status"] == "bad input" and "64 MiB" in r["huge.json"]["error"]


def test_a_cut_short_result_file_is_run_again(tmp_path):
    out = tmp_path / "o"
    run_batch([str(REF / "door.json")], out, SETTINGS, workers=1, progress=False)
    (res,) = [p for p in out.glob("*.json")]
    res.write_text(res.read_text()[:40])  # as after a disk filled up mid-write elsewhere
    (r,), _ = run_batch([str(REF / "door.json")], out, SETTINGS, workers=1, progress=False)
    assert r["complete"] and json.loads(res.read_text())["covers"] == [[["a"], ["b"]]]


def test_result_files_are_named_relative_to_the_named_folder(tmp_path):
    """Issue 21: names were the flattened absolute path (tmp__tmp.XXXX__in__world-62b40a)."""
    src = tmp_path / "deep" / "in"
    (src / "sub").mkdir(parents=True)
    shutil.copy(REF / "door.json", src / "sub" / "door.json")
    shutil.copy(REF / "door.json", src / "top.json")
    out = tmp_path / "o"
    run_batch([str(src)], out, {"mode": "upper"}, progress=False)
    names = sorted(p.name for p in out.glob("*.json"))
    assert [n.rsplit("-", 1)[0] for n in names] == ["sub__door", "top"], names


def test_a_world_past_the_memory_bound_is_recorded_and_the_batch_goes_on(tmp_path):
    """Issue 21: batch records the memory stop per world and goes on. (Under a fabrication
    constraint the global world needs its all-sensors graph: the oracle engine, which
    answers it plain in a second, takes no constraints.)"""
    from jpsd.batch import make_settings
    from jpsd.world.constraints import Constraints
    from jpsd.world.generators import global_localisation

    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(REF / "door.json", src / "door.json")
    (src / "global.json").write_text(json.dumps(global_localisation(12, seed=3)))
    settings = make_settings(Constraints(overlap=1), time_limit=120, max_memory=250 << 20)
    results, finished = run_batch([str(src)], tmp_path / "o", settings, progress=False)
    r = _by_name(results)
    assert finished and r["door.json"]["status"] == "ok"
    assert r["global.json"]["status"] == "memory (killed)"
    assert "memory bound of 250 MiB" in r["global.json"]["error"]


def test_summary_prints_counts_as_the_cli_does(tmp_path):
    """A 232-digit count is '≈ 3.0e231' in summary.md (issue 33); summary.csv keeps digits."""
    from jpsd.batch.files import write_summary

    huge = 3 * 10**231
    write_summary(tmp_path, [{"world": "w.json", "status": "ok", "count": huge},
                             {"world": "v.json", "status": "ok", "count": 12}])  # fmt: skip
    md = (tmp_path / "summary.md").read_text()
    assert "≈ 3.0e231" in md and str(huge) not in md and "| 12 |" in md
    assert str(huge) in (tmp_path / "summary.csv").read_text()


def test_a_rerun_on_some_worlds_keeps_every_row(tmp_path):
    """Rerunning on a subset into the same --out merges the summary (issue 33)."""
    src = _folder(tmp_path)
    out = tmp_path / "out"
    run_batch([str(src)], out, SETTINGS, workers=2, progress=False)
    before = (out / "summary.csv").read_text().splitlines()
    one = tmp_path / "one"
    one.mkdir()
    (one / "door.json").write_text((src / "door.json").read_text())
    run_batch([str(one)], out, SETTINGS, workers=1, progress=False)
    after = (out / "summary.csv").read_text().splitlines()
    assert len(after) == len(before) + 1  # the new door row beside every earlier one
    for name in ("two-routes.json", "waiting.json", "door.json"):
        assert sum(name in row for row in after) >= 1
