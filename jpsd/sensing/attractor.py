"""One backward attractor for the fixpoints over a graph built whole (SPEC sections 4, 11).

An AND-OR graph is given backwards: ``preds[t]`` lists the nodes with an edge into t
(once per edge that counts), and ``need[p]`` says how many of p's edges must lead into
the attractor before p joins it: all of them at an AND node, one at an OR node (0: p
joins only as a seed). The same function serves both semantics and both players:

- the strong winning region (:func:`jpsd.sensing.checker.winning_region`, the exhaustive
  twin :func:`jpsd.sensing.exhaustive.decide_exhaustive`, the local engine's grower
  once per cover, :class:`jpsd.search.grow.Grower`, and the plan search's wins as it
  meets its beliefs, :meth:`jpsd.sensing.oracle.Oracle.decide`): goals seed it; an
  observation belief needs every successor its readings give, an action belief one;
- the losing side: under probability one the beliefs that leave the region Z
  (:func:`jpsd.sensing.almostsure.almost_sure_region`: a reading that leaves takes an
  observation belief out, an action belief leaves once every choice has), and the
  losses of the exhaustive twin and of the plan search as their graphs grow.

Invariants
----------
- Nodes join breadth first, each with rank one more than the successor whose arrival
  completed it (``by``), seeds at the rank they are given: a node's rank is above the
  ranks of the successors it rests on (at an AND node all of them), so the ranks read
  as an acyclic plan (SPEC section 4's least fixpoint). Over a graph explored lazily
  that holds while each :meth:`Attractor.add` seeds at a rank above every rank so far
  (the plan search does), since a node's other successors joined earlier.
- The attractor only grows: :meth:`Attractor.add` may be called again with new seeds,
  and ``preds`` and ``missing`` may grow between calls (a graph explored lazily), as
  long as a node's edges are counted in ``missing`` before they are in ``preds``.

>>> # 0 goal; 1 OR over {0, 2}; 2 AND over {1, 3}; 3 a dead end
>>> att = Attractor([[1], [2], [1], [2]], [0, 1, 2, 1])
>>> att.add([0]), att.rank
([0, 1], [0, 1, -1, -1])
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence


class Attractor:
    """The backward attractor of the module docstring: ``rank`` per node (-1: outside),
    ``by`` the successor whose arrival made a node join (-1: a seed, or outside), and
    ``missing`` the edges still to arrive."""

    __slots__ = ("preds", "missing", "rank", "by")

    def __init__(self, preds: Sequence[Sequence[int]], need: Iterable[int]) -> None:
        self.preds = preds
        self.missing = list(need)
        self.rank = [-1] * len(self.missing)
        self.by = [-1] * len(self.missing)

    @classmethod
    def resume(
        cls, preds: Sequence[Sequence[int]], rank: list[int], need: dict[int, int]
    ) -> Attractor:
        """An attractor that already holds the nodes ``rank`` ranks (kept, and written in
        place), where only the nodes of ``need`` may join (each needing that many edges):
        a region mended after some of its nodes left it (:class:`jpsd.search.grow.Grower`).
        Nothing of the graph's size is made."""
        att = cls.__new__(cls)
        att.preds, att.rank, att.by = preds, rank, {}
        att.missing = defaultdict(int, need)  # (any other node goes negative: never joins)
        return att

    def extend(self, need: int) -> int:
        """One node more (a graph explored lazily): its id."""
        self.missing.append(need)
        self.rank.append(-1)
        self.by.append(-1)
        return len(self.rank) - 1

    def add(self, seeds: Iterable[int], rank: int = 0) -> list[int]:
        """Join ``seeds`` (at ``rank``) and every node that must follow, breadth first; the
        nodes that joined, in order."""
        preds, missing, ranks, by = self.preds, self.missing, self.rank, self.by
        joined: list[int] = []
        for s in seeds:
            if ranks[s] < 0:
                ranks[s] = rank
                joined.append(s)
        i = 0
        while i < len(joined):
            t = joined[i]
            i += 1
            r = ranks[t] + 1
            for p in preds[t]:
                if ranks[p] >= 0:
                    continue
                m = missing[p] - 1
                missing[p] = m
                if m == 0:  # (a node needing none goes negative: it joins only as a seed)
                    ranks[p] = r
                    by[p] = t
                    joined.append(p)
        return joined

    def arrive(self, p: int, t: int) -> bool:
        """One edge of ``p`` into the attractor's node ``t`` counted now (``p`` met it after
        ``t`` joined, as a lazy graph does): True if ``p`` joins with it (not propagated:
        :meth:`add` it)."""
        if self.rank[p] >= 0:
            return False
        self.missing[p] -= 1
        return self.missing[p] == 0
