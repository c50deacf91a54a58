"""The lattice loop, shaped like MARCO's: seed → oracle → grow | shrink → block.

Three roles, handed in by a *setting*:

map solver
    Owns the variables of the lattice being explored and everything said
    about them: ``next_seed`` (a point outside every blocked region),
    ``block_down`` (nothing at or below a maximal point is asked again) and
    ``block_up`` (nothing at or above a fatal core is).
oracle
    Decides one point: sufficient or not (for partitions, the lazy
    per-sensor check of :mod:`jpsd.sensing.oracle`).
grow / shrink
    A sufficient seed is grown to a maximal point; an insufficient one is
    shrunk to a minimal core. Both may ask the oracle many times; neither
    touches the map solver, except to hand it the cores they meet on the way.

:class:`LatticeLoop` is the one loop: it owns the deadline, the UNKNOWN
status, Ctrl-C, the statistics and the closing of the map solver, so every
setting stops the same way (one :class:`~jpsd.runtime.run.Stop`). It runs
MARCO, or the implicit-hitting-set loop of :mod:`jpsd.search.lattice` for a
setting whose seeds are the cheapest points left.

Settings: :class:`~jpsd.search.coarsest.PartitionSearch` (the coarsest
sufficient partitions, SPEC section 10), :class:`~jpsd.search.coarsest.LocalCoarsest`,
:class:`~jpsd.search.engine.UpperCovers` and the parts of :mod:`jpsd.search.design`.

Examples
--------
>>> from jpsd.search.coarsest import PartitionSearch
>>> from jpsd.world.examples import door
>>> run = LatticeLoop(PartitionSearch(door()))
>>> [found.point for found in run], run.complete
([(1, 2)], True)
"""

from __future__ import annotations

import gc
import signal
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from ..backends import Status
from ..errors import TimeLimit
from ..runtime.interrupts import check_memory
from ..runtime.run import Deadline, RunState, Stop
from ..sensing.oracle import Oracle
from .lattice import cheapest_hitting_set


@dataclass
class Formula:
    """Clauses over named variables, in the shape every backend loads (see :mod:`backends`).

    The plain-data counterpart of :class:`~jpsd.encode.encoding.Encoding` for map
    solvers: ``user_vars`` are the variables a model reports.
    """

    pool: Any
    clauses: list[list[int]] = field(default_factory=list)
    cards: list = field(default_factory=list)
    orders: list = field(default_factory=list)
    user_vars: list[int] = field(default_factory=list)

    def var(self, key: object) -> int:
        return self.pool.id(key)

    def add_clause(self, lits: Sequence[int]) -> None:
        self.clauses.append(list(lits))


@dataclass
class Found:
    """A maximal point the loop reports, with what the setting's growth says of it
    (the oracle's :class:`~jpsd.sensing.oracle.Verdict`, or a re-checked report)."""

    point: tuple[int, ...]
    verdict: Any
    seconds: float


class Sufficient:
    """The verdict on a seed whose map solver already guarantees sufficiency (an encoding
    of every sensor's beliefs); the setting re-checks what it reports after growth."""

    sufficient = True


class LatticeProblem(Protocol):
    """What :class:`LatticeLoop` needs from a search: a map solver, an oracle, growth and
    shrinking. ``deadline`` is set by the loop before it starts."""

    stats: dict[str, Any]
    deadline: Deadline

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        """A point outside every blocked region (UNSAT: none is left)."""
        ...

    def check(self, point: tuple[int, ...]) -> Any:
        """The oracle's verdict: ``.sufficient`` is True, False or None (undecided)."""
        ...

    def grow(self, point: tuple[int, ...], verdict: Any) -> tuple[tuple[int, ...], Any]:
        """A sufficient point made maximal (MARCO only)."""
        ...

    def shrink(self, point: tuple[int, ...], verdict: Any) -> object:
        """A failing point's core: what :meth:`block_up` blocks."""
        ...

    def block_down(self, point: tuple[int, ...]) -> bool:
        """Nothing at or below a maximal point is proposed again (False: the map is empty)."""
        ...

    def block_up(self, core: object) -> bool:
        """Nothing at or above a core is proposed again (False: the map is empty)."""
        ...

    def block_point(self, point: tuple[int, ...]) -> bool:
        """The point alone is not proposed again (its check was undecided)."""
        ...

    def close(self) -> None: ...


class Cheapest(LatticeProblem, Protocol):
    """A setting for :func:`~jpsd.search.lattice.cheapest_hitting_set`: ``next_seed`` is
    the cheapest point outside every core, and ``accept`` records the optimum."""

    def accept(self, point: tuple[int, ...]) -> None: ...


