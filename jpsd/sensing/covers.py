"""Covers of the observation set Y (SPEC sections 3, 5 and 7).

A cover is handled as a sorted tuple of Y-bitmasks (bit ``i`` = ``Y[i]``);
:func:`to_labels` and :func:`from_labels` convert at the boundary. This module
also holds the fabrication properties (each a checker, beside the encodings
that build them) and the exact covering counts of SPEC section 5.

Examples
--------
>>> Y = ("a", "b", "c")
>>> c = from_labels([["a", "b"], ["c"]], Y)
>>> to_labels(c, Y)
[['a', 'b'], ['c']]
>>> is_partition(c), max_overlap(c), width(c)
(True, 0, None)
>>> count_covering_subfamilies([0b001, 0b010, 0b011], 0b011)
5
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import lru_cache
from math import comb
from typing import TYPE_CHECKING, Any

from ..errors import InputError, quote
from .dynamics import bits

if TYPE_CHECKING:
    from ..world.model import World

Cover = tuple[int, ...]

#: JSON and text list a cover's explicit sets up to this |Y| by default (the
#: contract of SPEC section 8, from before the local engine; ``--sets`` lists
#: them at any size). The same number as the general encoding's bound
#: (:data:`jpsd.encode.encoding.MAX_EXPLICIT_Y`), for a different reason: output size.
LISTED_Y = 16
#: a local cover is expanded to explicit sets (for a plan's reading numbers, for
#: pictures) only up to this |Y|; from LISTED_Y + 1 to here that is done on request
EXPANDED_Y = 20
#: above this many sets, a plan's JSON branches omit their reading lists
MAX_LISTED_READINGS = 64


@lru_cache(maxsize=1 << 17)
def finest_cover(n: int) -> Cover:
    """The finest sensor of ``n`` observations: each its own reading (the one every
    search checks first: if it fails, nothing suffices)."""
    return tuple(1 << i for i in range(n))


@lru_cache(maxsize=1 << 16)  # (every sort of every cover asks it, of the same few sets)
def _order_key(mask: int) -> tuple[int, ...]:
    """Sort sets by their label positions in Y (lexicographic on index lists)."""
    out, i = [], 0
    while mask:
        if mask & 1:
            out.append(i)
        mask >>= 1
        i += 1
    return tuple(out)


def order(masks: Iterable[int]) -> tuple[int, ...]:
    """Small sets first, then by label positions (the grower's and the output's order)."""
    return tuple(sorted(set(masks), key=lambda m: (m.bit_count(), _order_key(m))))


def normalize(sets: Iterable[int]) -> Cover:
    """Merge duplicates and sort by the order of Y."""
    return tuple(sorted(set(sets), key=_order_key))


def to_labels(cover: Iterable[int], observations: Sequence[str]) -> list[list[str]]:
    return [[observations[i] for i in _order_key(m)] for m in normalize(cover)]


def from_labels(sets: Iterable[Iterable[str]], observations: Sequence[str]) -> Cover:
    idx = {y: i for i, y in enumerate(observations)}
    return normalize(sum(1 << idx[y] for y in s) for s in sets)


def union(sets: Iterable[int]) -> int:
    u = 0
    for m in sets:
        u |= m
    return u


def covers_all(cover: Iterable[int], full: int) -> bool:
    return union(cover) == full


def parse_cover(doc: Any, observations: Sequence[str], source: str = "") -> Cover:
    """Read ``[["a"], ["b"]]`` (a cover) or ``{"a": [1], "b": [2]}`` (a sensor map).

    A sensor map y -> readings becomes the cover of reading preimages. Unknown
    labels, empty sets and a family that misses part of Y are InputErrors.
    """
    ys = list(observations)
    yset = set(ys)
    sets: list[set[str]] = []
    if isinstance(doc, list):
        for i, s in enumerate(doc):
            if not isinstance(s, list) or not s:
                raise InputError(
                    source, f"[{i}]", f"must be a non-empty list of labels, got {quote(s)}"
                )
            for y in s:
                if y not in yset:
                    raise InputError(source, f"[{i}]", f"unknown observation {quote(y)} (Y = {ys})")
            sets.append(set(s))
    elif isinstance(doc, dict):
        pre: dict[str, set[str]] = {}
        for y, readings in doc.items():
            if y not in yset:
                raise InputError(source, str(y), f"unknown observation {quote(y)} (Y = {ys})")
            if not isinstance(readings, list) or not readings:
                raise InputError(
                    source, y, f"must be a non-empty list of readings, got {quote(readings)}"
                )
            for r in readings:
                if not isinstance(r, str | int | float | bool) or r is None:
                    raise InputError(
                        source, y, f"a reading must be a number or string, got {quote(r)}"
                    )
                pre.setdefault(json_key(r), set()).add(y)
        sets = list(pre.values())
    else:
        raise InputError(
            source, "", "a cover must be a list of label lists or an object y -> readings"
        )
    cover = from_labels(sets, ys)
    missing = [y for y in ys if not any(y in s for s in sets)]
    if missing:
        raise InputError(
            source, "", f"does not cover Y: observation {quote(missing[0])} is in no set"
        )
    return cover


def json_key(r: Any) -> str:
    return f"{type(r).__name__}:{r}"


def sensor_map(cover: Cover, observations: Sequence[str]) -> dict[str, list[int]]:
    """The cover as a sensor map y -> readings (reading i is the i-th set, from 1)."""
    out: dict[str, list[int]] = {y: [] for y in observations}
    for i, m in enumerate(normalize(cover), start=1):
        k = 0
        while m:  # one step per member, not per (set, observation) pair
            if m & 1:
                out[observations[k]].append(i)
            m >>= 1
            k += 1
    return out


def down_closed_generators(cover: Iterable[int]) -> list[int] | None:
    """The maximal sets, if ``cover`` holds every non-empty subset of its members.

    Upper covers of worlds without stipulations are down-closed (a smaller set
    is never harder to serve), so their maximal sets describe them.

    >>> down_closed_generators([0b01, 0b10, 0b11])
    [3]
    >>> down_closed_generators([0b01, 0b11]) is None
    True
    """
    fam = set(cover)
    for m in fam:
        low = m
        while low:
            bit = low & -low
            low ^= bit
            if m ^ bit and (m ^ bit) not in fam:
                return None
    return sorted((m for m in fam if not any(m != o and m & o == m for o in fam)), key=_order_key)


def set_partitions(n: int) -> Iterable[Cover]:
    """Every partition of ``n`` observations (Bell(n) of them), as sorted covers.

    >>> sum(1 for _ in set_partitions(4))
    15
    """

    def rec(i: int, blocks: list[int]):
        if i == n:
            yield normalize(blocks)
            return
        for j in range(len(blocks)):
            blocks[j] |= 1 << i
            yield from rec(i + 1, blocks)
            blocks[j] ^= 1 << i
        blocks.append(1 << i)
        yield from rec(i + 1, blocks)
        blocks.pop()

    yield from rec(0, [])


# -- fabrication properties (SPEC section 7) ------------------------------------


def is_partition(cover: Sequence[int]) -> bool:
    return max_overlap(cover) == 0


def max_overlap(cover: Sequence[int]) -> int:
    """Largest |G_i ∩ G_j| over distinct members (0 for a single set)."""
    # largest sets first: once the best overlap reaches |b|, smaller b cannot beat it
    sized = sorted(((m.bit_count(), m) for m in cover), reverse=True)
    best = 0
    for i, (na, a) in enumerate(sized):
        if na <= best:
            break
        for nb, b in sized[i + 1 :]:
            if nb <= best:
                break
            o = (a & b).bit_count()
            if o > best:
                best = o
    return best


def width(cover: Sequence[int]) -> int | None:
    """The common size of every set, or None if sizes differ."""
    sizes = {m.bit_count() for m in cover}
    return sizes.pop() if len(sizes) == 1 else None


def is_connected(mask: int, adjacency: Sequence[int]) -> bool:
    """Does ``mask`` induce a connected subgraph (``adjacency[i]`` = neighbors of i)?"""
    if not mask:
        return False
    start = mask & -mask
    reached = start
    frontier = start
    while frontier:
        low = frontier & -frontier
        frontier ^= low
        new = adjacency[low.bit_length() - 1] & mask & ~reached
        reached |= new
        frontier |= new
    return reached == mask


def is_contiguous(cover: Sequence[int], adjacency: Sequence[int]) -> bool:
    return all(is_connected(m, adjacency) for m in cover)


def adjacency_of(observations: Sequence[str], neighbors: Iterable[Iterable[str]]) -> list[int]:
    idx = {y: i for i, y in enumerate(observations)}
    adj = [0] * len(observations)
    for pair in neighbors:
        ps = list(pair)
        a, b = idx[ps[0]], idx[ps[-1]]
        adj[a] |= 1 << b
        adj[b] |= 1 << a
    return adj


# -- counting (SPEC section 5) --------------------------------------------------


def count_covering_subfamilies(family: Sequence[int], full: int, k: int | None = None) -> int:
    """Sub-families of ``family`` whose union contains ``full`` (exactly ``k`` sets if given).

    Σ_{S ⊆ Y} (−1)^{|S|} · 2^{a(S)}, or C(a(S), k) for a fixed size, where
    a(S) = #{G ∈ family : G ∩ S = ∅}. a is a subset-sum (zeta) transform, so the
    cost is O(|Y| · 2^|Y|) whatever the size of the family.
    """
    n = full.bit_length()
    if union(family) & full != full:
        return 0
    # f[m]: members whose trace on `full` is m; zeta: a_sub[t] = #members with trace ⊆ t
    size = 1 << n
    z = [0] * size
    for g in family:
        z[g & full] += 1
    for i in range(n):
        bit = 1 << i
        for m in range(size):
            if m & bit:
                z[m] += z[m ^ bit]
    total = 0
    s = full
    while True:  # every S ⊆ full, including ∅
        avoid = z[full & ~s]
        term = (1 << avoid) if k is None else comb(avoid, k)
        total += -term if s.bit_count() & 1 else term
        if s == 0:
            break
        s = (s - 1) & full
    return total


def count_union(
    upper: Sequence[Sequence[int]], full: int, k: int | None = None, deadline: float | None = None
) -> int:
    """Covers of ``full`` that lie below at least one of the families ``upper``.

    Exact inclusion–exclusion, |∪ D(U_i)| = Σ_{∅≠I} (−1)^{|I|+1} |D(∩_{i∈I} U_i)|,
    organised by *distinct* intersections: adding the families one at a time,
    every intersection seen so far carries one integer coefficient, and equal
    intersections merge, so the work grows with the number of distinct
    intersections, not with 2^m.
    """
    import time

    from ..errors import TimeLimit

    def tick() -> None:
        if deadline is not None and time.monotonic() > deadline:
            raise TimeLimit("inclusion-exclusion")

    coef: dict[frozenset[int], int] = {}
    for u in upper:
        tick()
        fu = frozenset(u)
        nxt = dict(coef)
        for i, (inter, c) in enumerate(coef.items()):
            if not i & 0xFF:
                tick()
            key = inter & fu
            nxt[key] = nxt.get(key, 0) - c
        nxt[fu] = nxt.get(fu, 0) + 1
        coef = {key: c for key, c in nxt.items() if c}
    total = 0
    for f, c in coef.items():
        tick()
        total += c * count_covering_subfamilies(list(f), full, k)
    return total


def minimal_nonmembers(cover: Sequence[int]) -> tuple[int, ...]:
    """Minimal G ⊆ Y not in the explicit ``cover`` (O(|cover| · |Y|²)).

    >>> minimal_nonmembers([0b01, 0b10])
    (3,)
    """
    inside = set(cover)
    full = union(inside)
    out = {1 << i for i in bits(full) if (1 << i) not in inside}
    for s in inside:
        for i in bits(full & ~s):
            g = s | 1 << i
            if g not in inside and all(g ^ (1 << j) in inside for j in bits(g)):
                out.add(g)
    return order(out)


def maximal_members(cover: Sequence[int]) -> tuple[int, ...]:
    """Members of ``cover`` contained in no other member."""
    cs = normalize(cover)
    inside = set(cs)
    full = union(cs)
    if all(m ^ (1 << i) in inside for m in cs for i in bits(m) if m ^ (1 << i)):
        # down-closed: G is maximal iff no G + y is a member
        return tuple(m for m in cs if not any(m | 1 << i in inside for i in bits(full & ~m)))
    return tuple(m for m in cs if not any(m != o and m & o == m for o in cs))


def properties(cover: Sequence[int], world: World) -> dict[str, Any]:
    c = normalize(cover)
    overlap = max_overlap(c)
    props: dict[str, Any] = {
        "outputs": len(c),
        "partition": overlap == 0,
        "max_overlap": overlap,
        "width": width(c),
    }
    if world.neighbors:
        props["contiguous"] = is_contiguous(c, adjacency_of(world.observations, world.neighbors))
    return props
