"""The warm world processes: one world's crash, print or memory never reaches the next."""

from helpers import REF

from jpsd.batch import Task, make_settings, strip_timing
from jpsd.batch import child as child_mod

SETTINGS = {**make_settings(time_limit=30), "name": "door.json"}


def _task(tmp_path, body=None, world="door.json"):
    custom = ()
    if body is not None:
        p = tmp_path / "c.py"
        p.write_text(body)
        custom = ((str(p), body),)
    path = REF / world
    return Task(str(path), path.read_bytes(), dict(SETTINGS), custom)


def _pid():
    return child_mod._local.child.proc.pid


def test_a_world_that_kills_its_process_is_a_crash_and_the_next_one_runs(tmp_path):
    try:
        bad = _task(
            tmp_path,
            "import os, sys\n\ndef constrain(enc):\n"
            "    print('about to die', file=sys.stderr, flush=True)\n    os._exit(3)\n",
        )
        res, files = child_mod.run_isolated(bad)
        assert res["status"] == "crash" and res["error"] == "about to die" and files == {}
        assert res["key"] == bad.key and not res["complete"]
        good, _ = child_mod.run_isolated(_task(tmp_path))
        assert good["status"] == "ok" and good["covers"] == [[["a"], ["b"]]]
    finally:
        child_mod.close_children()


def test_print_in_a_constraint_file_does_not_break_the_protocol(tmp_path):
    try:
        body = "def constrain(enc):\n    print('x' * 100000)\n"
        res, _ = child_mod.run_isolated(_task(tmp_path, body))
        assert res["status"] == "ok" and res["complete"]
    finally:
        child_mod.close_children()


def test_a_child_serves_many_worlds_then_is_replaced(monkeypatch, tmp_path):
    monkeypatch.setattr(child_mod, "MAX_TASKS", 3)
    try:
        pids = []
        for _ in range(4):
            res, _ = child_mod.run_isolated(_task(tmp_path))
            assert res["status"] == "ok"
            pids.append(_pid() if child_mod._local.child else None)
        # warm for three worlds, then a fresh process for the fourth
        assert pids[0] == pids[1] and pids[2] is None and pids[3] not in (None, pids[0])
    finally:
        child_mod.close_children()


def test_a_child_past_its_memory_bound_is_replaced(monkeypatch, tmp_path):
    monkeypatch.setattr(child_mod, "MAX_RSS_MIB", 1)
    try:
        child_mod.run_isolated(_task(tmp_path))
        assert child_mod._local.child is None  # every child passes 1 MiB: none is kept
    finally:
        child_mod.close_children()


def test_a_worlds_results_do_not_depend_on_what_ran_before_it(tmp_path):
    try:
        alone, _ = child_mod.run_isolated(_task(tmp_path, world="waiting.json"))
        child_mod.close_children()
        for w in ("two-routes.json", "door.json", "hopeless.json"):
            child_mod.run_isolated(_task(tmp_path, world=w))
        after, _ = child_mod.run_isolated(_task(tmp_path, world="waiting.json"))
        assert strip_timing(alone) == strip_timing(after)
    finally:
        child_mod.close_children()


def test_the_child_refuses_to_be_run_by_hand():
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "jpsd.batch"], capture_output=True, text=True)
    assert p.returncode == 1 and "started by jpsd batch" in p.stderr


def test_a_task_reads_no_file_the_client_read(tmp_path):
    # the paths name files that do not exist where the task runs: only the text counts
    body = "def constrain(enc):\n    pass\n"
    task = Task(
        "/nowhere/door.json",
        (REF / "door.json").read_bytes(),
        {**SETTINGS, "custom": ["/nowhere/c.py"]},
        (("/nowhere/c.py", body),),
    )
    try:
        res, _ = child_mod.run_isolated(task)
        assert res["status"] == "ok" and res["covers"] == [[["a"], ["b"]]]
        assert res["world"] == "/nowhere/door.json"
    finally:
        child_mod.close_children()
