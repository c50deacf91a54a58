"""The pysat backend's race: a long Glucose call against CaDiCaL in a forked child.

Answers never depend on who wins; time limits and Ctrl-C stop both; no child
outlives its call.
"""

from __future__ import annotations

import sys
import threading
import time
import types
from array import array

import pytest
from helpers import process_gone

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="the race forks (Linux only)"
)


def _pigeons(n: int) -> list[list[int]]:
    """n+1 pigeons in n holes: unsatisfiable, and hard for every CDCL solver."""

    def v(p: int, h: int) -> int:
        return p * n + h + 1

    cl = [[v(p, h) for h in range(n)] for p in range(n + 1)]
    cl += [[-v(p, h), -v(q, h)] for h in range(n) for p in range(n + 1) for q in range(p)]
    return cl


def _backend(clauses: list[list[int]], top: int):
    from pysat.formula import IDPool

    from jpsd.backends.pysat_backend import PysatBackend

    enc = types.SimpleNamespace(
        clauses=clauses, cards=[], orders=[], pool=IDPool(start_from=top + 1), user_vars=set()
    )
    return PysatBackend(enc)


def test_every_call_raced_gives_the_same_covers(monkeypatch):
    from helpers import REF

    from jpsd.backends import pysat_backend
    from jpsd.search.engine import enumerate_covers
    from jpsd.world.model import load_world

    races = []
    close = pysat_backend.PysatBackend.close
    monkeypatch.setattr(
        pysat_backend.PysatBackend, "close", lambda be: (races.append(be.races), close(be))
    )
    # whether a call is raced is up to the scheduler (a tiny call often ends before the
    # watcher wakes), so the worlds go round until some call was: the answers are
    # compared every round
    for _ in range(20):
        for name in ("door", "privacy", "two-routes", "waiting"):
            world = load_world(REF / f"{name}.json")
            monkeypatch.setattr(pysat_backend, "RACE_AFTER", None)
            alone = sorted(c.cover for c in enumerate_covers(world))
            monkeypatch.setattr(pysat_backend, "RACE_AFTER", 0.0)
            raced = sorted(c.cover for c in enumerate_covers(world))
            assert raced == alone and alone
        if sum(races):
            break
    assert sum(races) > 0  # some calls were raced


def test_the_racer_answer_is_taken_when_it_comes_first():
    from jpsd.backends.pysat_backend import _Watch

    clauses = [[1, 2], [-1, 3], [-2, -3], [-3, 4]]
    stopped = threading.Event()
    be = types.SimpleNamespace(
        race_after=0.0, _clauses=array("i", [x for c in clauses for x in (*c, 0)]),
        races=0, race_wins=0,
        s=types.SimpleNamespace(interrupt=stopped.set),
    )  # fmt: skip
    watch = _Watch(be)
    call = watch.begin([-4], None)  # Glucose "runs" until the racer interrupts it
    assert stopped.wait(30)
    watch.end(call)
    assert call.won is not None and be.race_wins == 1 and process_gone(call.pid)
    sat, model = call.won
    true = {v for v in model if v > 0}
    assert sat and all(any((x > 0) == (abs(x) in true) for x in c) for c in clauses + [[-4]])
    stopped.clear()
    call = watch.begin([4, -1, -2], None)  # unsatisfiable under these assumptions
    assert stopped.wait(30)
    watch.end(call)
    assert call.won is not None and call.won[0] is False and be.races == 2


def test_time_limit_stops_both_and_kills_the_child():
    from jpsd.backends.base import Status

    be = _backend(_pigeons(11), 11 * 12)
    be.race_after = 0.05
    t0 = time.monotonic()
    st, _ = be.solve(time_limit=0.6)
    assert st is Status.UNKNOWN and time.monotonic() - t0 < 5
    assert be.races == 1 and be.race_wins == 0
    assert be.last_race is not None and be.last_race.fired and process_gone(be.last_race.pid)
    be.race_after = None
    assert be.solve([1, -1])[0] is Status.UNSAT  # the solver is usable after the race
    be.close()


def test_ctrl_c_stops_both_and_kills_the_child():
    from jpsd.runtime import interrupts

    be = _backend(_pigeons(11), 11 * 12)
    be.race_after = 0.05
    threading.Timer(0.5, lambda: interrupts._stop and interrupts._stop()).start()  # the watchdog
    with pytest.raises(KeyboardInterrupt):
        be.solve()
    assert be.races == 1 and process_gone(be.last_race.pid)
    be.close()
