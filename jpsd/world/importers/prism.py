"""PRISM programs (POMDPs, MDPs, DTMCs), built by Storm: see :mod:`.storm`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .storm import MAX_STATES, build_prism, to_world


def read(
    path: str | Path,
    *,
    const: Sequence[str] = (),
    max_states: int = MAX_STATES,
    **options: Any,
) -> dict[str, Any]:
    """A SPEC section 1 document from a PRISM program; ``options`` as
    :func:`~jpsd.world.importers.storm.to_world` (``goal_label`` is required)."""
    from ...runtime.resources import resolve

    path = resolve(path)
    model, what, observables = build_prism(path, const, max_states)
    return to_world(model, source=str(path), what=what, observables=observables, **options)
