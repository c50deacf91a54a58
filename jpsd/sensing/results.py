"""What a search reports for one cover: :class:`CoverResult`, its witness plan, fabrication
properties and conflicts, read lazily (SPEC sections 5, 7 and 9).

Invariant: a result never re-decides its cover. The plan is the search's own (or a
function that walks it when first asked), and the explicit sets of a local cover are
expanded only when asked for and only while |Y| <= :data:`~jpsd.sensing.covers.EXPANDED_Y`.
Kept apart from :mod:`jpsd.sensing.covers` so that the cover algebra imports neither the
checker nor the local engine.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from .beliefs import bits
from .covers import (
    EXPANDED_Y,
    LISTED_Y,
    MAX_LISTED_READINGS,
    maximal_members,
    minimal_nonmembers,
    properties,
    sensor_map,
    to_labels,
)

if TYPE_CHECKING:
    from .beliefs import BeliefGraph
    from .checker import Plan
    from .families import ConflictFamily


class CoverResult:
    """One reported cover: its witness plan, fabrication properties and conflicts.

    From the general engine it holds the explicit cover; from the local engine
    (SPEC section 9) a :class:`~jpsd.sensing.families.ConflictFamily`, and the explicit sets
    are expanded only when asked for (``cover``, ``sets``) and only while
    |Y| <= :data:`EXPANDED_Y`.
    """

    def __init__(
        self,
        graph: BeliefGraph,
        *,
        cover: tuple[int, ...] | None = None,
        local: ConflictFamily | None = None,
        plan: Plan | Callable[[], Plan],
        seconds: float,
    ) -> None:
        self.graph = graph
        self.local = local
        self._cover = cover
        self._plan = plan
        self.seconds = seconds
        self._props: dict[str, Any] | None = None

    @property
    def observations(self) -> tuple[str, ...]:
        return self.graph.world.observations

    @property
    def plan(self) -> Plan:
        """The witness plan, built on first use (most runs never print one)."""
        if callable(self._plan):
            self._plan = self._plan()
        return self._plan

    @property
    def cover(self) -> tuple[int, ...]:
        """The explicit cover (every set); refused past |Y| = EXPANDED_Y on the local engine."""
        if self._cover is None:
            assert self.local is not None
            if self.local.n > EXPANDED_Y:
                raise ValueError(
                    f"|Y| = {self.local.n}: the explicit sets are not listed past "
                    f"|Y| = {EXPANDED_Y}; use .conflicts or .local"
                )
            self._cover = self.local.expand()
        return self._cover

    @property
    def sets(self) -> list[list[str]]:
        return to_labels(self.cover, self.observations)

    def __repr__(self) -> str:
        ys = self.observations
        ks = self.conflicts
        words = "; ".join("{" + ",".join(ys[i] for i in bits(k)) + "}" for k in ks[:4])
        more = f"; … {len(ks)} in all" if len(ks) > 4 else ""
        return f"CoverResult(must tell apart: {words or 'nothing'}{more})"

    @property
    def conflicts(self) -> tuple[int, ...]:
        """Minimal sets of observations outside the cover (what it must tell apart)."""
        if self.local is not None:
            return self.local.conflicts
        return minimal_nonmembers(self.cover)

    def maximal(self, limit: int = 1000) -> tuple[int, ...] | None:
        """Maximal sets of the cover, or None when there are more than ``limit``."""
        if self.local is not None:
            return self.local.maximal(limit)
        found = maximal_members(self.cover)
        return found if len(found) <= limit else None

    @property
    def properties(self) -> dict[str, Any]:
        if self._props is None:
            w = self.graph.world
            if self.local is not None:
                self._props = self.local.properties(w.neighbors, w.observations)
            else:
                self._props = properties(self.cover, w)
        return self._props

    def _repr_html_(self) -> str:
        """A notebook shows a cover by what it must tell apart, and its sizes."""
        import html

        from .words import conflict_words, human_count

        ks = self.conflicts
        words = conflict_words(ks, self.observations, most=12) if ks else "no distinction needed"
        p = self.properties
        return (
            f"<p><b>must</b> {html.escape(words)}; every other merge is fine "
            f"({html.escape(human_count(p.get('outputs')))} readings, "
            f"max overlap {p.get('max_overlap')})</p>"
        )

    def to_json(
        self,
        observations: Sequence[str] | None = None,
        plans: bool = True,
        sets: bool | None = None,
        sensor_maps: bool | None = None,
    ) -> dict[str, Any]:
        """The JSON cover of SPEC section 8, with ``conflicts`` and ``maximal``.

        ``sets`` default to |Y| <= :data:`LISTED_Y`, as in every contract before
        the local engine, and to covers held as at most 64 explicit sets (the
        oracle engine's partitions) at any |Y|. ``sensor_maps`` defaults to
        ``sets``; the command line asks for it and for the plan only on
        ``--sensor-maps`` / ``--plans`` (SPEC section 8).
        """
        ys = list(observations or self.observations)
        if sets is None:  # a cover held as a few explicit sets (a partition) is always listed
            few = self.local is None and self._cover is not None
            sets = len(ys) <= LISTED_Y or (few and len(self._cover) <= MAX_LISTED_READINGS)
        d: dict[str, Any] = {}
        if sets:
            d["sets"] = self.sets
        if plans:
            # None: it suffices with probability 1 only by choosing at random (almostsure.py)
            d["plan"] = None if self.plan is None else self.plan.to_json()
        d["conflicts"] = to_labels(self.conflicts, ys)
        mx = self.maximal()
        if mx is not None:
            d["maximal"] = to_labels(mx, ys)
        if sets if sensor_maps is None else sensor_maps:
            d["sensor_map"] = sensor_map(self.cover, ys)
        d["properties"] = self.properties
        return d
