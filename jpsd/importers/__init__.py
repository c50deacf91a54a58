"""Importers: worlds from the formats people already have.

Each importer is one module with a ``read(path, **options) -> dict`` that returns a SPEC
section 1 document, and one line in :data:`REGISTRY`. The CLI's ``jpsd import FORMAT``
reads its choices from there. A reader raises :class:`jpsd.errors.InputError` naming the
file, line and token of the first thing it cannot read.

>>> sorted(REGISTRY)
['grid', 'pomdp']
"""

from __future__ import annotations

import importlib
from types import ModuleType

#: format name -> (module, one line for ``--help``)
REGISTRY: dict[str, tuple[str, str]] = {
    "pomdp": ("jpsd.importers.pomdp", "Cassandra's .POMDP text format (pomdp-solve, SARSOP)"),
    "grid": ("jpsd.importers.grid", "ASCII floor plans and MovingAI .map grid maps"),
}


def importer(name: str) -> ModuleType:
    """The module of one format, imported on first use."""
    return importlib.import_module(REGISTRY[name][0])
