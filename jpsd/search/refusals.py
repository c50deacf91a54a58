"""What a growth of down-closed families refuses with no check (SPEC section 10): a
trial that holds every set of a fatal core, or that is coarser than a family that
failed. Families are given by their conflicts (Y-bitmasks), as in
:mod:`jpsd.search.lazycovers`.

Invariant: both tests are exact (never a guess); the witnesses kept between calls only
make a repeated "no" cheaper. Growth trials share most of their conflicts, so a
witness found for one trial usually answers the next.
"""

from __future__ import annotations

from collections.abc import Sequence


def held_core(
    conflicts: Sequence[int],
    cores: Sequence[Sequence[int]],
    seen: dict[tuple[int, ...], int] | None = None,
) -> tuple[int, ...] | None:
    """The first of ``cores`` every set of which the family of ``conflicts`` holds (None:
    it holds none).

    ``seen``: per core, a conflict inside one of its sets (so that set is out of the
    family), from an earlier family: asked first, and kept up to date.

    >>> held_core([0b011], [(0b101,), (0b011, 0b100)])  # {0,2} holds no conflict
    (5,)
    >>> held_core([0b011, 0b101], [(0b101,), (0b011,)]) is None
    True
    """
    has = set(conflicts) if seen is not None else ()
    for core in cores:
        core = tuple(core)
        w = seen.get(core) if seen is not None else None
        if w is not None and w in has:
            continue
        w = next((k for r in core for k in conflicts if not k & ~r), None)
        if w is None:
            return core
        if seen is not None:
            seen[core] = w
    return None


class FailedFamilies:
    """Families that failed, asked whether a trial is coarser than one of them (then it
    fails too). Each keeps its *witness*: a conflict of an earlier trial that holds none
    of its conflicts, so a trial keeping it is not coarser (the scan of every family per
    trial took a seventh of a 32-colour growth before).

    >>> failed = FailedFamilies()
    >>> failed.add([0b011])
    >>> failed.below([0b111]), failed.below([0b011, 0b100 | 0b001])
    (True, False)
    """

    def __init__(self) -> None:
        self.families: list[tuple[tuple[int, ...], frozenset[int]]] = []
        self._witness: dict[int, int] = {}  # index in ``families`` -> its witness

    def __len__(self) -> int:
        return len(self.families)

    def add(self, conflicts: Sequence[int]) -> None:
        self.families.append((tuple(conflicts), frozenset(conflicts)))

    def below(self, conflicts: Sequence[int]) -> bool:
        """Is the family of ``conflicts`` coarser than (or equal to) one that failed?
        (Every set of that family is in this one: each of these conflicts holds one of
        its conflicts.)"""
        has = conflicts if isinstance(conflicts, set | frozenset) else set(conflicts)
        for i, (ff, fs) in enumerate(self.families):
            w = self._witness.get(i)
            if w is not None and w in has:
                continue
            w = next((k for k in conflicts if k not in fs and all(c & ~k for c in ff)), None)
            if w is None:
                return True
            self._witness[i] = w
        return False
