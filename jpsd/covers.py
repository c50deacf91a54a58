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
from functools import cache
from math import comb
from typing import Any

from .errors import InputError

Cover = tuple[int, ...]


def _order_key(mask: int) -> tuple[int, ...]:
    """Sort sets by their label positions in Y (lexicographic on index lists)."""
    out, i = [], 0
    while mask:
        if mask & 1:
            out.append(i)
        mask >>= 1
        i += 1
    return tuple(out)


def normalize(sets: Iterable[int]) -> Cover:
    """Merge duplicates and sort by the order of Y."""
    return tuple(sorted(set(sets), key=_order_key))


def to_labels(cover: Iterable[int], observations: Sequence[str]) -> list[list[str]]:
    return [[observations[i] for i in _order_key(m)] for m in normalize(cover)]


def from_labels(sets: Iterable[Iterable[str]], observations: Sequence[str]) -> Cover:
    idx = {y: i for i, y in enumerate(observations)}
    return normalize(sum(1 << idx[y] for y in s) for s in sets)


def covers_all(cover: Iterable[int], full: int) -> bool:
    u = 0
    for m in cover:
        u |= m
    return u == full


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
                raise InputError(source, f"[{i}]", f"must be a non-empty list of labels, got {s!r}")
            for y in s:
                if y not in yset:
                    raise InputError(source, f"[{i}]", f"unknown observation {y!r} (Y = {ys})")
            sets.append(set(s))
    elif isinstance(doc, dict):
        pre: dict[str, set[str]] = {}
        for y, readings in doc.items():
            if y not in yset:
                raise InputError(source, str(y), f"unknown observation {y!r} (Y = {ys})")
            if not isinstance(readings, list) or not readings:
                raise InputError(
                    source, y, f"must be a non-empty list of readings, got {readings!r}"
                )
            for r in readings:
                if not isinstance(r, str | int | float | bool) or r is None:
                    raise InputError(source, y, f"a reading must be a number or string, got {r!r}")
                pre.setdefault(json_key(r), set()).add(y)
        sets = list(pre.values())
    else:
        raise InputError(
            source, "", "a cover must be a list of label lists or an object y -> readings"
        )
    cover = from_labels(sets, ys)
    missing = [y for y in ys if not any(y in s for s in sets)]
    if missing:
        raise InputError(source, "", f"does not cover Y: observation {missing[0]!r} is in no set")
    return cover


def json_key(r: Any) -> str:
    return f"{type(r).__name__}:{r}"


def sensor_map(cover: Cover, observations: Sequence[str]) -> dict[str, list[int]]:
    """The cover as a sensor map y -> readings (reading i is the i-th set, from 1)."""
    ordered = normalize(cover)
    return {
        y: [i + 1 for i, m in enumerate(ordered) if m >> k & 1] for k, y in enumerate(observations)
    }


# -- fabrication properties (SPEC section 7) ------------------------------------


def popcount(m: int) -> int:
    return m.bit_count()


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
    """Sub-families of ``family`` whose union is ``full`` (of exactly ``k`` sets if given).

    Σ_{S ⊆ Y} (−1)^{|S|} · 2^{#{G ∈ A : G ∩ S = ∅}}, or C(#, k) for a fixed size.
    Only the labels that some member covers matter: if ``family`` misses one, 0.
    """
    return count_covering_subfamilies_partial(list(family), full, k)


def count_union(upper: Sequence[Sequence[int]], full: int, k: int | None = None) -> int:
    """Covers of ``full`` that lie below at least one of the families ``upper``.

    Exact. Splits on one set at a time (a set is in the sub-family or not) and
    memoises on the remaining families, so shared structure is counted once;
    a single family left is counted in closed form.
    """
    fams = [frozenset(u) for u in upper if u]

    @cache
    def go(families: frozenset[frozenset[int]], need: int, k: int | None) -> int:
        fs = _maximal(families)
        if k is not None and k < 0:
            return 0
        if not fs:
            return 0
        if need == 0 and k is not None and k == 0:
            return 1
        if len(fs) == 1:
            (f,) = fs
            return _count_one(f, need, k)
        # split on the set that appears in the most (but not all) families
        counts: dict[int, int] = {}
        for f in fs:
            for g in f:
                counts[g] = counts.get(g, 0) + 1
        g = max(counts, key=lambda x: (counts[x], -x))
        without = frozenset(f - {g} for f in fs)
        with_g = frozenset(f - {g} for f in fs if g in f)
        return go(without, need, k) + go(with_g, need & ~g, None if k is None else k - 1)

    return go(frozenset(fams), full, k)


def _count_one(family: frozenset[int], need: int, k: int | None) -> int:
    """Sub-families of ``family`` (size k if given) whose union contains ``need``."""
    fam = list(family)
    if need == 0:
        return (1 << len(fam)) if k is None else comb(len(fam), k)
    return count_covering_subfamilies_partial(fam, need, k)


def count_covering_subfamilies_partial(fam: Sequence[int], need: int, k: int | None) -> int:
    u = 0
    for g in fam:
        u |= g
    if u & need != need:
        return 0
    labels = list(_order_key(need))
    total = 0
    for code in range(1 << len(labels)):
        s = 0
        for j, lab in enumerate(labels):
            if code >> j & 1:
                s |= 1 << lab
        avoid = sum(1 for g in fam if not g & s)
        term = (1 << avoid) if k is None else comb(avoid, k)
        total += -term if code.bit_count() & 1 else term
    return total


def _maximal(families: frozenset[frozenset[int]]) -> frozenset[frozenset[int]]:
    fs = sorted(families, key=len, reverse=True)
    keep: list[frozenset[int]] = []
    for f in fs:
        if not any(f <= h for h in keep):
            keep.append(f)
    return frozenset(keep)
