"""What a search reports for one cover: :class:`CoverResult`, its witness plan, fabrication
properties and conflicts, read lazily (SPEC sections 5, 7 and 9); :class:`LazyResult`, the
same for an upper cover the lazy engine found by its conflicts alone.

Invariant: a result never re-decides its cover. The plan is the search's own (or a
function that walks it when first asked), and the explicit sets of a local cover are
expanded only when asked for and only while |Y| <= :data:`~jpsd.sensing.covers.EXPANDED_Y`.
Kept apart from :mod:`jpsd.sensing.covers` so that the cover algebra imports neither the
checker nor the local engine.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from .beliefs import bits, submasks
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
from .families import maximal_sets

if TYPE_CHECKING:
    from ..world.model import World
    from .beliefs import BeliefGraph, Dynamics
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


#: a reported upper cover lists at most this many largest readings (MMCS lists 10^5 in
#: seconds; no check needs them listed)
REPORTED_READINGS = 1 << 20


def members_count(maximal: Sequence[int], most: int = 16) -> int | None:
    """How many non-empty sets lie inside one of ``maximal`` (inclusion–exclusion over
    them; None past ``most`` of them)."""
    from itertools import combinations

    if len(maximal) > most:
        return None
    total = 0
    for r in range(1, len(maximal) + 1):
        for group in combinations(maximal, r):
            common = group[0]
            for m in group[1:]:
                common &= m
            total += (-1) ** (r + 1) * ((1 << common.bit_count()) - 1)
    return total


class LazyResult(CoverResult):
    """A lazily found upper cover in the shape every reporter reads: its conflicts and
    maximal sets as found; ``cover`` every member where |Y| <= 16 (as on the local
    engine), else the maximal sets only."""

    #: reporters say it by its conflicts, whatever the number of its sets
    down_closed = True

    def __init__(
        self,
        world: World,
        found: ConflictFamily,
        dyn: Dynamics,
        seconds: float,
        unproved: str = "a check passed its belief budget",
    ) -> None:
        from ..sensing.certify import certified_check

        n = len(world.observations)
        # (a cover found by reading its family belief by belief may have more readings
        # over Y than a check would list; they are listed here once, for the report)
        mx = tuple(sorted(maximal_sets(found.conflicts, (1 << n) - 1, cap=REPORTED_READINGS)))
        if n <= LISTED_Y:
            members = {s for m in mx for s in submasks(m)}
            cover = tuple(sorted(members))
        else:
            cover = mx
        self.world = world

        def plan():  # the certificate's beliefs, built only for a plan (most runs print none)
            return certified_check(world, mx, dynamics=dyn)[0].plan

        super().__init__(None, cover=cover, plan=plan, seconds=seconds)  # type: ignore[arg-type]
        self._conflicts = found.conflicts
        self._maximal = mx
        #: said beside the cover when its maximality is not proved
        self.note = "" if found.proved else f"sufficient; maximal unproved ({unproved})"

    @property
    def observations(self) -> tuple[str, ...]:
        return self.world.observations

    @property
    def properties(self) -> dict[str, Any]:
        if self._props is None:
            from ..sensing.covers import properties

            self._props = properties(self.cover, self.world)
            if len(self.observations) > LISTED_Y:  # ``cover`` is the maximal sets there
                self._props["outputs"] = members_count(self._maximal)
        return self._props

    @property
    def conflicts(self) -> tuple[int, ...]:
        return self._conflicts

    def maximal(self, limit: int = 1000) -> tuple[int, ...] | None:
        return self._maximal if len(self._maximal) <= limit else None

    def to_json(self, observations=None, plans=True, sets=None, sensor_maps=None):
        """As :meth:`CoverResult.to_json`; past |Y| = 16 no ``sets`` (``maximal`` has the
        largest readings, ``conflicts`` the whole answer)."""
        if len(self.observations) > LISTED_Y:
            sets = False
            sensor_maps = False
        d = super().to_json(observations, plans=plans, sets=sets, sensor_maps=sensor_maps)
        if self.note:
            d["maximal_proved"] = False
        return d
