"""What every run shares: how it stopped (:class:`Stop`), its clock (:class:`Deadline`),
the clock split between a task's phases (:class:`Budget`) and the state a front end
reads (:class:`RunState`).

A run is anything that searches and may stop early: the enumeration of upper covers,
the coarsest partitions, ``optimize``, ``distinctions``, ``design``. Each keeps one
:class:`Stop`; ``complete`` and ``stop_reason`` are read from it, never stored beside
it, so the two cannot disagree. The JSON output's ``stopped_by`` is the value of the
:class:`Stop` (SPEC section 8).

Time is read in one way: a :class:`Deadline` is made once from ``--time-limit`` at the
front door and handed down; a part of the work that should take only some of it gets
:meth:`Deadline.share`. The loops at the bottom (belief graphs, the oracle's plan
search, solvers) compare ``time.monotonic()`` with :attr:`Deadline.at`, a plain float,
because they look at the clock every few thousand steps.

>>> d = Deadline.within(None)
>>> d.left() is None, d.passed()
(True, False)
>>> Deadline.within(-1).passed()
True
>>> r = RunState()
>>> r.complete, r.stop_reason
(False, '')
>>> r.stop = Stop.TIME
>>> r.complete, r.stop_reason
(False, 'time limit')
"""

from __future__ import annotations

import time
from enum import StrEnum

from ..errors import TimeLimit


class Stop(StrEnum):
    """How a run ended (the value is what ``stopped_by`` says)."""

    RUNNING = "running"  #: not finished (or never started)
    COMPLETE = "complete"  #: every answer was found and proved
    LIMIT = "limit"  #: --limit answers were found
    TIME = "time limit"
    MEMORY = "memory"  #: --max-memory
    BELIEFS = "belief bound"  #: some sensor's own graph passed --max-beliefs
    INTERRUPTED = "interrupted"  #: Ctrl-C
    REFUSED = "refused"  #: the question was refused before any search (too large)


class RunState:
    """``stop`` and what follows from it; the base of every run a front end reports."""

    stop: Stop = Stop.RUNNING

    @property
    def complete(self) -> bool:
        return self.stop is Stop.COMPLETE

    @property
    def stop_reason(self) -> str:
        """``""`` for a complete (or unfinished) run, else the :class:`Stop`'s words."""
        return "" if self.stop in (Stop.COMPLETE, Stop.RUNNING) else str(self.stop)

    def __repr__(self) -> str:
        state = {Stop.COMPLETE: "complete", Stop.RUNNING: "running"}.get(self.stop)
        return f"{type(self).__name__}({state or 'stopped: ' + self.stop_reason})"


class EmptyRun(RunState):
    """A run that yields nothing: stopped before its search began (Ctrl-C while the
    graph was built, a refusal), or settled without one (``Stop.COMPLETE``: the finest
    sensor already fails, so nothing suffices)."""

    graph = None

    def __init__(self, stop: Stop, engine: str = "none", stats: dict | None = None) -> None:
        self.stop = stop
        self.engine = engine
        self.stats: dict = {"engine": engine, "solver_calls": 0, "seconds": 0, **(stats or {})}

    def __iter__(self):
        return iter(())


class Deadline:
    """The one clock of a run: an instant of ``time.monotonic()``, or never (``at=None``)."""

    __slots__ = ("at",)

    def __init__(self, at: float | None = None) -> None:
        self.at = at

    @classmethod
    def within(cls, seconds: float | None) -> Deadline:
        """``seconds`` from now (None: never)."""
        return cls(None if seconds is None else time.monotonic() + seconds)

    def left(self, at_least: float | None = None) -> float | None:
        """Seconds left (None: no limit); never below ``at_least`` when given."""
        if self.at is None:
            return None
        left = self.at - time.monotonic()
        return left if at_least is None else max(left, at_least)

    def passed(self) -> bool:
        return self.at is not None and time.monotonic() > self.at

    def check(self, phase: str) -> None:
        """Raise :class:`~jpsd.errors.TimeLimit` naming ``phase`` once the deadline passed."""
        if self.at is not None and time.monotonic() > self.at:
            raise TimeLimit(phase)

    def share(self, fraction: float, at_least: float = 0.0) -> Deadline:
        """A deadline ``fraction`` of the way to this one (at least ``at_least`` seconds,
        and never later than this one unless ``at_least`` says so)."""
        if self.at is None:
            return Deadline(None)
        now = time.monotonic()
        return Deadline(now + max(at_least, fraction * (self.at - now)))

    def sooner(self, seconds: float) -> Deadline:
        """Whichever comes first: this deadline, or ``seconds`` from now."""
        soon = time.monotonic() + seconds
        return Deadline(soon if self.at is None else min(self.at, soon))

    def with_grace(self, seconds: float) -> Deadline:
        """This deadline, but at least ``seconds`` from now (a re-check after the search)."""
        soon = time.monotonic() + seconds
        return Deadline(soon if self.at is None else max(self.at, soon))

    def __repr__(self) -> str:
        return f"Deadline(left={self.left()})"


class Budget:
    """``--time-limit`` split between the report's phases: each gets its share of what
    the earlier ones left (covers 5, distinctions 2, cheapest 2, parts 1), so the whole
    page stays within the limit and a fast phase hands its time on."""

    SHARES = {"covers": 5, "distinctions": 2, "cheapest": 2, "parts": 1}

    def __init__(self, time_limit: float | None, parts: bool) -> None:
        self.time_limit = time_limit
        self.deadline = Deadline.within(time_limit)
        self.phases = [p for p in self.SHARES if parts or p != "parts"]
        self.allowed: dict[str, float] = {}
        self.started: dict[str, float] = {}

    def left(self, phase: str) -> float | None:
        """The seconds ``phase`` may use, from now."""
        if self.deadline.at is None:
            return None
        rest = self.phases[self.phases.index(phase) :]
        fraction = self.SHARES[phase] / sum(self.SHARES[p] for p in rest)
        share = self.deadline.share(fraction, at_least=0.01).left(at_least=0.01)
        self.allowed[phase], self.started[phase] = round(share, 2), time.monotonic()
        return share

    def report(self) -> dict[str, dict[str, float]]:
        """Per phase that ran: the seconds it was allowed and the seconds it used."""
        starts = [*self.started.values(), time.monotonic()]
        return {
            p: {"allowed": a, "used": round(starts[i + 1] - starts[i], 2)}
            for i, (p, a) in enumerate(self.allowed.items())
        }

    def words(self) -> str:
        """The rule, not the timings, so that the same run writes the same page."""
        total = sum(self.SHARES[p] for p in self.phases)
        shares = ", ".join(f"{p} {self.SHARES[p]}/{total}" for p in self.phases)
        return (
            f"The time limit is shared by the phases: {shares} of what is left when each "
            "starts (unused time passes on)"
        )
