"""The map solver's half of a lattice search, written once (MARCO's ``mapsolvers.py``).

A search over a lattice of sensors (:class:`~jpsd.search.marco.LatticeLoop`'s *setting*)
keeps a SAT or CP-SAT model whose solutions are the points still to explore. This base
owns that model: the variables (a :class:`~jpsd.search.marco.Formula` with an
``IDPool``, never ids computed by hand), the backend, a seed read from a model, the
blocking clauses (an empty clause means nothing is left), the fatal cores kept once,
the count of checks left undecided, and the closing. A setting subclasses it and says
only what a model's point is (:meth:`MapSolver.point`) and what each block means in its
lattice.

Invariant: the backend holds every clause added through :meth:`MapSolver.add`; once
:meth:`MapSolver.add` has returned False (an empty clause) the map is empty and the
loop ends.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..backends import Status, make_backend
from ..runtime.run import Deadline
from .marco import Formula


class MapSolver:
    """Variables, backend, seeds and blocking for one setting (see the module docstring).

    ``formula`` is built first (the subclass adds its variables and fixed clauses), then
    :meth:`open_map` loads it into the backend; variables made later (a lazy lattice)
    reach the backend through :meth:`add`."""

    def __init__(self) -> None:
        from pysat.formula import IDPool

        self.formula = Formula(IDPool())
        self.deadline = Deadline()
        self.stats: dict[str, Any] = {}
        #: the fatal cores met so far, each once: a trial holding one fails unasked
        self.cores: list[tuple[int, ...]] = []

    def open_map(self, backend: str, formula: Any = None) -> None:
        """Load the formula (or another encoding, ``formula``) into ``backend``."""
        self.map = make_backend(backend, self.formula if formula is None else formula)

    def add(self, clause: Sequence[int]) -> bool:
        """Block with one clause; an empty clause means nothing is left (False)."""
        if not clause:
            return False
        self.map.add_clause(list(clause))
        return True

    def keep_core(self, core: Sequence[int], block: bool = False) -> bool:
        """Keep a fatal core once (True: it is new), and with ``block`` block it too."""
        core = tuple(core)
        if core in self.cores:
            return False
        self.cores.append(core)
        if block:
            self.block_up(core)
        return True

    def block_up(self, core: object) -> bool:
        """Nothing at or above ``core`` is proposed again (False: the map is empty)."""
        raise NotImplementedError

    def point(self, true: set[int]) -> tuple[int, ...]:
        """The lattice point a model stands for (the model's true variables)."""
        raise NotImplementedError

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        """A point outside every blocked region (UNSAT: none is left)."""
        st, true = self.map.solve(time_limit=left)
        return st, (self.point(true) if st is Status.SAT else ())

    def undecided(self, where: str) -> None:
        """Count a check left undecided (past --max-beliefs) at ``where`` in ``stats``:
        unknown, never "fails"."""
        und = self.stats.setdefault("undecided", {})
        und[where] = und.get(where, 0) + 1

    def close(self) -> None:
        self.stats["solver_calls"] = self.map.calls
        self.map.close()
