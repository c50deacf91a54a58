"""Growth without a solver: a sufficient cover made maximal, one candidate set at a time.

The grower keeps, per open observation belief, the successors the current
cover already forces, and ranks the whole winning region once per cover. Trying
one more set then costs a mend of those ranks (:meth:`Grower._repair`: only the
beliefs whose certificate rested on a broken requirement are ranked again;
often none, and the certificate is kept as it is) instead of an attractor pass
over the graph. Invariants: the ranks cover exactly the winning region of the
current cover; after :meth:`Grower.grow`, ``last_rank`` certifies the returned
cover (:func:`jpsd.sensing.checker.certified_plan` re-checks it), and every
candidate left out fails once added (or breaks the pairwise overlap bound).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from ..encode.encoding import Encoding
from ..errors import TimeLimit
from ..sensing.attractor import Attractor
from ..sensing.beliefs import GOAL, OPEN, BeliefGraph, bits
from ..sensing.covers import normalize
from ..world.constraints import Constraints
from .lattice import grow_greedy


class _Both:
    """The predecessors of a belief through a requirement and through an action, as one
    list per belief (read only for the beliefs that join the attractor)."""

    __slots__ = ("obs", "act")

    def __init__(self, obs: list[list[int]], act: list[list[int]]) -> None:
        self.obs, self.act = obs, act

    def __getitem__(self, t: int) -> list[int]:
        return self.obs[t] + self.act[t]


class Grower:
    """Adds candidate sets to a sufficient cover while it stays a solution.

    Keeps, per open observation belief, the successors the current cover
    already forces, so trying one more set costs one attractor pass over the
    graph instead of rebuilding every requirement.
    """

    def __init__(self, graph: BeliefGraph, enc: Encoding) -> None:
        self.g = graph
        self.enc = enc
        self.obs = [b for b in graph.beliefs if b.is_obs and b.status == OPEN]
        # beliefs grouped by Y(B): a set's projection is computed once per mask
        self.by_mask: dict[int, list] = {}
        for b in self.obs:
            self.by_mask.setdefault(b.ymask, []).append(b)
        self.act_preds: list[list[int]] = [[] for _ in graph.beliefs]
        self.act_succ: list[list[int]] = [[] for _ in graph.beliefs]
        for b in graph.beliefs:
            if not b.is_obs and b.status == OPEN:
                self.act_succ[b.id] = sorted({t for _, t in b.actions})
                for t in self.act_succ[b.id]:
                    self.act_preds[t].append(b.id)
        self.goals = [b.id for b in graph.beliefs if b.status == GOAL]
        self.is_obs = [b.is_obs for b in graph.beliefs]
        self.order = sorted(enc.candidates, key=lambda x: (x.bit_count(), x))  # small sets first
        self.monotone = not graph.world.stipulations
        self.pair_bound = enc.constraints.pairwise_overlap
        # With no constraints (and no stipulations) every proper subset of a tried set
        # is already in the cover (smaller sets go first; a failed subset means the set
        # is skipped), so only masks M ⊇ m can see a new projection of m: index them.
        self.last_rank: list[int] | None = None
        self.only_supersets = self.monotone and enc.constraints == Constraints()
        nbits = graph.full_y.bit_length()
        self.masks_with_bit = [
            frozenset(mk for mk in self.by_mask if mk >> i & 1) for i in range(nbits)
        ]
        self._proj: dict[tuple[int, bool], list[tuple[int, int, list]]] = {}
        self._forced: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def _wins(
        self, req_len: list[int], obs_preds: list[list[int]], whole: bool = True
    ) -> list[int] | None:
        """The whole winning region's ranks (-1: losing), or None if the initial belief
        loses: the one backward attractor (:class:`~jpsd.sensing.attractor.Attractor`)
        over the requirements the cover forces (an observation belief needs each, an
        action belief one successor). ``whole`` is kept for callers; the region is always
        ranked whole, which :meth:`_repair` relies on (unranked means losing).

        Every ranked belief's requirements are met by lower ranks, so the ranks stay valid
        when requirements are added only to unranked beliefs or are met by lower-ranked
        ones: the grower's fast path.
        """
        act_preds, is_obs, act_succ = self.act_preds, self.is_obs, self.act_succ
        preds = [o + a if a else o for o, a in zip(obs_preds, act_preds, strict=True)]
        need = [req_len[b] if is_obs[b] else int(bool(act_succ[b])) for b in range(len(preds))]
        att = Attractor(preds, need)
        att.add(self.goals)
        return att.rank if att.rank[self.g.initial] >= 0 else None

    def _projections(self, m: int, every_mask: bool) -> list[tuple[int, int, list]]:
        """(mask, m & mask, the (belief, successor) pairs that reading forces) for the masks
        m may change: set-independent, so kept across covers (the loop grows ~1 000)."""
        key = (m, every_mask or not self.only_supersets)
        out = self._proj.get(key)
        if out is not None:
            return out
        if key[1]:
            masks = list(self.by_mask)
        else:
            found = None
            for i in bits(m):
                found = self.masks_with_bit[i] if found is None else found & self.masks_with_bit[i]
                if not found:
                    break
            masks = sorted(found or ())
        out = []
        for mask in masks:
            s = m & mask
            if s:
                pairs = self._forced.get((mask, s))
                if pairs is None:
                    pairs = [(b.id, b.readings[s]) for b in self.by_mask[mask]]
                    self._forced[(mask, s)] = pairs
                out.append((mask, s, pairs))
        self._proj[key] = out
        return out

    def _repair(
        self,
        rank: list[int],
        extra: list[tuple[int, int]],
        req: list[set[int]],
        obs_preds: list[list[int]],
    ) -> list[int] | None:
        """The whole winning region's ranks after the requirements ``extra`` were added to
        those ``rank`` ranks wholly, or None if the initial belief now loses.

        Only the beliefs whose certificate rested on a broken requirement lose their
        rank (upwards, through the beliefs that relied on them); the rest keep theirs,
        which stay valid. The unranked ones are then won again where they can be, above
        every kept rank, by the one attractor. Complete because requirements were only
        added: the winning region can only shrink, so a belief ``rank`` left unranked
        still loses.
        """
        new = rank.copy()
        act_succ, act_preds = self.act_succ, self.act_preds
        lost: list[int] = []
        for b, t in extra:
            rb = new[b]
            if rb >= 0 and not 0 <= new[t] < rb:
                new[b] = -1
                lost.append(b)
        k = 0
        while k < len(lost):  # (each belief joins ``lost`` once: when its rank goes)
            x = lost[k]
            k += 1
            for p in obs_preds[x]:
                if new[p] >= 0:
                    new[p] = -1
                    lost.append(p)
            for p in act_preds[x]:
                r = new[p]
                if r >= 0:
                    for t in act_succ[p]:
                        if 0 <= new[t] < r:
                            break
                    else:
                        new[p] = -1
                        lost.append(p)
        # the one attractor, over the beliefs that lost their rank only (every other one
        # needs nothing: it joins only as a seed, so a belief unranked before stays so);
        # the seeds need none of their successors again, and join above every kept rank
        is_obs, need, seeds = self.is_obs, {}, []
        for u in lost:
            if is_obs[u]:
                left = 0
                for t in req[u]:
                    if new[t] < 0:
                        left += 1
            else:
                left = 1
                for t in act_succ[u]:
                    if new[t] >= 0:
                        left = 0
                        break
            need[u] = left
            if not left:
                seeds.append(u)
        att = Attractor.resume(_Both(obs_preds, act_preds), new, need)
        att.add(seeds, max(rank) + 1)  # above every kept rank: the ranks stay a plan
        return new if new[self.g.initial] >= 0 else None

    def _compatible(self, cover: list[int], m: int) -> bool:
        k = self.pair_bound
        return k is None or all((m & h).bit_count() <= k for h in cover)

    def grow(self, start: Sequence[int], deadline: float | None = None) -> tuple[int, ...]:
        """``start`` made maximal; past ``deadline`` (time.monotonic()) TimeLimit: on a large
        graph every failed candidate costs a pass over it."""
        cover = list(start)
        inside = set(cover)
        n = len(self.g)
        # req[b]: successors b's readings force; obs_preds[t]: beliefs that require t;
        # seen[M]: projections on mask M the cover already produces
        req: list[set[int]] = [set() for _ in range(n)]
        req_len = [0] * n
        obs_preds: list[list[int]] = [[] for _ in range(n)]
        seen: dict[int, set[int]] = {mask: set() for mask in self.by_mask}

        def add(m: int, every_mask: bool = False) -> tuple[list, list]:
            """Record set m; return the (belief, successor) and (mask, projection) it adds."""
            pairs, marked = [], []
            for mask, s, forced in self._projections(m, every_mask):
                got = seen[mask]
                if s in got:
                    continue  # the same projection forces the same successors
                got.add(s)
                marked.append((mask, s))
                for b, t in forced:
                    rb = req[b]
                    if t not in rb:
                        rb.add(t)
                        req_len[b] += 1
                        obs_preds[t].append(b)
                        pairs.append((b, t))
            return pairs, marked

        for m in cover:
            add(m, every_mask=True)  # the model's sets: their subsets need not be inside
        rank = self._wins(req_len, obs_preds, whole=True)
        if rank is None:
            raise RuntimeError(f"encoding bug: insufficient cover {normalize(cover)} from backend")
        failed: set[int] = set()
        state = {"rank": rank}

        def moves():
            for m in self.order:
                if m in inside or not self._compatible(cover, m):
                    continue
                # a superset of a set that already failed fails too (no stipulations)
                if self.monotone and any(m & ~(1 << i) in failed for i in bits(m)):
                    failed.add(m)
                    continue
                yield m

        def join(_cover: object, m: int) -> list[int] | None:
            extra, marked = add(m)
            rank = state["rank"]
            # fast path: the current certificate still proves the initial belief wins
            broken = False
            for b, t in extra:
                rb = rank[b]
                if rb >= 0 and not 0 <= rank[t] < rb:
                    broken = True
                    break
            if not broken:
                ok = True
            else:
                new_rank = self._repair(rank, extra, req, obs_preds)
                ok = new_rank is not None
                if ok:
                    state["rank"] = new_rank
                else:
                    for b, t in extra:
                        req[b].discard(t)
                        req_len[b] -= 1
                        obs_preds[t].remove(b)
                    for mask, proj in marked:
                        seen[mask].discard(proj)
            if not ok:
                failed.add(m)
                return None
            cover.append(m)
            inside.add(m)
            return cover

        def tick() -> None:
            if deadline is not None and time.monotonic() > deadline:
                raise TimeLimit("growth")

        grow_greedy(cover, moves(), join, tick=tick)
        rank = state["rank"]
        self.last_rank = rank  # the certificate of the grown cover (re-checked by the caller)
        return normalize(cover)
