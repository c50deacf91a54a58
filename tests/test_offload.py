"""The second core (``jpsd.runtime.offload``, ``enumerate --jobs``): texts in order, errors
raised in the parent, no child left behind, and the same list as one process writes."""

import json
import signal
import subprocess
import sys
import time

import pytest
from helpers import jpsd_cli, process_gone

from jpsd.runtime.offload import CAN_FORK, Offload, OffloadError
from jpsd.world.generators import grid_localisation

pytestmark = pytest.mark.skipif(not CAN_FORK, reason="the worker is forked (Linux)")


def test_texts_come_back_in_order_and_large_ones_do_not_deadlock():
    # each payload and each answer is larger than a pipe's buffer (64 KiB): neither side
    # may wait on a write while the other does
    off = Offload(lambda p: p.decode()[::-1] * 3, in_flight=4)
    sent = [(f"{i:06d}" * 20_000) for i in range(40)]
    got: list[str] = []
    for s in sent:
        off.submit(s.encode())
        off.flush(got.append)
    pid = off.pid
    off.finish(got.append)
    assert got == [s[::-1] * 3 for s in sent]
    assert off.pid is None and process_gone(pid)


def test_an_error_in_the_work_is_raised_in_the_parent():
    def work(p: bytes) -> str:
        if p == b"bad":
            raise ValueError("no such cover")
        return p.decode()

    off = Offload(work)
    got: list[str] = []
    off.submit(b"a")
    off.submit(b"bad")
    with pytest.raises(OffloadError, match="ValueError: no such cover"):
        off.finish(got.append)
    assert got in ([], ["a"]) and off.pid is None


def test_close_ends_the_child_at_once():
    off = Offload(lambda p: (time.sleep(30), "late")[1])
    off.submit(b"x")
    pid = off.pid
    t0 = time.monotonic()
    off.close()
    assert time.monotonic() - t0 < 5 and process_gone(pid)


@pytest.fixture(scope="module")
def long_world(tmp_path_factory):
    # 100+ upper covers in about a second: past the default's 32, so both ways are tested
    p = tmp_path_factory.mktemp("w") / "grid9.json"
    p.write_text(json.dumps(grid_localisation(9, seed=0, width=7, height=6, n_starts=4)))
    return p


def _without_times(doc: dict) -> dict:
    doc = dict(doc)
    doc.pop("stats", None)
    return doc


@pytest.mark.parametrize("flags", [[], ["--plans", "--limit", "60"], ["--all", "--limit", "60"]])
def test_two_processes_write_what_one_writes_json(long_world, flags):
    one = jpsd_cli("enumerate", str(long_world), "--format", "json", "--jobs", "1", *flags)
    two = jpsd_cli("enumerate", str(long_world), "--format", "json", "--jobs", "2", *flags)
    default = jpsd_cli("enumerate", str(long_world), "--format", "json", *flags)
    assert one.returncode == two.returncode == default.returncode
    a, b, c = (json.loads(p.stdout) for p in (one, two, default))
    assert len(a["covers"]) > 32
    assert _without_times(a) == _without_times(b) == _without_times(c)


@pytest.mark.parametrize("fmt", ["jsonl", "text"])
def test_two_processes_write_what_one_writes(long_world, fmt):
    one = jpsd_cli("enumerate", str(long_world), "--format", fmt, "--jobs", "1", "--plans")
    two = jpsd_cli("enumerate", str(long_world), "--format", fmt, "--jobs", "2", "--plans")
    assert one.returncode == two.returncode == 0
    # the closing line's seconds differ; every cover's line is the same
    assert one.stdout.splitlines()[:-1] == two.stdout.splitlines()[:-1]
    assert len(one.stdout.splitlines()) > 40


def test_ctrl_c_with_two_processes_keeps_every_cover_found(tmp_path):
    world = tmp_path / "grid11.json"
    world.write_text(json.dumps(grid_localisation(11, seed=0, width=7, height=6, n_starts=4)))
    cmd = ["enumerate", str(world), "--format", "jsonl", "--jobs", "2"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "jpsd", *cmd],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(2.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    if proc.returncode == 0:  # finished before the signal: nothing to test
        return
    assert proc.returncode == 130, err[-500:]
    lines = [json.loads(x) for x in out.splitlines()]
    covers = [x for x in lines if x["type"] == "cover"]
    # every cover found is written, in order, and the summary counts them all
    assert [c["index"] for c in covers] == list(range(1, len(covers) + 1))
    assert lines[-1]["type"] == "summary" and lines[-1]["covers"] == len(covers)
    assert lines[-1]["complete"] is False and "Traceback" not in err


def test_a_cover_failing_its_recheck_in_the_worker_is_one_line_and_exit_70(long_world):
    # the worker's re-check is the solver-free one: planted to fail, it stops the run as
    # the re-check in one process does (an unexpected error), not as a hang or a traceback
    code = (
        "import sys\n"
        "from jpsd.search import engine\n"
        "def finish(self, found):\n"
        "    raise RuntimeError('encoding bug: insufficient cover (planted)')\n"
        "engine.Enumeration.finish = finish\n"
        "sys.argv = ['jpsd', *sys.argv[1:]]\n"
        "from jpsd._entry import main\n"
        "main()\n"
    )
    cmd = ["enumerate", str(long_world), "--format", "json", "--jobs", "2"]
    p = subprocess.run([sys.executable, "-c", code, *cmd], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert p.returncode == 70, p.stderr[-500:]
    assert "planted" in p.stderr and "Traceback" not in p.stderr
