"""Thin solver adapters behind one interface, found through one registry.

Names follow CPMpy's SolverLookup: ``"sat"`` (python-sat, Glucose 3),
``"sat:NAME"`` (any python-sat solver, e.g. ``"sat:cadical153"``) and
``"cpsat"`` (OR-Tools). The CLI reads its ``--backend`` choices from
:func:`names`; an option a backend cannot honour is refused, not ignored.
Solver libraries load lazily, inside the adapter.

>>> from jpsd.examples import door
>>> from jpsd.beliefs import BeliefGraph
>>> from jpsd.encoding import Encoding
>>> be = make_backend("sat", Encoding(BeliefGraph(door())))
>>> be.name, be.solve()[0]
('pysat:glucose3', <Status.SAT: 'sat'>)
>>> make_backend("cpsat", Encoding(BeliefGraph(door())), "glucose3")
Traceback (most recent call last):
...
ValueError: --backend cpsat takes no --solver (it has one solver); got 'glucose3'
"""

from __future__ import annotations

from .base import Backend, Status

#: python-sat solver names (pysat.solvers.SolverNames), listed without importing pysat
PYSAT_SOLVERS = (
    "cadical103", "cadical153", "cadical195", "gluecard3", "gluecard4", "glucose3",
    "glucose4", "glucose42", "lingeling", "maplechrono", "maplecm", "maplesat",
    "mergesat3", "minicard", "minisat22", "minisatgh",
)  # fmt: skip


def names() -> list[str]:
    """Every backend name the CLI accepts."""
    return ["sat", *[f"sat:{s}" for s in PYSAT_SOLVERS], "cpsat"]


def lookup(name: str, solver: str | None = None) -> tuple[str, str | None]:
    """(family, solver) for a backend name; ValueError naming the valid choices."""
    family, _, inner = name.partition(":")
    if family not in ("sat", "cpsat"):
        raise ValueError(f"unknown backend {name!r}; choose one of sat, sat:SOLVER, cpsat")
    if inner and solver and inner != solver:
        raise ValueError(f"--backend {name} and --solver {solver} disagree")
    solver = inner or solver
    if family == "cpsat" and solver:
        raise ValueError(f"--backend cpsat takes no --solver (it has one solver); got {solver!r}")
    if family == "sat" and solver and solver not in PYSAT_SOLVERS:
        raise ValueError(
            f"unknown pysat solver {solver!r}; choose one of {', '.join(PYSAT_SOLVERS)}"
        )
    return family, solver


def make_backend(name: str, encoding, solver: str | None = None) -> Backend:
    """A backend for ``encoding`` by registry name (see :func:`names`)."""
    from ..interrupts import deferred

    family, solver = lookup(name, solver)
    try:
        # Ctrl-C while a compiled solver library loads would surface as ImportError
        with deferred():
            if family == "sat":
                from .pysat_backend import PysatBackend

                return PysatBackend(encoding, solver)
            from .cpsat_backend import CpsatBackend

            return CpsatBackend(encoding)
    except ImportError as err:
        pkg = "python-sat" if family == "sat" else "ortools"
        raise ValueError(f"the {family} backend needs {pkg} (pip install {pkg}): {err}") from None


__all__ = ["Backend", "Status", "lookup", "make_backend", "names"]
