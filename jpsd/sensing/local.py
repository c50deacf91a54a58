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

Invariants of a :class:`LocalCover`: ``local`` is down-closed inside ``L`` and
holds every local singleton; ``conflicts`` are exactly the minimal sets of
``L`` outside it; a set G ⊆ Y is a member of the expanded cover iff it contains
no conflict.

Examples
--------
>>> from jpsd.world.examples import door
>>> from jpsd.sensing.beliefs import BeliefGraph
>>> g = BeliefGraph(door())
>>> ls = LocalSets(g)
>>> [g.labels_of(m) for m in ls.sets]
[('a',), ('b',), ('a', 'b')]
>>> c = LocalCover.of(ls, [0b01, 0b10])
>>> [g.labels_of(k) for k in c.conflicts], c.expand()
([('a', 'b')], (1, 2))
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from .beliefs import OPEN, BeliefGraph, bits, submasks
from .covers import adjacency_of, normalize, order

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


@dataclass(frozen=True)
class LocalCover:
    """A down-closed sufficient family in local form: its local part and conflicts."""

    n: int  # |Y|
    local: tuple[int, ...]
    conflicts: tuple[int, ...]
    _cache: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def of(cls, ls: LocalSets, local: Iterable[int]) -> LocalCover:
        loc = order(local)
        return cls(ls.n, loc, ls.conflicts_of(loc))

    def contains(self, g: int) -> bool:
        """Is ``g`` a member of the expanded cover (no conflict inside it)?"""
        return bool(g) and not any(k & g == k for k in self.conflicts)

    # -- the expanded cover, through the conflict hypergraph ---------------------
    def members(self) -> Iterator[int]:
        """Every member of the expanded cover, in output order (label positions).

        Output-sensitive: a depth-first walk that only ever extends a member by
        a later observation, checking the conflicts whose last label that is,
        so the work is |members| × |Y|, never 2^|Y|.
        """
        n = self.n
        by_top: list[list[int]] = [[] for _ in range(n)]
        for k in self.conflicts:
            by_top[k.bit_length() - 1].append(k)
        stack: list[tuple[int, int]] = [(0, 0)]  # (member so far, next label to try)
        while stack:
            g, j = stack.pop()
            if j >= n:
                continue
            stack.append((g, j + 1))  # later: the siblings that skip label j
            h = g | 1 << j
            if not any(k & h == k for k in by_top[j]):
                yield h
                stack.append((h, j + 1))

    def sets_json(self, names: Sequence[str]) -> str:
        """The JSON text of every member as a label list, in output order, in one walk.

        The same walk as :meth:`members`, carrying each member's text so far,
        so no member is turned back into labels (what ``--format json`` cost most
        per cover: docs/history.md).
        """
        n = self.n
        quoted = [json.dumps(y) for y in names]
        by_top: list[list[int]] = [[] for _ in range(n)]
        for k in self.conflicts:
            by_top[k.bit_length() - 1].append(k)
        out: list[str] = []
        append = out.append

        def walk(g: int, start: int, text: str) -> None:  # depth <= n: at most |Y| frames
            for j in range(start, n):
                h = g | 1 << j
                for k in by_top[j]:
                    if k & h == k:
                        break
                else:
                    t = text + ", " + quoted[j] if text else quoted[j]
                    append("[" + t + "]")
                    walk(h, j + 1, t)

        walk(0, 0, "")
        return "[" + ", ".join(out) + "]"

    def expand(self, limit: int | None = None) -> tuple[int, ...] | None:
        """Every member, sorted as covers are; None if there are more than ``limit``.

        Remembered: a cover is expanded at most once, however often it is printed.
        """
        got = self._cache.get("members")
        if got is not None:
            return got if limit is None or len(got) <= limit else None
        if self._cache.get("more_than", -1) >= (limit if limit is not None else 1 << 62):
            return None
        out: list[int] = []
        for g in self.members():
            out.append(g)
            if limit is not None and len(out) > limit:
                self._cache["more_than"] = limit
                return None
        self._cache["members"] = tuple(out)
        return self._cache["members"]

    def maximal(self, limit: int = 1000) -> tuple[int, ...] | None:
        """The maximal members (None if more than ``limit``, or too costly to list).

        They are the complements of the minimal transversals of the conflicts, listed
        lazily by MMCS (:func:`~jpsd.sensing.families.maximal_sets`, the one
        minimal-transversal algorithm of the package).
        """
        from ..errors import Undecided
        from .families import maximal_sets

        key = f"maximal{limit}"
        if key not in self._cache:
            try:
                got = maximal_sets(self.conflicts, (1 << self.n) - 1, cap=limit)
                self._cache[key] = normalize(got)
            except Undecided:
                self._cache[key] = None
        return self._cache[key]

    def size_and_width(self) -> tuple[int | None, int | None]:
        """(number of members, size of the largest), exactly; None past a work bound."""
        if "size" not in self._cache:
            try:
                cnt, big = _count_independent((1 << self.n) - 1, frozenset(self.conflicts), {})
                self._cache["size"] = (cnt - 1, big)
            except _Budget:
                self._cache["size"] = (None, None)
        return self._cache["size"]

    def properties(self, neighbors: Iterable[Iterable[str]], observations: Sequence[str]) -> dict:
        """The fabrication properties of the expanded cover, from its conflicts alone.

        A down-closed family of width w has max overlap w − 1; it is a partition
        iff every pair is a conflict, contiguous iff every non-adjacent pair is.
        """
        size, big = self.size_and_width()
        pair_conflicts = {k for k in self.conflicts if k.bit_count() == 2}
        n = self.n
        if big is None:  # the width from pairs alone: 1 iff every pair conflicts
            every_pair = len(pair_conflicts) == n * (n - 1) // 2
            big = 1 if every_pair else None
        props: dict[str, Any] = {
            "outputs": size,
            "partition": big == 1,
            "max_overlap": None if big is None else max(big - 1, 0),
            "width": 1 if big == 1 else None,
        }
        nb = list(neighbors)
        if nb:
            adj = adjacency_of(observations, nb)
            props["contiguous"] = all(
                (1 << i | 1 << j) in pair_conflicts
                for i in range(n)
                for j in range(i + 1, n)
                if not adj[i] >> j & 1
            )
        return props


