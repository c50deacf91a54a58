"""The subsumption tables of the lazy searches (SPEC section 10): beliefs kept by mask,
asked for one inside, or one holding, the belief at hand.

A plan for a belief plays for every belief inside it (its vertices are among the larger
one's), so a belief inside a won one wins, and a belief holding a lost one loses. The
plan search (:mod:`jpsd.sensing.oracle`) and the adversary's trap search
(:mod:`jpsd.sensing.adversary`) ask these questions of every belief they meet:

- :class:`Inside`: a kept belief lying inside ``m`` (a lost or trap belief that ``m``
  holds), indexed by each belief's lowest vertex: a belief inside ``m`` has its lowest
  vertex in ``m``, so only those lists are read.
- :class:`Holders`: a kept belief holding ``m`` (a won one), indexed by every vertex: a
  holder has ``m``'s lowest and highest vertex, so the shorter of those two lists is read,
  newest first (most questions are a belief met just after its holder won).
- :class:`Smallest`: the smallest kept belief strictly holding ``m`` (the probability-one
  search forgets a belief into it, :mod:`jpsd.sensing.surely`), kept by size; unbounded,
  so "none" is a true answer there.

The first two are bounded (``tries`` candidates per question), so a miss is not a proof that none
exists: callers treat "none found" as "not known", never as a verdict. A belief found is
always a true answer.

>>> lost = Inside(tries=8)
>>> lost.add(0b0110)
>>> lost.find(0b1110), lost.find(0b1010)
(6, 0)
>>> won = Holders(tries=8)
>>> won.add(0b1110)
>>> won.find(0b0110), won.find(0b0111)
(14, 0)
>>> Smallest([0b1111, 0b0111, 0b0110]).find(0b0110)  # strictly holding: not itself
7
"""

from __future__ import annotations

import bisect
from collections.abc import Container, Iterable
from itertools import islice


class Inside:
    """Kept beliefs, asked for one inside a mask (module docstring)."""

    __slots__ = ("by_low", "lows", "tries")

    def __init__(self, tries: int) -> None:
        self.by_low: dict[int, list[int]] = {}
        self.lows = 0  # the lowest vertices with a list (a stale one only costs a look)
        self.tries = tries

    def __bool__(self) -> bool:
        return bool(self.lows)

    def add(self, m: int) -> None:
        low = m & -m
        got = self.by_low.get(low)
        if got is None:
            self.by_low[low] = [m]
            self.lows |= low
        else:
            got.append(m)

    def remove(self, m: int) -> None:
        """Take ``m`` back (kept once); the latest kept goes at no scan."""
        same = self.by_low[m & -m]
        if same[-1] == m:
            same.pop()
        else:
            same.remove(m)

    def find(self, m: int, prefer: Container[int] = ()) -> int:
        """A kept belief inside ``m`` (0: none found within ``tries``); one of ``prefer``
        as soon as one is met, else the first met."""
        cand, left, found, out = m & self.lows, self.tries, 0, ~m
        by_low = self.by_low
        while cand and left > 0:
            low = cand & -cand
            cand ^= low
            got = by_low.get(low)
            if not got:
                continue
            if len(got) > left:
                got = got[:left]
            left -= len(got)
            # (most questions find nothing: one comprehension over the list, then a look)
            for t in [t for t in got if not t & out]:
                if not prefer or t in prefer:
                    return t
                found = found or t
        return found


class Holders:
    """Kept beliefs, asked for one holding a mask (module docstring)."""

    __slots__ = ("by_bit", "tries")

    def __init__(self, tries: int) -> None:
        self.by_bit: dict[int, list[int]] = {}
        self.tries = tries

    def __bool__(self) -> bool:
        return bool(self.by_bit)

    def add(self, m: int) -> None:
        by_bit = self.by_bit
        x = m
        while x:
            low = x & -x
            x ^= low
            got = by_bit.get(low)
            if got is None:
                by_bit[low] = [m]
            else:
                got.append(m)

    def find(self, m: int) -> int:
        """A kept belief holding ``m`` (0: none found within ``tries``), the newest first."""
        by_bit = self.by_bit
        a = by_bit.get(m & -m)
        if not a:
            return 0
        b = by_bit.get(1 << (m.bit_length() - 1))
        if not b:
            return 0
        got = a if len(a) <= len(b) else b
        for j in reversed(got) if len(got) <= self.tries else islice(reversed(got), self.tries):
            if j & m == m:
                return j
        return 0


class Smallest:
    """Beliefs kept by size, asked for the smallest strictly holding a mask (module
    docstring)."""

    __slots__ = ("sizes", "masks")

    def __init__(self, masks: Iterable[int]) -> None:
        pairs = sorted((m.bit_count(), m) for m in masks)
        self.sizes = [n for n, _ in pairs]
        self.masks = [m for _, m in pairs]

    def find(self, m: int) -> int:
        """The smallest kept belief strictly holding ``m`` (0: none)."""
        masks = self.masks
        for i in range(bisect.bisect_right(self.sizes, m.bit_count()), len(masks)):
            if not m & ~masks[i]:
                return masks[i]
        return 0
