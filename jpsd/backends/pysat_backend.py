"""python-sat adapter: CNF, cardinalities via pysat.card, ranks as bit comparators.

A call to an interruptible solver (Glucose, the default) that runs past
:data:`RACE_AFTER` seconds is raced against CaDiCaL in a forked child process
on the same clauses and assumptions: whichever answers first is the answer,
and the loser is interrupted (Glucose) or killed (the child). CaDiCaL proves
the enumeration's last, hard UNSAT several times faster, but cannot be
interrupted inside python-sat; in a child it can be killed, so time limits
and Ctrl-C still hold. Invariant: no child outlives the call that forked it.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import threading
import time
from array import array
from collections.abc import Sequence

from ..runtime.offload import CAN_FORK, prctl
from .base import Backend, Status

# measured on the grid family (docs/history.md): Glucose 3 was fastest and,
# unlike CaDiCaL, can be interrupted, so time limits hold inside a call
DEFAULT_SOLVER = "glucose3"
#: a call still running after this many seconds is raced (the loop's calls take ~0.01 s:
#: only the rare hard ones, above all the final completeness proof, are raced)
RACE_AFTER = 0.1
#: the racer: on the |Y| = 32 scale world's final UNSAT, 1.6 s against Glucose's 7.0 s
RACE_SOLVER = "cadical195"
#: a backend's watch thread ends after this many seconds without a call
_IDLE = 5.0


def _rank_bits(size: int) -> int:
    return max(1, (size - 1).bit_length())


def cnf_of(enc):
    """Every constraint of ``enc`` as CNF; new variables come from ``enc.pool``."""
    import time

    from pysat.card import CardEnc, EncType
    from pysat.formula import CNF

    from ..errors import TimeLimit

    deadline = getattr(enc, "deadline", None)

    def tick(i: int) -> None:  # a large encoding's CNF takes seconds: bounded like its build
        if not i & 1023 and deadline is not None and time.monotonic() > deadline:
            raise TimeLimit("the encoding's CNF")

    cnf = CNF()
    for c in enc.clauses:
        cnf.append(c)
    for i, card in enumerate(enc.cards):
        tick(i)
        lits = list(card.lits)
        if card.kind == "<=" and card.bound >= len(lits):
            continue
        if card.kind != "<=" and card.bound > len(lits):
            cnf.append([])  # more than every literal: unsatisfiable, not an encoder error
            continue
        fn = {"<=": CardEnc.atmost, ">=": CardEnc.atleast, "==": CardEnc.equals}[card.kind]
        enc_type = EncType.pairwise if card.bound == 1 and len(lits) <= 6 else EncType.seqcounter
        if not lits:
            if card.kind != "<=" and card.bound > 0:
                cnf.append([])
            continue
        part = fn(lits=lits, bound=card.bound, vpool=enc.pool, encoding=enc_type)
        cnf.extend(part.clauses)
    for k, o in enumerate(enc.orders):
        tick(k)
        # lit -> bits(a) > bits(b), most significant bit first; g_i: "a > b on bits i.."
        nb = _rank_bits(o.size)
        xa = [enc.pool.id(("rankbit", o.a, i)) for i in range(nb)]
        xb = [enc.pool.id(("rankbit", o.b, i)) for i in range(nb)]
        gs = [o.lit] + [enc.pool.id(("gt", o.lit, i)) for i in range(1, nb)]
        for i in range(nb):
            g, a, b = gs[i], xa[i], xb[i]
            cnf.append([-g, a, -b])  # not (a_i = 0 and b_i = 1)
            if i + 1 < nb:
                cnf.append([-g, -a, -b, gs[i + 1]])  # equal bits: decide lower
                cnf.append([-g, a, b, gs[i + 1]])
            else:
                cnf.append([-g, -a, -b])  # last bit must be strictly greater
                cnf.append([-g, a, b])
    return cnf


class PysatBackend(Backend):
    requires = ("pysat.solvers", "pysat.card", "pysat.formula")

    def __init__(self, enc, solver: str | None = None) -> None:
        from pysat.solvers import Solver

        self.enc = enc
        self.solver_name = solver or DEFAULT_SOLVER
        self.name = f"pysat:{self.solver_name}"
        cnf = cnf_of(enc)
        self.n_clauses = len(cnf.clauses)
        self.n_vars = enc.pool.top
        try:
            self.s = Solver(name=self.solver_name, bootstrap_with=cnf.clauses)
        except Exception as err:  # pysat raises bare exceptions for unknown names
            from ..errors import InputError

            raise InputError(
                "", "--solver", f"pysat cannot start {self.solver_name!r}: {err}"
            ) from None
        self.user = enc.user_vars
        self.calls = 0
        self.interruptible = not self.solver_name.startswith(("cadical", "cd", "lingeling", "lgl"))
        # Linux only: macOS forks a threaded process badly where system frameworks are
        # loaded (its multiprocessing spawns for that reason), Windows cannot fork
        self.race_after: float | None = RACE_AFTER if self.interruptible and CAN_FORK else None
        self.races = 0  # calls raced
        self.race_wins = 0  # calls the racer answered first
        # every clause the solver holds, for the racer: flat, each ended by 0 (4 bytes a
        # literal, where a list of lists would double a large encoding's memory)
        self._clauses = array("i")
        if self.race_after is not None:
            for c in cnf.clauses:
                self._clauses.extend(c)
                self._clauses.append(0)
        self._model: list[int] | None = None  # the racer's model, when it won the last call
        self._watch: _Watch | None = None
        self.last_race: _Call | None = None

    def add_clause(self, lits: Sequence[int]) -> None:
        lits = list(lits)
        if self.race_after is not None:
            self._clauses.extend(lits)
            self._clauses.append(0)
        self.s.add_clause(lits)

    def solve(self, assumptions=(), time_limit=None):
        from ..runtime import interrupts

        self.calls += 1
        self._model = None
        if time_limit is not None and time_limit <= 0:
            return Status.UNKNOWN, set()
        assumptions = list(assumptions)
        if not self.interruptible:
            # CaDiCaL cannot be interrupted: the limit is then checked between calls
            ok = self.s.solve(assumptions=assumptions)
        else:
            if self._watch is None:
                self._watch = _Watch(self)
            call = self._watch.begin(assumptions, time_limit)
            self.last_race = call
            try:
                # always the interruptible call: Ctrl-C reaches it through the watchdog
                with interrupts.solving(self.s.interrupt):
                    try:
                        ok = self.s.solve_limited(assumptions=assumptions, expect_interrupt=True)
                    finally:
                        self._watch.end(call)
            except NotImplementedError:  # this solver cannot be interrupted
                self.interruptible = False
                ok = self.s.solve(assumptions=assumptions)
            finally:
                if self.interruptible:
                    self.s.clear_interrupt()
            if call.won is not None:
                ok, self._model = call.won
            elif ok is None and not call.fired:
                raise KeyboardInterrupt  # stopped by Ctrl-C, not by the clock
        if ok is None:
            return Status.UNKNOWN, set()
        if not ok:
            return Status.UNSAT, set()
        model = self._model if self._model is not None else self.s.get_model()
        true = {v for v in self.user if v <= len(model) and model[v - 1] > 0}
        return Status.SAT, true

    def prefer(self, lits: Sequence[int]) -> None:
        try:
            self.s.set_phases(list(lits))
        except NotImplementedError:  # some pysat solvers take no phases: a hint only
            pass

    def model(self) -> set[int]:
        model = self._model if self._model is not None else self.s.get_model()
        return {v for v in model or () if v > 0}

    def close(self) -> None:
        self.s.delete()


class _Call:
    """One solver call as the watch sees it (every field is guarded by the watch's lock)."""

    def __init__(self, assumptions: list[int], limit: float | None) -> None:
        self.assumptions = assumptions
        self.t0 = time.monotonic()
        self.limit = limit
        self.seen = False  # the watch took it up (or the call ended first)
        self.over = False  # the solver returned: no interrupt for this call any more
        self.fired = False  # the time limit interrupted it
        self.pid: int | None = None  # the racer's process
        self.won: tuple[bool, list[int]] | None = None  # the racer's (sat, model)
        self.done = threading.Event()  # the watch let go of it (its child reaped)


class _Watch:
    """One thread per backend for every call's clock: the time limit, and the race.

    Started with the first call and gone after :data:`_IDLE` s without one, so no
    thread is made per call (the loop makes thousands of 5 ms calls). For a call
    still running at ``race_after`` it forks CaDiCaL on the same clauses and reads
    the child's answer from a pipe; if that comes first, it interrupts Glucose.
    :meth:`end`, called as soon as Glucose returns (answer, interrupt or error),
    kills the child; after it no interrupt of that call can come.
    """

    def __init__(self, backend: PysatBackend) -> None:
        self.be = backend
        self.cond = threading.Condition()
        self.call: _Call | None = None
        self.thread: threading.Thread | None = None
        self.prctl = prctl() if backend.race_after is not None else None

    def begin(self, assumptions: list[int], limit: float | None) -> _Call:
        call = _Call(assumptions, limit)
        with self.cond:
            self.call = call
            if self.thread is None:
                self.thread = threading.Thread(target=self._run, name="jpsd-watch", daemon=True)
                self.thread.start()
            self.cond.notify()
        return call

    def end(self, call: _Call) -> None:
        with self.cond:
            call.over = True
            pid = call.pid
            if not call.seen:
                call.seen = True  # ended before the watch looked: nothing to undo
                call.done.set()
            self.cond.notify()
        if pid is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            call.done.wait()
            if call.won is not None:
                self.be.race_wins += 1

    def _run(self) -> None:
        while True:
            with self.cond:
                call = self.call
                while call is None or call.seen:
                    if not self.cond.wait(_IDLE) and (self.call is None or self.call.seen):
                        self.thread = None  # idle: the next call starts another
                        return
                    call = self.call
                call.seen = True
            try:
                self._watch(call)
            finally:
                call.done.set()

    def _watch(self, call: _Call) -> None:
        be = self.be
        inf = float("inf")
        race_at = call.t0 + be.race_after if be.race_after is not None else inf
        stop_at = call.t0 + call.limit if call.limit is not None else inf
        with self.cond:
            while not call.over:
                now = time.monotonic()
                if now >= stop_at:
                    call.fired = True
                    be.s.interrupt()
                    return
                if now >= race_at:
                    r, w = os.pipe()
                    call.pid = os.fork()
                    if call.pid == 0:  # the child: answer, write, and leave without cleanup
                        os.close(r)
                        _child(be._clauses, call.assumptions, w, self.prctl)
                    be.races += 1
                    os.close(w)
                    break
                soon = min(race_at, stop_at)
                self.cond.wait(None if soon == inf else soon - now)
            else:
                return
        data = b""
        with os.fdopen(r, "rb", buffering=0) as pipe:
            while True:
                left = stop_at - time.monotonic()
                if left <= 0 or not select.select([pipe], [], [], min(left, 3600))[0]:
                    if left <= 0:
                        with self.cond:
                            if not call.over:
                                call.fired = True
                                be.s.interrupt()
                        stop_at = inf  # the call ends now: read on until the child is gone
                    continue
                chunk = pipe.read(1 << 20)
                if not chunk:
                    break  # EOF: the child exited or was killed
                data += chunk
        os.waitpid(call.pid, 0)
        if data[-1:] == b".":  # whole: the child wrote its last byte
            with self.cond:
                if not call.over and not call.fired:
                    call.won = (data[:1] == b"S", list(array("i", data[1:-1])))
                    be.s.interrupt()


def _split(flat: array) -> list[list[int]]:
    """Clauses from their flat form (each ended by 0)."""
    out, start = [], 0
    lits = flat.tolist()
    for i, x in enumerate(lits):
        if x == 0:
            out.append(lits[start:i])
            start = i + 1
    return out


def _child(clauses: array, assumptions: list[int], out: int, pr) -> None:
    """The racer's process: never returns, never runs the parent's handlers or atexit."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
        if pr is not None:  # die with the parent, whatever kills it
            pr(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        from pysat.solvers import Solver

        with Solver(name=RACE_SOLVER, bootstrap_with=_split(clauses)) as s:
            ok = s.solve(assumptions=assumptions)
            body = array("i", s.get_model() or ()).tobytes() if ok else b""
        data = (b"S" if ok else b"U") + body + b"."  # the last byte: the answer is whole
        while data:
            data = data[os.write(out, data) :]
        code = 0
    finally:
        os._exit(code)