class _Budget(Exception):
    pass


_COUNT_BUDGET = 200_000


def _count_independent(
    vs: int, edges: frozenset[int], memo: dict, budget: list[int] | None = None
) -> tuple[int, int]:
    """(#independent sets incl. ∅, largest size) of hypergraph ``edges`` on ``vs``."""
    if budget is None:
        budget = [_COUNT_BUDGET]
    budget[0] -= 1
    if budget[0] < 0:
        raise _Budget
    key = (vs, edges)
    if key in memo:
        return memo[key]
    if not edges:
        res = (1 << vs.bit_count(), vs.bit_count())
        memo[key] = res
        return res
    # split into connected components of the hypergraph
    touched = 0
    for e in edges:
        touched |= e
    free = vs & ~touched
    comps: list[tuple[int, list[int]]] = []
    for e in edges:
        hit = [c for c in comps if c[0] & e]
        cm, ce = e, [e]
        for c in hit:
            comps.remove(c)
            cm |= c[0]
            ce += c[1]
        comps.append((cm, ce))
    total, big = 1 << free.bit_count(), free.bit_count()
    if len(comps) > 1:
        for cm, ce in comps:
            c, b = _count_independent(cm, frozenset(ce), memo, budget)
            total *= c
            big += b
        memo[key] = (total, big)
        return total, big
    cm, ce = comps[0]
    # branch on the vertex in the most edges
    deg: dict[int, int] = {}
    for e in ce:
        for i in bits(e):
            deg[i] = deg.get(i, 0) + 1
    v = max(deg, key=lambda i: (deg[i], -i))
    bit = 1 << v
    rest = cm & ~bit
    out_edges = frozenset(e for e in ce if not e & bit)
    c0, b0 = _count_independent(rest, out_edges, memo, budget)
    shrunk = {e & ~bit for e in ce}
    if 0 in shrunk:  # the singleton {v} is a conflict: v is never in a member
        c1, b1 = 0, -1
    else:
        c1, b1 = _count_independent(rest, _minimal(shrunk), memo, budget)
    res = (total * (c0 + c1), big + max(b0, b1 + 1 if c1 else b0))
    memo[key] = res
    return res


def _minimal(sets: Iterable[int]) -> frozenset[int]:
    ss = sorted(set(sets), key=int.bit_count)
    out: list[int] = []
    for s in ss:
        if not any(o & s == o for o in out):
            out.append(s)
    return frozenset(out)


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
