"""What a check answers and the beliefs its certificate names: :class:`Verdict`,
:data:`Proof`, and the walks that turn a plan search's or an adversary's nodes into the
plan's beliefs or the trap's (SPEC section 10).

Invariants
----------
- A plan walk visits each belief once, in an order where every belief's plan rests only
  on beliefs visited before it (acyclic: SPEC section 4's least fixpoint), and names a
  plan that leans on an assumed winner as such (the caller then has no plan to show).
- A trap keeps, at each observation belief, one losing reading, and every action: the
  beliefs a solver-free re-check needs to see the loss, and no more.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ..errors import TimeLimit
from .adversary import Trap, Win
from .beliefs import GOAL, LOSE, Dynamics
from .families import ConflictFamily, projections

# node kinds of one exploration
_WIN, _LOSE, _OBS, _ACT = 0, 1, 2, 3


def node_kind(dyn: Dynamics, m: int, assume_win, assume_lose, doomed: int = 0) -> int:
    """A new node's kind in an exploration of one sensor's beliefs: won or lost as the
    caller assumes, a goal, a loser (no move left, or holding a ``doomed`` vertex), else
    an observation or an action belief to explore."""
    if m in assume_win:
        return _WIN
    if m in assume_lose:
        return _LOSE
    st = dyn.classify(m)[0]
    if st == GOAL:
        return _WIN
    if st == LOSE or m & doomed:
        return _LOSE
    return _OBS if dyn.is_obs(m) else _ACT


#: how one belief was proved won: (whether the proof reads the belief's own readings, the
#: beliefs it rests on). An observation belief proved reading by reading reads them and
#: rests on every reading's successor; an action belief rests on the successor that won;
#: a belief inside a won one, on that one; one won by the lemma "ignore this
#: observation", on the belief the lemma won (each reading's successor lies inside it,
#: whatever the readings); a goal rests on nothing. Either way the belief wins under any
#: sensor under which what it rests on wins and, if it reads them, its readings are the same.
Proof = tuple[bool, tuple[int, ...]]


@dataclass
class Verdict:
    """One oracle answer.

    ``plan_masks``: the Y(B) of every observation belief a winning plan
    visits (sufficient, and no assumed winner used; else ``None``): a merge
    of blocks that no such Y(B) meets twice leaves the plan winning, with no
    call at all. ``trap``: the reading
    projections with two or more observations that a trap of losing beliefs
    uses (insufficient only); every sensor that keeps each of them inside one
    reading still fails. ``None`` when the trap rests on an assumed loser.
    """

    sufficient: bool
    win: set[int] = field(default_factory=set)
    lose: set[int] = field(default_factory=set)
    #: the plan masks, or a function giving them (the plan is walked only when asked:
    #: shrinking asks thousands of checks and reads none)
    plan: tuple[int, ...] | None | Callable[[], tuple[int, ...] | None] = None
    trap: tuple[int, ...] | None = None
    beliefs: int = 0
    #: the trap's merged readings even where it rests on an assumed loser (``trap`` is
    #: then None): a core for families where the assumption holds too
    readings: tuple[int, ...] | None = None
    #: a function giving each belief proved won (assumed winners aside) as a
    #: :data:`Proof` (the adversary's and the plan search's wins; a trap's wins are exact
    #: too)
    proofs: Callable[[], dict[int, Proof]] | None = None
    #: the certificate, for a solver-free re-check (:mod:`jpsd.sensing.certify`): a
    #: win's plan walk (the node arrays, or a function giving them), a loss's trap
    #: beliefs (masks: each observation belief keeps one losing reading, each action
    #: belief every action) and those of them that lose by holding another (mask -> it)
    walk: tuple | Callable[[], tuple] | None = None
    trap_beliefs: set[int] = field(default_factory=set)
    held: dict[int, int] = field(default_factory=dict)
    #: probability one's win: the plan's choices (``pick(mask, actions)``, as
    #: :class:`~jpsd.sensing.beliefs.BeliefGraph` takes it), or ``"whole"`` where the
    #: sensor's whole graph won; the re-check rebuilds that graph and runs the pair
    #: fixpoint there, with no search again
    policy: Callable | str | None = None
    #: with ``policy``: the beliefs the plan forgets into larger ones (mask -> that one,
    #: :class:`~jpsd.sensing.beliefs.BeliefGraph`'s ``rep``)
    rep: dict[int, int] = field(default_factory=dict)

    def plan_beliefs(self, deadline: float | None = None) -> tuple[set[int], dict[int, int]]:
        """A win's plan beliefs (masks), and those of them that play the plan of a larger
        one (mask -> that one's mask)."""
        walk = self.walk() if callable(self.walk) else self.walk
        out, _, _, inside = _plan_walk(*walk, beliefs=True, deadline=deadline)
        return out, inside

    def proved(self) -> dict[int, Proof]:
        """The won beliefs and how each was proved (``proofs``; empty if none)."""
        return self.proofs() if self.proofs is not None else {}

    @property
    def plan_masks(self) -> tuple[int, ...] | None:
        if callable(self.plan):
            self.plan = self.plan()
        return self.plan


def _plan_masks(walk: Callable[[], tuple]) -> Callable[[], tuple[int, ...] | None]:
    """A verdict's plan masks, walked when first asked (None: the plan leans on an
    assumed winner)."""

    def masks() -> tuple[int, ...] | None:
        _, plan, leaned, _ = _plan_walk(*walk())
        return None if leaned else plan

    return masks


def proofs_of_win(dyn: Dynamics, got: Win | Trap) -> dict[int, Proof]:
    """Every win of an adversary's search as a :data:`Proof`."""
    lemma = got.by_lemma
    out = {
        m: (False, (lemma[m],)) if m in lemma else (dyn.is_obs(m), tuple(got.why[m]))
        for m in got.won
    }
    out.update((m, (False, (h,))) for m, h in got.holder.items())
    return out


def _proofs_of(walk: tuple) -> dict[int, Proof]:
    """Every won node of a plan search as a :data:`Proof` (assumed winners aside)."""
    _, _, _, masks, kind, succ, order, state, _, held, assume_win = walk
    out: dict[int, Proof] = {}
    for i, m in enumerate(masks):
        if state[i] != 1 or m in assume_win:
            continue
        if i in held:
            out[m] = (False, (masks[held[i]],))
        elif i not in succ:
            out[m] = (False, ())  # a goal
        elif kind[i] == _OBS:
            out[m] = (True, tuple(masks[t] for t in succ[i]))
        else:
            t = next(t for t in succ[i] if state[t] == 1 and order[t] < order[i])
            out[m] = (False, (masks[t],))
    return out


def walk_of_win(dyn: Dynamics, got: Win, sets: Sequence[int], assume_win) -> tuple:
    """The arguments of :func:`_plan_walk` for the plan of an adversary's :class:`Win`:
    node ids for the beliefs its proofs name, each won in rank order (goals first), a
    belief inside a win playing its holder's choices.

    A belief won by a lemma (its readings never looked at) gets them listed here, each
    reading's successor playing the lemma's belief (it lies inside it) unless it won on
    its own before; the lemma's belief won before the belief, so the plan stays acyclic
    (a successor held by several lemmas' beliefs plays the earliest; a lemma's belief
    inside another win passes on that one's rank)."""
    why, holder, rank = got.why, got.holder, got.rank
    quick = [m for m in got.by_lemma if not why[m]]
    if quick:
        why, holder = dict(why), dict(holder)
        lent: dict[int, int] = {}  # a successor playing a lemma's belief -> its rank

        def settled(t: int) -> int:  # the rank of what t's own proof plays
            while t in got.holder:
                t = got.holder[t]
            return rank.get(t, 0)

        for m in quick:
            ym = dyn.ymask(m)
            subs = sets.every(ym) if isinstance(sets, ConflictFamily) else projections(sets, ym)
            why[m] = list(dict.fromkeys(dyn.after(m, s) for s in subs))
            blind = got.by_lemma[m]
            for t in why[m]:
                if t in assume_win or dyn.classify(t)[0] == GOAL:
                    continue
                # never met, or won after m: it plays the lemma's belief (of all the
                # lemmas' beliefs holding it, the one that won first)
                if (t not in rank and t not in got.holder) or settled(t) > rank[m]:
                    if t not in lent or settled(blind) < lent[t]:
                        holder[t] = blind
                        lent[t] = settled(blind)
    ids: dict[int, int] = {}
    masks: list[int] = []
    todo = [dyn.initial]
    while todo:
        m = todo.pop()
        if m in ids:
            continue
        ids[m] = len(masks)
        masks.append(m)
        if m in holder:
            todo.append(holder[m])
        else:
            todo.extend(why.get(m, ()))
    kind: list[int] = []
    order: dict[int, int] = {}
    succ: dict[int, list[int]] = {}
    for i, m in enumerate(masks):
        if m in holder:
            kind.append(_OBS if dyn.is_obs(m) else _ACT)
        elif m in rank:
            kind.append(_OBS if dyn.is_obs(m) else _ACT)
            order[i] = rank[m]
            succ[i] = [ids[t] for t in why[m]]
        else:  # a goal, or an assumed winner
            kind.append(_WIN)
            order[i] = 0
    held = {ids[m]: ids[h] for m, h in holder.items() if m in ids}
    for i, j in held.items():
        while j in held:  # (a lemma's belief may itself lie inside a win)
            j = held[j]
        order[i] = order[j]
    state = [1] * len(masks)
    return (dyn, sets, ids[dyn.initial], masks, kind, succ, order, state, ids, held,
            assume_win)  # fmt: skip


def _plan_walk(dyn, sets, root, masks, kind, succ, order, state, ids, held, assume_win,
               beliefs: bool = False, deadline: float | None = None):  # fmt: skip
    """The plan below a won root: (its beliefs if ``beliefs``, else an empty set; the Y(B) of
    its observation beliefs; whether it ends at an assumed winner; the beliefs that play
    the plan of a larger one, each with that one).

    An expanded winner plays its own choice: every reading (observation belief), the
    successor that won before it (action belief). A belief won by subsumption (``held``:
    it lies inside a winner) plays the holder's plan: its vertices are among the
    holder's, so every execution from it follows that plan (the certificate's ``inside``
    leaves). The holders' win order strictly falls along every step, so the walk ends,
    and the plan is acyclic (the certificate re-checks it, solver-free). Each node is
    walked once: the certificate is no larger than the search that proved it (playing
    the holder's plan on the smaller belief's own vertices could be far larger)."""
    out: set[int] = set()
    ys: set[int] = set()
    inside: dict[int, int] = {}
    leaned = False
    seen = {root}
    work = [root]
    while work:
        if deadline is not None and not len(seen) & 0xFFF and time.monotonic() > deadline:
            raise TimeLimit("the plan's beliefs")
        j = work.pop()
        m = masks[j]
        if beliefs:
            out.add(m)
        if j in held:
            h = j
            while h in held:
                h = held[h]
            if masks[h] != m:
                inside[m] = masks[h]
            if dyn.is_obs(m):
                ys.add(dyn.ymask(m))
            nxt = [h]
        elif kind[j] == _OBS:
            ys.add(dyn.ymask(m))
            nxt = succ[j]
        elif kind[j] == _ACT:
            nxt = [next(t for t in succ[j] if state[t] == 1 and order[t] < order[j])]
        else:
            leaned = leaned or m in assume_win
            continue
        for t in nxt:
            if t not in seen:
                seen.add(t)
                work.append(t)
    return out, tuple(ys), leaned, inside


def trap_of(root, kind, succ, proj, masks, assume_lose, losing, via=None):
    """The merged readings of a trap below the root, and whether it rests on an assumption.

    A trap is a set of losing beliefs closed under "some reading stays inside"
    and "every action stays inside"; any such set without a goal loses (it lies
    outside the least fixpoint), so each observation belief keeps just one
    losing reading: the one showing the fewest observations. A belief lost by
    subsumption (``via``: it holds a lost belief) goes on into the one it holds:
    a trap through it is still one (a subset's rank never exceeds its superset's).
    """
    needed: set[int] = set()
    assumed = False
    seen = {root}
    work = [root]
    via = via or {}
    while work:
        i = work.pop()
        if i in via:
            nxt = [via[i]]
        elif kind[i] == _LOSE:
            assumed = assumed or masks[i] in assume_lose
            continue
        elif kind[i] == _OBS:
            _, j = min((proj[i][j].bit_count(), j) for j, t in enumerate(succ[i]) if losing(t))
            if proj[i][j].bit_count() > 1:
                needed.add(proj[i][j])
            nxt = [succ[i][j]]
        else:
            nxt = succ[i]
        for t in nxt:
            if t not in seen:
                seen.add(t)
                work.append(t)
    return tuple(sorted(needed)), assumed, {masks[i] for i in seen}
