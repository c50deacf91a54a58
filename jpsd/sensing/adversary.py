"""The adversary's side of the per-sensor check: a small trap found by search, not by
exhausting the sensor's beliefs (SPEC section 10).

The plan search of :mod:`jpsd.sensing.oracle` proves a sensor fails only when its
frontier runs out, so a near-blind noisy sensor (readings such as "all but k14")
costs every belief an adversary can steer the robot to: 0.9 M beliefs on the
32-colour global-localisation world. A *trap* is a much smaller proof. Here a trap
is a set T of beliefs, the initial one among them, none a goal, such that

- each observation belief of T has one reading whose successor is *closed*;
- every successor of each action belief of T is closed;

where a belief is closed when it is in T, loses outright (a dead end, a vertex with no
path to the goal, an assumed loser) or holds a belief of T (a superset).

Invariants
----------
- Every belief of T loses. Suppose some wins, and take a winning one of least rank
  (the least fixpoint of SPEC section 4). Its closed successor (observation) or its
  winning successor (action) wins with a smaller rank; if that successor holds a
  belief of T, so does a subset, with rank no larger (a plan for a belief plays
  for any belief inside it). Either way a belief of T wins below the least rank.
- Closure on a belief still being searched is what makes T small (the adversary
  may keep the robot going round forever), and it is undone with it: a belief the
  search proves winning takes back every belief added to T after it, except the
  parts that rest on nothing still being searched (numbered search frames, as in
  Tarjan's algorithm and the local fixpoint checkers of Liu and Smolka): those are
  traps alone, kept for good.
- A belief the search gives up on wins, proved bottom-up from goals and from other
  such wins, never from a belief of T: the ``won`` set is exact, and each win rests
  on earlier ones only (its rank), so the wins read as an acyclic plan.
- A sensor that keeps each of the trap's merged readings inside one reading fails
  too: there the same beliefs see a reading at least as large, whose successor
  holds the one here.

Under a :class:`~jpsd.sensing.families.ConflictFamily` an observation belief lists its first
``FIRST_READINGS`` readings, and the rest only once all of those have won: a trap needs one
losing reading, so a coarse sensor whose first belief has 2^k readings is refuted on few.

An observation belief with many readings (and none whose successor is in the trap
already) first tries a *lemma*: the successor of ignoring the observation. Every
reading's successor lies inside it, so if it wins they all win, by subsumption, on one
plan: the 32-colour world's near-blind sufficient sensors have 200 readings at the start,
and a plan per reading made their proofs 30 000 beliefs. If it loses, that says nothing
of this belief (it is not one of its successors); its trap beliefs lose all the same,
so they stay in the trap like any others, and the readings are searched as before.
Each world keeps the lemma's record (``Dynamics.lemma_record``); where it loses more
than twice per win (harmful walls: 1 win in 5) it is tried once in 16 times only.

Depth first, the adversary's choice at an observation belief goes first to a
successor already in the trap, then to the largest one (the robot knows least
there); at an action belief the smallest successor goes first (the likeliest to
escape: the search learns soonest that this belief wins). It decides either way: a
trap, or, when the initial belief itself is proved winning, a plan. It is bounded
(``budget`` beliefs touched), and past that gives up.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import chain

from ..errors import TimeLimit
from .beliefs import GOAL, LOSE, Dynamics
from .families import ConflictFamily
from .families import projections as set_projections
from .subsume import Holders, Inside

#: a subsumption query tries at most this many candidates ...
_TRIES = 256
#: ... and one for a win holding a belief, this many (the latest wins first): hard
#: 32-colour seed 3's growth touched 0.88 M beliefs instead of 0.99 M with 256, in a
#: sixth less time; 4096 saved almost none more
_WON_TRIES = 1024
#: under a :class:`~jpsd.sensing.families.ConflictFamily`, an observation belief lists this many
#: readings before its search goes on; the rest come one at a time, as needed
FIRST_READINGS = 32
#: an observation belief with this many readings (or a family's, listed lazily) first
#: tries the lemma "ignore this observation" (0: never). A near-blind sufficient sensor
#: of a 32-colour map: 35 000 beliefs, 57 000 without; from 8 on it gained less
LEMMA = 4
#: ... while on this world it has lost at most this many times per win (else one in
#: ``LEMMA_PROBE`` is tried): with harmful walls it won 1 in 5 and cost a fifth more
#: time; on the benign-wall maps it wins 1 in 2 to 3 in 4
LEMMA_ODDS = 2
LEMMA_PROBE = 16


@dataclass
class Trap:
    """A refutation: the trap's beliefs, the superset successors that close on one of
    them (``holds``: successor -> the trap belief inside it), the merged readings the
    observation beliefs keep, and whether it rests on an assumed loser."""

    beliefs: list[int]
    holds: dict[int, int]
    merged: tuple[int, ...]
    assumed: bool
    won: set[int] = field(default_factory=set)
    touched: int = 0
    #: how each belief of ``won`` won, as in :class:`Win` (its wins are exact too)
    why: dict[int, list[int]] = field(default_factory=dict)
    holder: dict[int, int] = field(default_factory=dict)
    by_lemma: dict[int, int] = field(default_factory=dict)


@dataclass
class Win:
    """The initial belief wins: every win the search proved, with how (its plan:
    :func:`jpsd.sensing.oracle.walk_of_win`), and the beliefs touched."""

    rank: dict[int, int]
    why: dict[int, list[int]]
    holder: dict[int, int]
    won: set[int]
    touched: int = 0
    #: beliefs proved lost on the way (trap parts that rest on nothing still open)
    lost: set[int] = field(default_factory=set)
    #: observation beliefs won by the lemma "ignore this observation", each with the
    #: belief that lemma won: every reading's successor lies inside it, under any sensor.
    #: (Those whose lemma had won already have no ``why``: their readings were never
    #: listed; :func:`~jpsd.sensing.oracle.walk_of_win` lists them for a plan.)
    by_lemma: dict[int, int] = field(default_factory=dict)
    #: lemmas searched and won on the way (each one plan for all the readings of its
    #: observation belief)
    lemmas: int = 0


def adversary_search(
    dyn: Dynamics,
    sets: Sequence[int] | ConflictFamily,
    budget: int,
    *,
    assume_lose: set[int] | frozenset[int] = frozenset(),
    assume_win: set[int] | frozenset[int] = frozenset(),
    deadline: float | None = None,
    hints: Mapping[int, Sequence[int]] | None = None,
    root: int | None = None,
    replay: Mapping[int, Sequence[int]] | None = None,
) -> Trap | Win | None:
    """The sensor ``sets`` (Y-bitmasks, or a :class:`ConflictFamily` read lazily) decided depth
    first from the adversary's side: a :class:`Trap` (it fails), a :class:`Win` (the
    search ran out: it suffices), or None (more than ``budget`` beliefs touched).

    ``assume_lose`` / ``assume_win``: beliefs known to lose / win under this sensor
    (leaves here; a verdict resting on them says so, as :mod:`jpsd.sensing.oracle`'s).
    ``hints``: beliefs won under a similar sensor, each with what its proof rested on
    (:meth:`~jpsd.sensing.oracle.Verdict.proved`); the search tries those choices first
    (an action belief's winning successor; the lemma only where it won), so a proof that
    still holds is found again at once. Hints change the order only, never the verdict.
    ``root``: the belief decided (the initial belief unless given).
    ``replay``: observation beliefs whose readings here are those of a proof the caller
    holds, each with the successors of all of them (a proof's rests): searched on those,
    none of its readings listed (one is looked up only when it closes, for the trap's
    merged readings). Growth trials re-prove thousands of such beliefs: a seventh faster.
    """
    if deadline is not None and time.monotonic() > deadline:
        raise TimeLimit("one sensor's check")
    doomed = dyn.doomed  # every belief holding one loses, whatever the sensor
    never = 1 << 62  # "rests on no belief still being searched"
    # the trap so far, in the order beliefs joined it. Search frames are numbered as they
    # open (an open frame's ancestors have smaller numbers). A trap belief rests on the
    # frame whose search it joined (``rests``); a closed frame passes that on to the
    # shallowest open frame its closures reached (``passes``), or to none. A belief that
    # rests on no open frame is ``sure``: its part of the trap is a trap alone, and it is
    # never taken back
    order: list[int] = []
    in_trap: set[int] = set()
    sure: set[int] = set()
    rests: dict[int, int] = {}
    passes: dict[int, int] = {}
    open_frames: set[int] = set()
    in_trap_index = Inside(_TRIES)  # trap beliefs, asked for one inside a belief
    chosen: dict[int, int] = {}  # observation belief -> the reading it keeps
    won: set[int] = set()
    won_index = Holders(_WON_TRIES)  # this search's wins, asked for one holding a belief
    # how each win was proved, for the plan: its rank (goals 0), the successors it rests
    # on (an observation belief: every reading's; an action belief: the winning one),
    # and for a belief inside a win, that win (its plan plays the holder's choices)
    rank: dict[int, int] = {}
    why: dict[int, list[int]] = {}
    holder: dict[int, int] = {}
    touched = 0

    def add(m: int, is_sure: bool = False) -> None:
        if m not in in_trap:
            in_trap.add(m)
            order.append(m)
            in_trap_index.add(m)
            if is_sure:
                sure.add(m)

    def rollback(mark: int) -> None:
        """Take back every belief that joined since ``mark`` and is not sure."""
        kept = []
        while len(order) > mark:
            m = order.pop()
            if m in sure:
                kept.append(m)
                continue
            in_trap.discard(m)
            in_trap_index.remove(m)
            chosen.pop(m, None)
            rests.pop(m, None)
        order.extend(reversed(kept))

    def rest_of(t: int) -> int:
        """The open frame a closure on trap belief ``t`` rests on (``never``: none)."""
        if t in sure:
            return never
        fid = rests.get(t, never)
        while fid != never and fid not in open_frames:
            fid = passes[fid]
        return fid

    def holds_one(m: int) -> int:
        """A trap belief inside ``m`` (0: none found), a sure one if met first."""
        return in_trap_index.find(m, sure)

    def inside_won(m: int) -> bool:
        j = won_index.find(m)
        if j:
            # the first holder only: it won before the first belief resting on m, so the
            # plan stays acyclic (a later, higher-ranked holder could lead back)
            holder.setdefault(m, j)
            return True
        return False

    def win(m: int, rests_on: list[int]) -> None:
        won.add(m)
        rank[m] = len(rank) + 1
        why[m] = rests_on
        won_index.add(m)

    def leaf(m: int) -> int | None:
        """-1: wins; else closed, resting on that open frame (``never``: on none); None:
        to be searched."""
        if m in in_trap:
            return rest_of(m)
        st = dyn.classify(m)[0]
        if st == GOAL or m in assume_win:
            return -1
        if st == LOSE or m & doomed or m in assume_lose:
            add(m, is_sure=True)
            return never
        if m in won or inside_won(m):
            return -1
        t = holds_one(m)
        if t:
            return rest_of(t)
        if LEMMA and dyn.is_obs(m):
            # the lemma, free: the successor of ignoring this observation has won already
            # (every reading's successor lies inside it), so its readings are not listed
            blind = dyn.after(m, dyn.ymask(m))
            if blind != m and (
                blind in won
                or blind in assume_win
                or dyn.classify(blind)[0] == GOAL
                or inside_won(blind)
            ):
                win(m, [])
                by_lemma[m] = blind
                return -1
        return None

    family = sets if isinstance(sets, ConflictFamily) else None
    lazy: dict[int, Iterator[int]] = {}  # observation belief -> its readings not yet listed

    def projections(m: int) -> list[int]:
        ym = dyn.ymask(m)
        if family is not None:
            return family.cached(ym) or []
        return set_projections(sets, ym)  # type: ignore[arg-type]

    def options(m: int) -> list[int]:
        more = None
        lemma.discard(m)  # (a belief searched again decides afresh)
        again = replay.get(m) if replay is not None else None
        if again is not None:
            # the successors of every reading, as the caller's proof lists them (its
            # readings here are the same): none is listed unless one closes. In the
            # order of the others (below)
            chosen_of.pop(m, None)
            opts = sorted(again, key=lambda t: (t not in in_trap, -t.bit_count()))
        elif dyn.is_obs(m):
            if family is not None:
                subs, more = family.readings(dyn.ymask(m), FIRST_READINGS)
                if more is not None:
                    lazy[m] = more
            else:
                subs = projections(m)
            succ = {s: dyn.after(m, s) for s in subs}
            # (a successor holding a trap belief is found when it is visited: a look
            # per successor here cost more than the search saved)
            ranked = sorted(
                succ.items(),
                key=lambda st: (st[1] not in in_trap, -st[1].bit_count()),
            )
            chosen_of[m] = [s for s, _ in ranked]
            opts = [t for _, t in ranked]
        if again is not None or dyn.is_obs(m):
            if (
                LEMMA
                and (len(opts) >= LEMMA or more is not None)
                and opts[0] not in in_trap
                and lemma_pays()
            ):
                # the lemma: the robot ignores this observation. Every reading's successor
                # lies inside that one, so if it wins they all win (by subsumption, one
                # plan for all); if it loses, nothing follows and the readings go on
                blind = dyn.after(m, dyn.ymask(m))
                if blind not in opts and (not hints or m not in hints or blind in hints):
                    lemma.add(m)
                    if m in chosen_of:
                        chosen_of[m].insert(0, 0)
                    opts.insert(0, blind)
            return opts
        # every action must stay closed: the ones likeliest to escape go first (the one
        # that won here before, first of all)
        out = sorted(dyn.targets(m), key=lambda t: (t.bit_count(), dyn.farthest(t)))
        if hints:
            was = hints.get(m)
            if was and len(was) == 1 and was[0] in out and out[0] != was[0]:
                out.remove(was[0])
                out.insert(0, was[0])
        return out

    chosen_of: dict[int, list[int]] = {}

    def reading_to(m: int, t: int) -> int:
        """A reading of observation belief ``m`` whose successor is ``t`` (replayed
        beliefs list none until one closes), listed only as far as that one."""
        if family is None:
            return next(s for s in projections(m) if dyn.after(m, s) == t)
        subs, more = family.readings(dyn.ymask(m), FIRST_READINGS)
        return next(s for s in chain(subs, more or ()) if dyn.after(m, s) == t)

    def few_readings(m: int) -> list[int]:
        """A replayed belief's readings if there are at most ``FIRST_READINGS``, as a belief
        searched on its own readings has them listed (else none)."""
        if family is None:
            return projections(m)
        subs, more = family.readings(dyn.ymask(m), FIRST_READINGS)
        return subs if more is None else []

    record = dyn.lemma_record

    def lemma_pays() -> bool:
        """Does the lemma win often enough on this world? (Where it mostly loses, as on
        maps with harmful walls, each loss is a search of a larger belief for nothing:
        one in ``LEMMA_PROBE`` is still tried, so the record keeps up.)"""
        if record[0] * LEMMA_ODDS >= record[1]:
            return True
        record[2] += 1
        return not record[2] % LEMMA_PROBE

    lemma: set[int] = set()  # observation beliefs whose first option is the lemma
    by_lemma: dict[int, int] = {}  # beliefs whose lemma won -> the belief it won
    lemmas = [0]  # lemmas searched and won
    # frames: [belief, successors, next index, mark, is observation, number, rests on]
    stack: list[list] = []
    frames = [0]

    def push(m: int) -> None:
        fid = frames[0]
        frames[0] += 1
        open_frames.add(fid)
        mark = len(order)
        add(m)
        rests[m] = fid
        stack.append([m, options(m), 0, mark, dyn.is_obs(m), fid, never])

    def settle(f: list, closed: bool) -> int:
        """Frame ``f`` is done: closed (it joins the trap for good if it rests on nothing
        above it) or won. Returns what its parent reads: as :func:`leaf`."""
        m, opts, i, mark, obs, fid, low = f
        stack.pop()
        open_frames.discard(fid)
        lazy.pop(m, None)
        if not closed:
            rollback(mark)
            # (a lemma's win lists no readings: walk_of_win lists them for a plan)
            win(
                m,
                ([] if m in by_lemma else opts[1:] if m in lemma else opts)
                if obs
                else [opts[i - 1]],
            )
            return -1
        if low >= fid:  # its part of the trap holds alone
            passes[fid] = never
            for t in order[mark:]:
                sure.add(t)
                rests.pop(t, None)
            return never
        passes[fid] = low
        return low

    root = dyn.initial if root is None else root
    res = leaf(root)
    if res is None:
        push(root)
    while stack:
        f = stack[-1]
        m, opts, i, mark, obs, d, low = f
        if res is not None and i == 1 and obs and m in lemma:
            # the lemma's answer: a win wins every reading at once (each one's successor
            # lies inside the lemma's belief: none is looked at), a loss says nothing
            record[res >= 0] += 1
            if res < 0:
                by_lemma[m] = opts[0]
                lemmas[0] += 1
                res = settle(f, False)
                continue
        elif res is not None and i:  # the answer for opts[i - 1]
            if res >= 0:
                f[6] = min(low, res)
                if obs:
                    got = chosen_of.get(m)
                    chosen[m] = got[i - 1] if got is not None else reading_to(m, opts[i - 1])
                    res = settle(f, True)
                    continue
            elif not obs:
                res = settle(f, False)
                continue
        if i == len(opts):
            more = lazy.get(m) if obs else None
            s = next(more, None) if more is not None else None
            if s is None:
                res = settle(f, not obs)  # observation: every reading won; action: none did
                continue
            opts.append(dyn.after(m, s))  # a lazy belief's next reading
            chosen_of[m].append(s)
        f[2] = i + 1
        touched += 1
        if touched > budget:
            return None
        if not touched & 255 and deadline is not None and time.monotonic() > deadline:
            raise TimeLimit("one sensor's check")
        res = leaf(opts[i])
        if res is None:
            push(opts[i])
    if res < 0:
        return Win(rank, why, holder, won, touched, sure,
                   {m: h for m, h in by_lemma.items() if m in won}, lemmas[0])  # fmt: skip
    # each observation belief keeps, of its readings that stay closed, the one showing
    # fewest observations (the search took the largest): the merged readings are the
    # core a failure hands on, and the fewer and smaller they are, the more it blocks
    for m in chosen:
        # (a replayed belief's readings were listed by no one: listed here, as far as
        # they would have been had it not been replayed)
        for p in few_readings(m) if replay and m in replay else projections(m):
            if p.bit_count() < chosen[m].bit_count():
                t = dyn.after(m, p)
                lost = dyn.classify(t)[0] == LOSE or t & doomed or t in assume_lose
                if t in in_trap or lost or holds_one(t):
                    chosen[m] = p
    # the trap the root needs (sure parts of searches that failed stay in ``order``)
    holds: dict[int, int] = {}
    keep = [root]
    seen = {root}
    for m in keep:
        if m in chosen:
            nxt = [dyn.after(m, chosen[m])]
        elif dyn.classify(m)[0] == LOSE or m & doomed or m in assume_lose:
            continue
        else:
            nxt = list(dyn.targets(m))
        for t in nxt:
            lost = dyn.classify(t)[0] == LOSE or t & doomed or t in assume_lose
            if t not in in_trap and not lost:  # (a belief lost outright is a leaf of it)
                # an unbounded look: the search's bounded one met a smaller trap
                inside = next(h for h in order if not h & ~t)
                holds[t] = inside
                t = inside
            if t not in seen:
                seen.add(t)
                keep.append(t)
    merged = tuple(sorted({chosen[m] for m in keep if m in chosen and chosen[m].bit_count() > 1}))
    assumed = any(m in assume_lose for m in keep)
    return Trap(keep, holds, merged, assumed, won, touched, why, holder,
                {m: h for m, h in by_lemma.items() if m in won})  # fmt: skip