class LatticeLoop(RunState):
    """Run a setting's search: its maximal sufficient points (``algorithm="marco"``) or
    its cheapest sufficient point (``"hitting sets"``), under one clock and one Ctrl-C.

    After iteration: ``stop`` (a :class:`~jpsd.runtime.run.Stop`), and from it
    ``complete`` and ``stop_reason``; ``stats`` (the setting's, plus ``seconds``).
    """

    def __init__(
        self,
        setting: LatticeProblem,
        *,
        algorithm: str = "marco",
        limit: int | None = None,
        time_limit: float | None = None,
        deadline: Deadline | None = None,
        progress=None,
    ) -> None:
        if algorithm not in ("marco", "hitting sets"):
            raise ValueError(f"an exploration runs marco or hitting sets, not {algorithm!r}")
        self.setting = setting
        self.algorithm = algorithm
        self.limit = limit
        self.progress = progress
        self.t0 = time.perf_counter()
        self.deadline = deadline if deadline is not None else Deadline.within(time_limit)
        setting.deadline = self.deadline
        if isinstance(getattr(setting, "oracle", None), Oracle):
            setting.oracle.deadline = self.deadline.at  # type: ignore[attr-defined]
        self.found: list[tuple[int, ...]] = []
        self.stats = setting.stats
        self._used = False

    def __iter__(self) -> Iterator[Found]:
        if self._used:
            raise RuntimeError("a LatticeLoop runs once; build a new one to run again")
        self._used = True
        if self.progress is not None:
            self.progress.phase("searching")
        old = _install_sigint()
        # the oracle makes millions of short-lived lists: at the default thresholds the
        # cyclic collector's passes, not the search, took a quarter of the time
        thresholds = gc.get_threshold()
        gc.set_threshold(100_000, 50, 100)
        try:
            if self.algorithm == "marco":
                yield from self._marco()
            else:
                yield from self._hitting_sets()
        except TimeLimit as err:
            self.stop = Stop(err.reason)
        except KeyboardInterrupt:
            from ..runtime.interrupts import stop_reason

            self.stop = Stop(stop_reason())  # Ctrl-C, or the memory bound on its path
        finally:
            if self.stats.get("undecided") and self.complete:
                # some checks passed --max-beliefs: what was found stands, all is not proved
                self.stop = Stop.BELIEFS
            gc.set_threshold(*thresholds)
            if old is not None:
                signal.signal(signal.SIGINT, old)
            self.stats["seconds"] = round(time.perf_counter() - self.t0, 4)
            self.setting.close()

    def _report(self, point: tuple[int, ...], verdict: Any) -> Found:
        self.found.append(point)
        if self.progress is not None:
            self.progress.found(len(self.found))
        return Found(point, verdict, round(time.perf_counter() - self.t0, 4))

    def _marco(self) -> Iterator[Found]:
        """MARCO: seed → check → grow | shrink → block, until the map is empty."""
        s = self.setting
        while True:
            check_memory("the search")
            if self.limit is not None and len(self.found) >= self.limit:
                self.stop = Stop.LIMIT
                return
            st, seed = s.next_seed(self.deadline.left())
            if st is Status.UNSAT:
                self.stop = Stop.COMPLETE
                return
            if st is not Status.SAT:
                self.stop = Stop.TIME
                return
            verdict = s.check(seed)
            if verdict.sufficient is None:  # undecided (the belief bound): skip it alone
                more = s.block_point(seed)
            elif verdict.sufficient:
                point, verdict = s.grow(seed, verdict)
                found = self._report(point, verdict)
                more = s.block_down(point)
                yield found
            else:
                more = s.block_up(s.shrink(seed, verdict))
            if not more:  # the map is empty
                self.stop = Stop.COMPLETE
                return

    def _hitting_sets(self) -> Iterator[Found]:
        """The cheapest sufficient point (:func:`~jpsd.search.lattice.cheapest_hitting_set`)."""
        s: Any = self.setting

        def learn(point: tuple[int, ...], verdict: Any) -> bool:
            if verdict.sufficient is None:
                return s.block_point(point)
            return s.block_up(s.shrink(point, verdict))

        st, point, verdict = cheapest_hitting_set(
            lambda: s.next_seed(self.deadline.left()),
            s.check,
            learn,
            tick=lambda: check_memory("the search"),
        )
        if st is Status.UNKNOWN:
            self.stop = Stop.TIME
            return
        self.stop = Stop.COMPLETE
        if st is Status.SAT:
            assert point is not None
            s.accept(point)
            yield self._report(point, verdict)


def _install_sigint():
    """Make Ctrl-C raise KeyboardInterrupt if it was disabled; keep a caller's own handler."""
    try:
        if signal.getsignal(signal.SIGINT) in (signal.SIG_DFL, signal.SIG_IGN, None):
            return signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread
        pass
    return None
