"""Local sets and conflicts (SPEC section 9): upper covers without 2^|Y|.

Without stipulations every upper cover U is down-closed, and a plan sees U
only through its members inside the Y(B) of open observation beliefs B. So U
is fixed by its *local part* ``F = U ∩ L``, where ``L`` is every non-empty
subset of some open Y(B):

    U = { G ⊆ Y : G ∩ Y(B) ∈ F ∪ {∅} for every open observation belief B }

and its *conflicts* (minimal non-members) are the minimal sets of ``L \\ F``.
Everything here works over ``L`` (tens to thousands of sets) and over the
conflict hypergraph; nothing loops over the subsets of Y. A family of
observation sets is a tuple of Y-bitmasks, as everywhere in jpsd.

A down-closed family found here is a :class:`~jpsd.sensing.families.ConflictFamily`
made by :meth:`~jpsd.sensing.families.ConflictFamily.of`: its ``local`` part is
down-closed inside ``L`` and holds every local singleton; its ``conflicts`` are exactly
the minimal sets of ``L`` outside it; a set G ⊆ Y is a member of the expanded cover iff
it contains no conflict.

Examples
--------
>>> from jpsd.world.examples import door
>>> from jpsd.sensing.beliefs import BeliefGraph
>>> g = BeliefGraph(door())
>>> ls = LocalSets(g)
>>> [g.labels_of(m) for m in ls.sets]
[('a',), ('b',), ('a', 'b')]
>>> from jpsd.sensing.families import ConflictFamily
>>> c = ConflictFamily.of(ls, [0b01, 0b10])
>>> [g.labels_of(k) for k in c.conflicts], c.expand()
([('a', 'b')], (1, 2))
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .beliefs import OPEN, BeliefGraph, bits, submasks
from .covers import order

#: refuse to build L past this many sets (one belief seeing 20+ observations)
MAX_LOCAL_SETS = 1 << 18


class LocalTooLarge(Exception):
    """L would exceed :data:`MAX_LOCAL_SETS`; the general encoding is no better."""


class LocalSets:
    """``L`` for one belief graph: every non-empty subset of an open Y(B)."""

    def __init__(self, graph: BeliefGraph, max_sets: int = MAX_LOCAL_SETS) -> None:
        self.graph = graph
        self.n = len(graph.world.observations)
        self.masks = sorted(
            {b.ymask for b in graph.beliefs if b.is_obs and b.status == OPEN},
            key=lambda m: (-m.bit_count(), m),
        )
        # only maximal masks need enumerating: every other mask's subsets are theirs too
        maximal: list[int] = []
        for m in self.masks:
            if not any(m & o == m for o in maximal):
                maximal.append(m)
        if sum(1 << m.bit_count() for m in maximal) > 4 * max_sets:
            raise LocalTooLarge(self._too_large(maximal))
        found: set[int] = set()
        for m in maximal:
            found.update(submasks(m))
            if len(found) > max_sets:
                raise LocalTooLarge(self._too_large(maximal))
        self.sets: tuple[int, ...] = order(found)
        self.members = frozenset(found)
        #: observations some open belief can see; the rest never matter to a plan
        self.seen = 0
        for m in maximal:
            self.seen |= m
        self.singletons = tuple(1 << i for i in bits(self.seen))

    def _too_large(self, maximal: list[int]) -> str:
        big = max(m.bit_count() for m in maximal)
        return (
            f"an open belief can see {big} observations at once, so the local sets "
            f"would pass {MAX_LOCAL_SETS}"
        )

    def __len__(self) -> int:
        return len(self.sets)

    def conflicts_of(self, local: Iterable[int]) -> tuple[int, ...]:
        """Minimal sets of L outside the down-closed ``local``."""
        inside = set(local)
        out = []
        for s in self.sets:
            if s in inside:
                continue
            if all((s ^ (1 << i)) in inside for i in bits(s) if s ^ (1 << i)):
                out.append(s)
        return order(out)

    def down_closure(self, sets: Iterable[int]) -> tuple[int, ...]:
        """The local part of the down-closure of ``sets`` (singletons of L included)."""
        out: set[int] = set(self.singletons)
        for g in sets:
            for m in self.masks:
                p = g & m
                if p and p not in out:
                    out.update(submasks(p))
        return order(out)


def is_local_upper(graph: BeliefGraph, ls: LocalSets, local: Sequence[int]) -> bool:
    """Solver-free: ``local`` is down-closed, sufficient, and no conflict can join it.

    Adding any other set of L breaks down-closure, and a minimal set of any
    larger sufficient family is a conflict, so testing conflicts is exact.
    """
    from .checker import suffices

    fam = set(local)
    if not fam <= ls.members or not set(ls.singletons) <= fam:
        return False
    for s in fam:
        if any(s ^ (1 << i) and (s ^ (1 << i)) not in fam for i in bits(s)):
            return False
    if not suffices(graph, tuple(fam)):
        return False
    return not any(suffices(graph, (*fam, k)) for k in ls.conflicts_of(fam))
