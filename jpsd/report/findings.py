"""What one report page shows, as computed by :mod:`jpsd.tasks.page`: the pages of
:mod:`jpsd.report.html` and :mod:`jpsd.report.sure` only render it.

Invariants
----------
- Nothing in ``jpsd.report`` runs a search or a check: every answer a page shows is a
  field here, filled before the page is drawn.
- ``budget`` is the phases' timings taken when the last phase ended, so drawing the
  page (Graphviz) is not counted against any phase.
- A field left ``None`` is a section the page does not have (no constraints, no
  catalogue, no time left for it), never an answer of "nothing".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(kw_only=True)
class Findings:
    """The answers of one page, by kind: ``"strong"`` (the all-sensors graph's covers),
    ``"oracle"`` (past that graph: lazy covers and partitions), ``"almost-sure"`` (SPEC
    section 11: partitions and parts)."""

    kind: str
    limit: int | None = None
    #: the upper covers (strong, oracle) or coarsest partitions (almost-sure) found
    found: list[Any] = field(default_factory=list)
    complete: bool = True
    stop_reason: str = ""
    #: the all-sensors belief graph (strong pages: the conflict pictures and the count)
    graph: Any = None
    #: how many conflict pictures, and which cover's plan is shown (1-based)
    pictures: int = 0
    plan_of: int = 1
    #: the cover constraints in words' input (``Constraints.as_dict()``), None if plain
    constraints: dict[str, Any] | None = None
    #: :class:`~jpsd.search.distinguish.Distinctions` (or the partition ones)
    distinctions: Any = None
    #: :class:`~jpsd.search.optimizer.OptimizeResult` of the cheapest sensor
    best: Any = None
    #: the cheapest sensor's plan, or the words why there is none
    plan: Any = None
    plan_words: str | None = None
    #: :class:`~jpsd.search.design.Design` for a catalogue of parts
    design: Any = None
    #: the oracle page: why the all-sensors graph was not built, and where growth stood
    why: str = ""
    unfinished_conflicts: Any = None
    unfinished: Any = None
    budget: dict[str, dict[str, float]] = field(default_factory=dict)
    budget_words: str = ""
