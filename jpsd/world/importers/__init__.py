"""Importers: worlds from the formats people already have.

Each importer is one module with a ``read(path, **options) -> dict`` that returns a SPEC
section 1 document, and one line in :data:`REGISTRY`. The CLI's ``jpsd import FORMAT``
reads its choices from there. A reader raises :class:`jpsd.errors.InputError` naming the
file, line and token of the first thing it cannot read.

>>> sorted(REGISTRY)
['drn', 'grid', 'pomdp', 'prism', 'rosmap']
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

#: format name -> (module, one line for ``--help``)
REGISTRY: dict[str, tuple[str, str]] = {
    "pomdp": ("jpsd.world.importers.pomdp", "Cassandra's .POMDP text format (pomdp-solve, SARSOP)"),
    "grid": ("jpsd.world.importers.grid", "ASCII floor plans and MovingAI .map grid maps"),
    "rosmap": ("jpsd.world.importers.rosmap", "ROS occupancy grids (map_server YAML + PGM/PNG)"),
    "prism": ("jpsd.world.importers.prism", "PRISM programs (POMDP, MDP), through Storm"),
    "drn": ("jpsd.world.importers.drn", "Storm's explicit DRN files, through Storm"),
}


def read_source(path: str | Path) -> tuple[str, str]:
    """(the text, the name messages use) of a file to import; ``example:NAME`` works too.
    A file that cannot be read is an :class:`~jpsd.errors.InputError` naming it."""
    from ...errors import InputError
    from ...runtime.resources import resolve

    path = Path(resolve(path))
    try:
        return path.read_text(), str(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(
            str(path), "", f"cannot read the file ({exc.__class__.__name__})"
        ) from None


def importer(name: str) -> ModuleType:
    """The module of one format, imported on first use."""
    return importlib.import_module(REGISTRY[name][0])
