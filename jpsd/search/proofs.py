"""The proofs of the beliefs won under one conflict family, kept from check to check by
the lazy upper-cover growth (:mod:`jpsd.search.lazycovers`): the next check re-proves
only what its change reaches."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from ..sensing.beliefs import GOAL, Dynamics
from ..sensing.oracle import Proof


class Proofs:
    """The proofs of the beliefs won under one family (a growth's current one, or the
    last seed checked), each a :data:`~jpsd.sensing.oracle.Proof`, so the next check
    re-proves only what its change reaches.

    A family's readings at B depend only on its conflicts inside Y(B). So a family whose
    changed conflicts (those it adds or removes) lie inside no Y(B) of a proof that reads
    its readings (:meth:`direct`) reads every proof as this one does. A proof resting on
    one that must be found again is *above* it (:meth:`above`): it holds again as soon
    as those below it do. Invariant: each kept proof rests on kept proofs and goals only.
    """

    def __init__(self, dyn: Dynamics, proved: dict[int, Proof]) -> None:
        self.dyn = dyn
        self.rests: dict[int, tuple[int, ...]] = {}
        self.ys: dict[int, int] = {}  # Y(B) of the beliefs whose proofs read their readings
        self._parents: dict[int, list[int]] | None = None
        self.update(set(), proved)

    def direct(self, changed: set[int]) -> set[int]:
        """The proved beliefs whose readings a change of these conflicts may change."""
        ks = list(changed)
        return {m for m, y in self.ys.items() if any(not k & ~y for k in ks)} if ks else set()

    def broken(
        self, before: Sequence[int], after: Sequence[int]
    ) -> tuple[set[int], dict[int, tuple[int, ...]]]:
        """The proofs that going from the family of conflicts ``before`` to ``after`` may
        break: those above a belief that sees a conflict one has and the other has not.
        And, of those that read their readings, the ones that see none (their readings
        are the same), each with the successors its proof lists: the search replays them
        (:func:`~jpsd.sensing.adversary.adversary_search`'s ``replay``) instead of
        listing the readings again."""
        direct = self.direct(set(before).symmetric_difference(after))
        drop = self.above(direct)
        ys, rests = self.ys, self.rests
        return drop, {m: rests[m] for m in drop if m in ys and m not in direct}

    def above(self, beliefs: Iterable[int]) -> set[int]:
        """These beliefs and every proved one whose proof rests on one of them."""
        if self._parents is None:
            parents: dict[int, list[int]] = {}
            for m, rests in self.rests.items():
                for t in rests:
                    parents.setdefault(t, []).append(m)
            self._parents = parents
        out = set(beliefs)
        work = list(out)
        while work:
            for p in self._parents.get(work.pop(), ()):
                if p not in out:
                    out.add(p)
                    work.append(p)
        return out

    def copy(self) -> Proofs:
        out = Proofs(self.dyn, {})
        out.rests, out.ys = dict(self.rests), dict(self.ys)
        return out

    def update(self, drop: set[int], proved: dict[int, Proof]) -> None:
        """The trial's family is now the current one: the proofs it broke go, its new ones
        come (a belief it assumed won keeps the proof it had). A new proof resting on a
        belief with no proof here (one its search assumed from elsewhere) goes too, with
        every proof above it: each kept proof rests on kept proofs and goals only."""
        for m in drop:
            self.rests.pop(m, None)
            self.ys.pop(m, None)
        ymask = self.dyn.ymask
        for m, (reads, rests) in proved.items():
            self.rests[m] = rests
            if reads:
                self.ys[m] = ymask(m)
            else:
                self.ys.pop(m, None)
        self._parents = None
        classify = self.dyn.classify
        missing = {
            t
            for _, rests in proved.values()
            for t in rests
            if t not in self.rests and classify(t)[0] != GOAL
        }
        if missing:
            for m in self.above(missing):
                self.rests.pop(m, None)
                self.ys.pop(m, None)
        # only the initial belief's proof is kept: a proof nothing rests on is never
        # assumed, and would only be searched again when a trial reaches it
        root = self.dyn.initial
        if root in self.rests:
            seen = {root}
            work = [root]
            while work:
                for t in self.rests.get(work.pop(), ()):
                    if t not in seen and t in self.rests:
                        seen.add(t)
                        work.append(t)
            self.rests = {m: self.rests[m] for m in seen}
            self.ys = {m: y for m, y in self.ys.items() if m in seen}
        self._parents = None
