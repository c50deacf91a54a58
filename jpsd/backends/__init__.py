"""Thin solver adapters behind one interface; solver libraries load lazily.

>>> from jpsd.examples import door
>>> from jpsd.beliefs import BeliefGraph
>>> from jpsd.encoding import Encoding
>>> be = make_backend("sat", Encoding(BeliefGraph(door())))
>>> be.name, be.solve()[0]
('pysat:glucose3', <Status.SAT: 'sat'>)
"""

from __future__ import annotations

from .base import Backend, Status


def make_backend(name: str, encoding, solver: str | None = None) -> Backend:
    """``"sat"`` (python-sat; ``solver`` picks CaDiCaL, Glucose, ...) or ``"cpsat"``."""
    if name == "sat":
        from .pysat_backend import PysatBackend

        return PysatBackend(encoding, solver)
    if name == "cpsat":
        from .cpsat_backend import CpsatBackend

        return CpsatBackend(encoding)
    raise ValueError(f"unknown backend {name!r} (sat or cpsat)")


__all__ = ["Backend", "Status", "make_backend"]
