import json
import shutil
import subprocess
import sys
from pathlib import Path

from helpers import REF

from jpsd.batch import find_worlds, run_batch

SETTINGS = {
    "constraints": {
        "partition": False,
        "contiguous": False,
        "overlap": None,
        "width": None,
        "outputs": None,
    },
    "backend": "sat",
    "time_limit": 20,
    "compare": False,
    "render": False,
}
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


def test_batch_cli(tmp_path):
    src = _folder(tmp_path)
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "jpsd.cli",
            "batch",
            str(src),
            "--out",
            str(tmp_path / "o"),
            "--quiet",
            "--workers",
            "2",
        ],
        capture_output=True,
        text=True,
    )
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
