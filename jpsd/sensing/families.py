"""Down-closed families by their conflicts: a sensor whose readings are found where the
check needs them, never listed over all of Y (SPEC section 9; issue 32).

A family is every set of observations that holds no *conflict* (a set of two or more
observations). Its sensor reads, at a belief B, the maximal subsets of Y(B) that hold
no conflict: a reading that is not maximal gives a belief inside a maximal one's,
which wins wherever that one does, so it changes no verdict.

Invariants
----------
- Readings at Y(B) are the complements in Y(B) of the minimal sets meeting every
  conflict inside Y(B) (minimal transversals, by MMCS): each is found once, and no
  set is met that is not maximal. (Splitting the pairs' maximal independent sets on
  the wider conflicts met 600 000 sets on one run, most not maximal; listing every
  reading of 12 seeds with 13 to 87 wide conflicts took it 82 s, and MMCS 0.05 s.)
- A family with at most ``LISTED`` readings over all of Y reads Y(B) off them: the
  largest of their projections (a few ands per belief, where a transversal search per
  belief cost 27-58 µs a belief in growth checks).
- :meth:`ConflictFamily.readings` is lazy: at a belief where every colour is still possible
  (the robot may start anywhere), scattered pair conflicts give 2^k readings, and a
  check that fails there needs one of them. The check reads as few as it needs.
- Nothing here depends on the world: a family is decided by
  :class:`~jpsd.sensing.oracle.Oracle` like an explicit cover.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator, Sequence
from itertools import islice
from typing import Any

from ..errors import Undecided
from .covers import adjacency_of, normalize, order
from .dynamics import bits

#: a family whose sensor would have more readings than this is undecided, not listed
MAX_READINGS = 4096
#: a family with at most this many readings over Y reads Y(B) off them
LISTED = 64
#: a shared memo of readings is cleared past this many entries
_MEMO = 200_000


def _pair_masks(conflicts: Sequence[int], n: int) -> list[int]:
    """For each observation, the observations it forms a pair conflict with."""
    conf = [0] * n
    for k in conflicts:
        if k.bit_count() == 2:
            a = (k & -k).bit_length() - 1
            b = k.bit_length() - 1
            conf[a] |= 1 << b
            conf[b] |= 1 << a
    return conf


def _transversals(edges: Sequence[int], tick=None) -> Iterator[int]:
    """The minimal sets meeting every one of ``edges`` (bitmasks), each once: MMCS
    (Murakami and Uno, 2014). Depth first; a vertex joins only while every vertex taken
    still has a *critical* edge (one that no other taken vertex meets), so each set
    found is minimal without a test; a branch ends early where an edge left uncovered
    has no candidate left."""
    where: dict[int, int] = {}  # vertex -> the edges holding it (a bitmask of indices)
    for i, k in enumerate(edges):
        for v in bits(k):
            where[v] = where.get(v, 0) | 1 << i
    crit: dict[int, int] = {}
    steps = [0]

    def grow(took: int, cand: int, uncov: int) -> Iterator[int]:
        if not uncov:
            yield took
            return
        steps[0] += 1
        if tick is not None and not steps[0] & 0xFFF:
            tick()
        # the uncovered edge with fewest candidates: the fewest branches
        best, most = 0, 1 << 30
        rest = uncov
        while rest:
            low = rest & -rest
            rest ^= low
            c = (edges[low.bit_length() - 1] & cand).bit_count()
            if c < most:
                best, most = edges[low.bit_length() - 1], c
                if not c:
                    return  # nothing left can meet it
        branch = best & cand
        cand &= ~branch
        for v in bits(branch):
            ev = where[v]
            if all(crit[w] & ~ev for w in bits(took)):
                saved = [(w, crit[w]) for w in bits(took)]
                for w, c in saved:
                    crit[w] = c & ~ev
                crit[v] = uncov & ev
                yield from grow(took | 1 << v, cand, uncov & ~ev)
                del crit[v]
                for w, c in saved:
                    crit[w] = c
            cand |= 1 << v

    every = 0
    for k in edges:
        every |= k
    yield from grow(0, every, (1 << len(edges)) - 1)


def projections(sets: Sequence[int], ym: int) -> list[int]:
    """The readings of an explicit cover at a belief seeing ``ym``: each set's distinct
    non-empty projection onto it (SPEC section 4: one transition per G ∩ Y(B) ≠ ∅).

    >>> projections([0b011, 0b110, 0b100], 0b101)
    [1, 4]
    """
    return list(dict.fromkeys(s for g in sets if (s := g & ym)))


def iter_maximal(conflicts: Sequence[int], within: int, tick=None) -> Iterator[int]:
    """The maximal subsets of ``within`` that hold no conflict, lazily, each once: the
    complements of the minimal sets meeting every conflict inside ``within``."""
    inside = [k for k in conflicts if not k & ~within]
    for t in _transversals(inside, tick):
        yield within & ~t


def maximal_sets(
    conflicts: Sequence[int], full: int, cap: int = MAX_READINGS, tick=None
) -> list[int]:
    """The maximal subsets of ``full`` that hold no conflict (each a Y-bitmask), listed;
    :class:`Undecided` past ``cap`` of them.

    >>> sorted(maximal_sets([0b011], 0b111))  # a conflict {0, 1}: {0, 2} and {1, 2}
    [5, 6]
    >>> sorted(maximal_sets([0b011, 0b101, 0b110], 0b111)) == [1, 2, 4]  # the finest
    True
    """
    out = list(islice(iter_maximal(conflicts, full, tick), cap + 1))
    if len(out) > cap:
        raise Undecided(f"a sensor of more than {cap} readings")
    return out


class ConflictFamily:
    """The sensor of a down-closed family, read belief by belief (module docstring).

    ``sets`` for :class:`~jpsd.sensing.oracle.Oracle` and
    :func:`~jpsd.sensing.adversary.adversary_search` wherever an explicit cover goes.
    """

    def __init__(
        self,
        conflicts: Sequence[int],
        full: int,
        tick: Callable[[], None] | None = None,
        memo: dict | None = None,
        *,
        local: tuple[int, ...] | None = None,
        proved: bool = True,
    ) -> None:
        self.conflicts = tuple(conflicts)
        self.full = full
        self.n = full.bit_length()  # |Y|: ``full`` holds every observation
        self.tick = tick
        #: the local part over L (SPEC section 9), where the family came from local sets
        self.local = local
        #: False: some growth check was left undecided, so a coarser family may suffice
        self.proved = proved
        self._cache: dict[str, Any] = {}  # the expanded members, counts, maximal sets
        self._done: dict[int, list[int]] = {}  # Y(B) -> every reading there
        self._listed: list[int] | None = None  # every reading over Y, if there are few
        #: shared by the families of one search: (Y(B), the conflicts inside) -> readings.
        #: Families a growth tries differ in a few conflicts; most beliefs see none of them
        self.memo = memo

    def __repr__(self) -> str:
        return f"ConflictFamily({len(self.conflicts)} conflicts)"

    @classmethod
    def of(cls, ls, local: Iterable[int]) -> ConflictFamily:
        """The family whose local part over ``ls`` (a :class:`~jpsd.sensing.local.LocalSets`)
        is the down-closed ``local``: its conflicts are the minimal sets of L outside it."""
        loc = order(local)
        return cls(ls.conflicts_of(loc), (1 << ls.n) - 1, local=loc)

    def readings(self, ym: int, first: int) -> tuple[list[int], Iterator[int] | None]:
        """The readings at Y(B) = ``ym``: up to ``first`` of them, and the rest lazily
        (None: there are no more)."""
        done = self._done.get(ym)
        if done is not None:
            return done, None
        if self._listed is None:
            listing = iter_maximal(self.conflicts, self.full, self.tick)
            self._listed = list(islice(listing, LISTED + 1))
        if len(self._listed) <= LISTED:
            # few readings over Y: those at Y(B) are the largest of their projections (a
            # few ands, where transversals inside Y(B) cost a search per belief)
            keep: list[int] = []
            for p in sorted({g & ym for g in self._listed} - {0}, key=int.bit_count, reverse=True):
                if not any(not p & ~q for q in keep):
                    keep.append(p)
            self._done[ym] = keep
            return keep, None
        inside = tuple(k for k in self.conflicts if not k & ~ym)
        key = (ym, inside)
        if self.memo is not None:
            done = self.memo.get(key)
            if done is not None:
                self._done[ym] = done
                return done, None
        it = iter_maximal(inside, ym, self.tick)
        head = list(islice(it, first))
        if len(head) < first:
            self._done[ym] = head
            if self.memo is not None:
                if len(self.memo) > _MEMO:
                    self.memo.clear()
                self.memo[key] = head
            return head, None
        return head, it

    def every(self, ym: int, cap: int = 1 << 16) -> list[int]:
        """Every reading at Y(B) = ``ym``; :class:`Undecided` past ``cap``."""
        head, rest = self.readings(ym, cap + 1)
        if rest is not None:
            raise Undecided(f"a belief with more than {cap} readings")
        return head

    def blocks(self) -> list[int] | None:
        """The blocks, if the family is a partition's (every conflict a pair, and "not in
        conflict" an equivalence); else None."""
        if any(k.bit_count() != 2 for k in self.conflicts):
            return None
        conf = _pair_masks(self.conflicts, self.full.bit_length())
        out = set()
        for y in bits(self.full):
            b = self.full & ~conf[y]
            if any(self.full & ~conf[z] != b for z in bits(b)):
                return None
            out.add(b)
        return sorted(out)

    def cached(self, ym: int) -> list[int] | None:
        """The readings at ``ym`` if they were all listed already."""
        return self._done.get(ym)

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
        per cover: docs/history.md). Where the members are expanded already (the local
        engine's re-check does), each is written from a text kept per set instead: the
        covers of one run share most of their sets.
        """
        got = self._cache.get("members")
        if got is not None:
            texts = _texts(tuple(names))
            out_texts = []
            for g in got:
                t = texts.get(g)
                if t is None:
                    t = texts[g] = "[" + ", ".join(json.dumps(names[i]) for i in bits(g)) + "]"
                out_texts.append(t)
            return "[" + ", ".join(out_texts) + "]"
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
        lazily by MMCS (:func:`maximal_sets`, the one
        minimal-transversal algorithm of the package).
        """

        key = f"maximal{limit}"
        if key not in self._cache:
            try:
                got = maximal_sets(self.conflicts, self.full, cap=limit)
                self._cache[key] = normalize(got)
            except Undecided:
                self._cache[key] = None
        return self._cache[key]

    def size_and_width(self) -> tuple[int | None, int | None]:
        """(number of members, size of the largest), exactly; None past a work bound."""
        got = self._cache.get("members")
        if "size" not in self._cache and got is not None:  # expanded already: read off
            self._cache["size"] = (len(got), max((g.bit_count() for g in got), default=0))
        if "size" not in self._cache:
            try:
                cnt, big = _count_independent(self.full, frozenset(self.conflicts), {})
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


class Readings:
    """A sensor's readings at a belief seeing ``ym``, as an exploration of its beliefs asks
    them: a partition's blocks met by Y(B) (through a table per observation), a
    :class:`ConflictFamily`'s (found lazily), else each set's distinct non-empty projection (SPEC
    section 4: one transition per G ∩ Y(B) ≠ ∅), in the cover's order.

    :meth:`grouped` and :meth:`ordered` read an explicit cover through one index, per
    observation the positions of the sets that hold it (a belief's readings come from the
    sets its Y(B) meets, not from a pass over every set: a sensor of 10^4 readings made
    that the whole cost). Every exploration of a cover's beliefs reads them here: the plan
    search, the belief graphs and the probability-one search, the certificate's plan."""

    __slots__ = ("sets", "family", "partition", "_blockof", "_at")

    def __init__(self, sets: Sequence[int] | ConflictFamily, n: int) -> None:
        self.sets = sets
        self.family = sets if isinstance(sets, ConflictFamily) else None
        #: every observation in one set: the sensor is a partition
        self.partition = self.family is None and sum(m.bit_count() for m in sets) == n  # type: ignore[union-attr]
        self._blockof = [0] * n
        if self.partition:
            for m in sets:  # type: ignore[union-attr]
                for y in bits(m):
                    self._blockof[y] = m
        self._at: list[list[int]] | None = None

    def at(self, ym: int) -> list[int]:
        if self.partition:
            blockof, out, rest = self._blockof, [], ym
            while rest:
                sub = blockof[(rest & -rest).bit_length() - 1] & ym
                rest &= ~sub
                out.append(sub)
            return out
        if self.family is not None:
            return self.family.every(ym)
        return projections(self.sets, ym)  # type: ignore[arg-type]

    def index(self) -> list[list[int]]:
        """Per observation, the positions (in the cover's order) of the sets holding it."""
        if self._at is None:
            at: list[list[int]] = [[] for _ in self._blockof]
            for i, g in enumerate(self.sets):  # type: ignore[arg-type]
                for y in bits(g):
                    at[y].append(i)
            self._at = at
        return self._at

    def grouped(self, ym: int, start: int = 0) -> dict[int, list[int]]:
        """Each distinct non-empty projection on ``ym``, with the positions of the sets
        giving it (counted from ``start``), in the cover's order (an explicit cover only)."""
        at, sets = self.index(), self.sets
        out: dict[int, list[int]] = {}
        for i in sorted({i for y in bits(ym) for i in at[y]}):
            out.setdefault(sets[i] & ym, []).append(i + start)  # type: ignore[index]
        return out

    def ordered(self, ym: int) -> list[int]:
        """The distinct non-empty projections on ``ym``, in the cover's order."""
        at, sets = self.index(), self.sets
        met = sorted({i for y in bits(ym) for i in at[y]})
        return list(dict.fromkeys(sets[i] & ym for i in met))  # type: ignore[index]


#: the JSON text of each set written so far, for one list of observation names
_TEXTS: dict[tuple[str, ...], dict[int, str]] = {}


def _texts(names: tuple[str, ...]) -> dict[int, str]:
    got = _TEXTS.get(names)
    if got is None:
        _TEXTS.clear()  # one run's names at a time
        got = _TEXTS[names] = {}
    return got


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


def join(conflicts: Sequence[int], k: int, full: int) -> tuple[int, ...]:
    """The conflicts of the family with ``k`` added: k leaves, and each k ∪ {y} that holds
    no other conflict comes in (the minimal sets now out)."""
    rest = [c for c in conflicts if c != k]
    new = []
    for y in bits(full & ~k):
        s = k | 1 << y
        if not any(not c & ~s for c in rest):
            new.append(s)
    return tuple(sorted(rest + new))


def partition_below(conflicts: Sequence[int], full: int) -> tuple[int, ...]:
    """The conflicts of a partition whose blocks hold no conflict of ``conflicts`` (so its
    family lies below theirs), with few blocks: observations most in conflict first, each
    into the first block it completes no conflict in (greedy colouring).

    >>> partition_below([0b011, 0b110], 0b111)  # 0-1 and 1-2 apart: blocks {1}, {0, 2}
    (3, 6)
    """
    ys = list(bits(full))
    degree = {y: sum(1 for k in conflicts if k >> y & 1) for y in ys}
    blocks: list[int] = []
    for y in sorted(ys, key=lambda y: (-degree[y], y)):
        for i, b in enumerate(blocks):
            grown = b | 1 << y
            if not any(k >> y & 1 and not k & ~grown for k in conflicts):
                blocks[i] = grown
                break
        else:
            blocks.append(1 << y)
    # a partition's conflicts: the pairs across its blocks
    block_of = {y: i for i, b in enumerate(blocks) for y in bits(b)}
    return tuple(
        sorted(1 << a | 1 << b for a in ys for b in ys if a < b and block_of[a] != block_of[b])
    )
