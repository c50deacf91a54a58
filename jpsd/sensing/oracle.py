"""The lazy per-sensor check as an oracle (SPEC section 10): one sensor, its own beliefs.

:meth:`Oracle.decide` explores only the beliefs reachable under one sensor
(a family of Y-bitmasks; for the partition engine its blocks) and takes the
least fixpoint of SPEC section 4 over them. Observation belief B gets one
transition per distinct ``G ∩ Y(B) ≠ ∅`` — at most one per set, never
2^|Y(B)| — so a sensor is decided at any |Y| in milliseconds, whatever the
size of the all-sensors belief graph.

Invariants
----------
- World-level facts (classification, Y(B), successors) live in one
  :class:`~jpsd.sensing.dynamics.Dynamics` shared by every call: only the grouping of
  Y(B) into readings depends on the sensor.
- ``assume_lose`` / ``assume_win`` are belief masks the *caller* knows to
  lose / win under this sensor (SPEC section 10: a belief that loses under a
  sensor loses under every coarsening; one that wins, under every
  refinement). They are leaves here, so a wrong assumption gives a wrong
  verdict; :class:`Verdict` marks whether its trap rests on an assumption.
- A verdict's ``win`` and ``lose`` are exact for this sensor (given the
  assumptions), never guesses: ``lose`` holds only beliefs proved losing.
- Without stipulations only. With stipulations a finer sensor may reveal
  too much, so none of the monotonicity above holds.

Examples
--------
>>> from jpsd.world.examples import door
>>> o = Oracle(door())
>>> o.decide([0b01, 0b10]).sufficient, o.decide([0b11]).sufficient
(True, False)
>>> o.decide([0b11]).trap  # the merged reading that keeps the robot from its goal
(3,)
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from ..errors import TimeLimit, Undecided
from ..runtime.interrupts import check_memory
from ..world.model import World, require_plain
from . import beliefs as _beliefs
from .adversary import Trap, Win, adversary_search
from .beliefs import GOAL, LOSE, Dynamics, bits
from .families import Family, projections

# node kinds of one exploration
_WIN, _LOSE, _OBS, _ACT = 0, 1, 2, 3
#: lost (won) beliefs up to this size are indexed for subsumption; a query tries this many
_SUBSUME_SIZE = 64
_SUBSUME_TRIES = 256
#: one expansion in this many takes the largest frontier belief instead of the smallest:
#: the small ones find plans, the large ones the traps that refute a sensor (0: never)
_REFUTE_EVERY = 0
#: under a noisy sensor (overlapping readings) the adversary's search
#: (jpsd.sensing.adversary) first, this many beliefs deep (0: the plan search first). On
#: every check of the 32-colour world's upper-cover search it decided each one, 40x
#: faster than the plan search. Partitions keep the plan search alone: its traps choose,
#: at each belief, the smallest of all the losing readings it has met, so the cores the
#: partition search and optimize learn from them are stronger (on a harmful-walls random
#: 32x32 map optimize needed 408 cores with the adversary's traps, 315 without, and took
#: twice as long; on the maze it was 4x faster, docs/benchmarks.md)
_ADVERSARY_FIRST = 200_000
#: where it gives up, the plan search, which lets it try again, with more, once it has
#: built this many beliefs (then at 4x, 16x, ...) ...
_REFUTE_FROM = 4096
#: ... with this many times as many beliefs as the plan search has built (a belief costs
#: the adversary's search a few microseconds: several times less than the plan search)
_ADVERSARY_SHARE = 4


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

    def proved(self) -> dict[int, Proof]:
        """The won beliefs and how each was proved (``proofs``; empty if none)."""
        return self.proofs() if self.proofs is not None else {}

    @property
    def plan_masks(self) -> tuple[int, ...] | None:
        if callable(self.plan):
            self.plan = self.plan()
        return self.plan


class Oracle:
    """Decide sensors one at a time on their own lazily built belief graphs."""

    def __init__(
        self, world: World, dynamics: Dynamics | None = None, semantics: str = "strong"
    ) -> None:
        require_plain(world, "the oracle engine")
        if semantics not in ("strong", "almost-sure"):
            raise ValueError(f"semantics is strong or almost-sure, not {semantics!r}")
        self.world = world
        #: SPEC section 4 ("strong") or section 11 ("almost-sure")
        self.semantics = semantics
        self.dyn = dynamics or Dynamics(world)
        self.n = len(world.observations)
        self.calls = 0
        self.beliefs = 0  # summed over calls
        self.most_beliefs = 0  # the largest single sensor's graph
        self.undecided = 0  # checks that passed the belief bound undecided
        self.held_wins = 0  # beliefs won inside a won one, whose plan followed its holder's
        self.by_adversary = 0  # checks decided by the adversary's search (jpsd.sensing.adversary)
        self.sizes: list[int] = []  # beliefs built, per call
        self._last_walk: tuple | Callable[[], tuple] = ()
        self._last_trap: set[int] = set()
        self._last_via: dict[int, int] = {}
        #: one call stops with TimeLimit past this (time.monotonic()); the loop sets it
        self.deadline: float | None = None
        #: a plan search past this many beliefs is Undecided (None: --max-beliefs)
        self.bound: int | None = None
        #: almost-sure checks answered by a strong plan (no fixpoint needed), and by the
        #: fixpoint on the greedy policy's graph (not the sensor's whole graph)
        self.strong_plans = 0
        self.policy_plans = 0
        self.by_search = 0  # almost-sure checks the plan search decided (jpsd.sensing.surely)
        #: the sizes of the whole graphs probability one has built: half their median
        #: bounds the next check's policy graphs (a lattice search asks similar sensors)
        self._whole_sizes: list[int] = []
        #: the adversary's first search, this many beliefs (None: _ADVERSARY_FIRST, within
        #: ``bound``); a caller may give it more than the plan search, being cheaper
        self.adversary_budget: int | None = None

    def decide(
        self,
        sets: Sequence[int] | Family,
        assume_lose: Iterable[int] | set[int] = frozenset(),
        assume_win: Iterable[int] | set[int] = frozenset(),
        hints: dict[int, tuple[int, ...]] | None = None,
        replay: dict[int, tuple[int, ...]] | None = None,
    ) -> Verdict:
        """Does the sensor with these preimages (Y-bitmasks covering Y) suffice? ``sets``
        may be a :class:`~jpsd.sensing.families.Family` instead: its readings are found
        at each belief as the search meets it (none listed over all of Y).

        Under a noisy sensor, first the adversary's depth-first search
        (:mod:`jpsd.sensing.adversary`), up to ``_ADVERSARY_FIRST`` beliefs: it closes a
        trap on any belief it already holds, or one inside, so a near-blind sensor fails
        in a few hundred beliefs where the plan search below needed 0.9 M; it decides
        either way. If it gives up (and for partitions, always), a best-first AND-OR
        search for one plan over the sensor's lazy belief graph (SPEC section 10), not
        an exploration of all of it (a noisy sensor's adversary has another turn each
        time it has built 4x as many beliefs):

        - the frontier is ordered by belief size, then by the largest world
          distance to the goal of a vertex in it (smaller first, newest first
          among equals): the plan that localises the robot is found first;
        - wins and losses propagate up as soon as they are known (an action
          belief needs one winning successor, an observation belief every
          reading), and the search stops the moment the initial belief is
          decided;
        - a belief whose parents are all decided is not expanded (it cannot
          matter any more);
        - a belief holding a vertex from which the goal is unreachable loses
          at once, under every sensor;
        - subsumption: a belief holding a lost one loses; under a noisy sensor (readings
          that overlap: nested beliefs) a belief inside a won one wins, its plan playing
          the holder's choices on its own vertices (:func:`_plan_walk`).

        Winning in the order wins are found is a ranking (every win rests on
        earlier wins only), so the plan is acyclic: the least fixpoint of
        SPEC section 4. When the frontier runs out, the undecided beliefs
        reachable from the root through undecided beliefs form a trap (each
        keeps a successor inside or has every successor lost), so they lose:
        the verdict is exact, as :func:`~jpsd.sensing.exhaustive.decide_exhaustive`'s.

        ``hints`` (beliefs with what their proofs under a similar sensor rested on, as in
        :meth:`Verdict.proved`) order the adversary's choices, never its verdict;
        ``replay`` hands it beliefs whose readings it need not list (see
        :func:`~jpsd.sensing.adversary.adversary_search`).

        Under ``semantics="almost-sure"`` (SPEC section 11) the sensor's whole
        lazy graph is built and decided by :mod:`jpsd.sensing.almostsure` (assumptions
        are not used there: ignoring them is always sound).
        """
        check_memory("one sensor's check")
        dyn = self.dyn
        dyn.trim()
        family = sets if isinstance(sets, Family) else None
        if self.semantics == "almost-sure":
            if family is not None:
                raise ValueError("probability one needs an explicit cover, not a Family")
            return self._decide_almost_sure(sets)  # type: ignore[arg-type]
        self.calls += 1
        assume_lose = assume_lose if isinstance(assume_lose, set | frozenset) else set(assume_lose)
        assume_win = assume_win if isinstance(assume_win, set | frozenset) else set(assume_win)
        partition = family is None and sum(m.bit_count() for m in sets) == self.n  # type: ignore[union-attr]
        # overlapping readings give nested beliefs (a reading showing less: a subset): there
        # wins are worth indexing; on partitions it measured no gain (bench_plansearch)
        noisy = not partition
        blockof = [0] * self.n
        if partition:
            for m in sets:
                for y in bits(m):
                    blockof[y] = m
        doomed = dyn.doomed  # every belief holding one loses, whatever the sensor
        ids: dict[int, int] = {}
        masks: list[int] = []
        kind: list[int] = []
        state: list[int] = []  # 0 undecided, 1 won, 2 lost
        # what only some nodes have lives in dicts (a node is made far more often than
        # it is expanded): ``i in succ`` is "expanded"
        order: dict[int, int] = {}  # when a node won: the plan steps to earlier wins only
        succ: dict[int, list[int]] = {}  # distinct successor ids
        proj: dict[int, list[int]] = {}  # obs nodes: reading projections, parallel to ``step``
        step: dict[int, list[int]] = {}  # obs nodes: the successor of each projection
        preds: list[list[int]] = []
        need: dict[int, int] = {}  # obs: successors not yet won; act: not yet lost
        heap: list[tuple[int, float, int, int]] = []
        won = [0]  # the win counter
        # subsumption (SPEC section 10): a belief holding a lost belief loses. Lost
        # expanded beliefs are indexed by their lowest vertex; ``via`` names the
        # lost belief a subsumed one contains (the trap goes on through it)
        via: dict[int, int] = {}
        by_low: dict[int, list[int]] = {}
        lows = [0]

        def lost_inside(m: int) -> int:
            """A lost node whose belief lies inside ``m`` (-1: none found; bounded work)."""
            cand = m & lows[0]
            tried = 0
            while cand and tried < _SUBSUME_TRIES:
                low = cand & -cand
                cand ^= low
                for j in by_low[low]:
                    tried += 1
                    if not masks[j] & ~m:
                        return j
            return -1

        # and a belief inside a won one wins (its plan follows the larger one's): won
        # expanded beliefs are indexed by each of their vertices; ``wvia`` names the holder
        won_by_bit: dict[int, list[int]] = {}
        wvia: dict[int, int] = {}

        def won_over(m: int) -> int:
            """A won expanded node whose belief holds ``m`` (-1: none found; newest first)."""
            cands = won_by_bit.get(m & -m)
            if cands:
                for j in reversed(cands[-_SUBSUME_TRIES:]):
                    if not m & ~masks[j]:
                        return j
            return -1

        def index_won(i: int) -> None:
            m = masks[i]
            if m.bit_count() <= _SUBSUME_SIZE:
                while m:
                    low = m & -m
                    m ^= low
                    won_by_bit.setdefault(low, []).append(i)

        def node(m: int) -> int:
            i = ids.get(m)
            if i is not None:
                return i
            i = len(masks)
            ids[m] = i
            masks.append(m)
            if m in assume_win:
                k = _WIN
            elif m in assume_lose:
                k = _LOSE
            else:
                st = dyn.classify(m)[0]
                if st == GOAL:
                    k = _WIN
                elif st == LOSE or m & doomed:
                    k = _LOSE
                else:
                    k = _OBS if dyn.is_obs(m) else _ACT
                    if lows[0]:
                        j = lost_inside(m)
                        if j >= 0:
                            k = _LOSE
                            via[i] = j
                    if k != _LOSE and won_by_bit:
                        j = won_over(m)
                        if j >= 0 and kind[j] == k:
                            wvia[i] = j
                            kind.append(k)
                            state.append(1)
                            order[i] = won[0]
                            won[0] += 1
                            preds.append([])
                            return i
            kind.append(k)
            if k == _WIN:
                state.append(1)
                order[i] = won[0]
                won[0] += 1
            else:
                state.append(2 if k == _LOSE else 0)
            preds.append([])
            return i

        def index_lost(i: int) -> None:
            m = masks[i]
            if m.bit_count() <= _SUBSUME_SIZE:
                low = m & -m
                by_low.setdefault(low, []).append(i)
                lows[0] |= low

        def settle(i: int, s: int) -> None:
            """Node i is decided (1 won, 2 lost): pass it on to its parents."""
            state[i] = s
            if s == 1:
                order[i] = won[0]
                won[0] += 1
                if noisy:
                    index_won(i)
            elif kind[i] >= _OBS:
                index_lost(i)
            work = [i]
            while work:
                t = work.pop()
                st = state[t]
                for p in preds[t]:
                    if state[p]:
                        continue
                    obs = kind[p] == _OBS
                    if st == 1:
                        if obs:
                            need[p] -= 1
                            if need[p]:
                                continue
                        state[p] = 1
                        order[p] = won[0]
                        won[0] += 1
                        if noisy:
                            index_won(p)
                    else:
                        if not obs:
                            need[p] -= 1
                            if need[p]:
                                continue
                        state[p] = 2
                        index_lost(p)
                    work.append(p)

        farthest = dyn.farthest

        big: list[tuple[int, int]] = []  # the same frontier, largest first
        every = _REFUTE_EVERY

        def push(i: int) -> None:
            m = masks[i]
            size = m.bit_count()
            heapq.heappush(heap, (size, farthest(m), -i, i))
            if every:
                heapq.heappush(big, (-size, i))

        root = node(dyn.initial)
        deadline, bound, steps = self.deadline, self.bound or _beliefs.MAX_BELIEFS, 0
        if not state[root]:
            push(root)
        given = 0  # the adversary's largest budget so far
        if not state[root] and _ADVERSARY_FIRST and noisy:
            given = self.adversary_budget or min(_ADVERSARY_FIRST, bound)
            other = adversary_search(dyn, sets, given, assume_lose=assume_lose,
                                     assume_win=assume_win, deadline=deadline,
                                     hints=hints, replay=replay)  # fmt: skip
            if other is not None:
                return self._adversary(other, sets, 0, assume_win)
        refute_at = _REFUTE_FROM
        while (heap or big) and not state[root]:
            steps += 1
            if not steps & 63:  # one sensor's graph can be huge: bounded like any build
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeLimit("one sensor's check")
                if noisy and len(masks) >= refute_at:
                    # the adversary's turn again, with more than it had before
                    refute_at *= 4
                    share = min(_ADVERSARY_SHARE * len(masks), bound)
                    if share > given:
                        given = share
                        other = adversary_search(
                            dyn,
                            sets,
                            share,
                            assume_lose=assume_lose,
                            assume_win=assume_win,
                            deadline=deadline,
                            hints=hints,
                            replay=replay,
                        )
                        if other is not None:
                            return self._adversary(other, sets, len(masks), assume_win)
                if len(masks) > bound:
                    self.undecided += 1
                    raise Undecided(
                        f"one sensor's check passed {bound} beliefs undecided (--max-beliefs)"
                    )
            if every and big and (not heap or not steps % every):
                i = heapq.heappop(big)[1]
            else:
                i = heapq.heappop(heap)[3]
            if state[i] or i in succ:
                continue
            if i != root and all(state[p] for p in preds[i]):
                continue  # nothing undecided needs it (pushed again if something does)
            m = masks[i]
            if lows[0]:
                j = lost_inside(m)
                if j >= 0:  # a belief lost since this one was made lies inside it
                    via[i] = j
                    settle(i, 2)
                    continue
            if kind[i] == _OBS:
                ym = dyn.ymask(m)
                ps = proj[i] = []
                if partition:
                    rest = ym
                    while rest:
                        sub = blockof[(rest & -rest).bit_length() - 1] & ym
                        rest &= ~sub
                        ps.append(sub)
                elif family is not None:
                    ps.extend(family.every(ym))
                else:
                    seen = set()
                    for g in sets:
                        sub = g & ym
                        if sub and sub not in seen:
                            seen.add(sub)
                            ps.append(sub)
                step[i] = [node(dyn.after(m, sub)) for sub in ps]
                out = list(dict.fromkeys(step[i]))
            else:
                out = [node(t) for t in dyn.targets(m)]
            succ[i] = out
            for t in out:
                preds[t].append(i)
            if kind[i] == _OBS:
                if any(state[t] == 2 for t in out):
                    settle(i, 2)
                    continue
                need[i] = sum(1 for t in out if not state[t])
                if not need[i]:
                    settle(i, 1)
                    continue
            else:
                if any(state[t] == 1 for t in out):
                    settle(i, 1)
                    continue
                need[i] = sum(1 for t in out if not state[t])
                if not need[i]:
                    settle(i, 2)
                    continue
            for t in out:
                if not state[t] and t not in succ:
                    push(t)
        n_nodes = len(masks)
        self.beliefs += n_nodes
        self.most_beliefs = max(self.most_beliefs, n_nodes)
        self.sizes.append(n_nodes)
        if not state[root]:
            # the frontier ran out: what the root reaches through undecided beliefs is a trap
            work = [root]
            state[root] = 2
            while work:
                for t in succ.get(work.pop(), ()):
                    if not state[t]:
                        state[t] = 2
                        work.append(t)
        win = {masks[i] for i in range(n_nodes) if state[i] == 1}
        lose = {masks[i] for i in range(n_nodes) if state[i] == 2}
        if state[root] == 1:
            walk = (dyn, sets, root, masks, kind, succ, order, state, ids, wvia, assume_win)
            self._last_walk = walk  # the plan's beliefs, walked again only if asked
            self.held_wins += len(wvia)
            return Verdict(True, win, lose, _plan_masks(lambda: walk), None, n_nodes,
                           proofs=lambda: _proofs_of(walk))  # fmt: skip
        par = {i: step[i] if kind[i] == _OBS else out for i, out in succ.items()}
        trap, assumed, self._last_trap = trap_of(
            root, kind, par, proj, masks, assume_lose, lambda t: state[t] == 2, via
        )
        self._last_via = {masks[i]: masks[j] for i, j in via.items() if masks[i] in self._last_trap}
        return Verdict(False, win, lose, None, None if assumed else trap, n_nodes, trap)

    def _adversary(self, got: Trap | Win, sets, built: int, assume_win) -> Verdict:
        """The verdict of :func:`~jpsd.sensing.adversary.adversary_search`."""
        n_nodes = built + got.touched
        self.beliefs += n_nodes
        self.most_beliefs = max(self.most_beliefs, n_nodes)
        self.sizes.append(n_nodes)
        self.by_adversary += 1
        if isinstance(got, Win):
            self.held_wins += len(got.holder)
            memo: list[tuple] = []

            def walk() -> tuple:  # the plan's node arrays, made only if asked (growth asks)
                if not memo:
                    memo.append(walk_of_win(self.dyn, got, sets, assume_win))
                return memo[0]

            self._last_walk = walk

            return Verdict(True, got.won, got.lost, _plan_masks(walk), None, n_nodes,
                           proofs=lambda: proofs_of_win(self.dyn, got))  # fmt: skip
        self._last_trap = set(got.beliefs) | set(got.holds)
        self._last_via = dict(got.holds)
        return Verdict(False, got.won, set(self._last_trap), None,
                       None if got.assumed else got.merged, n_nodes, got.merged,
                       proofs=lambda: proofs_of_win(self.dyn, got))  # fmt: skip

    def _decide_almost_sure(self, sets: Sequence[int]) -> Verdict:
        """Probability one on the sensor's own graph, stopped as soon as the root is out.
        The trap is the merged readings a failure rests on: a finer partition that keeps
        each of them together fails too (what the partition search's cores need)."""
        from .almostsure import POLICY_WHOLE, doomed_readings, policy_then_whole
        from .beliefs import GraphTooLarge
        from .surely import search

        root = self.dyn.initial
        if root & self.dyn.doomed_surely:  # a start no sensor can save: no merge to blame
            self.calls += 1
            return Verdict(False, set(), {root}, None, (), 1, ())
        strong = self._strong_first(sets)
        if strong is not None:
            return strong
        self.calls += 1
        try:
            wholes = self._whole_sizes
            median = sorted(wholes)[len(wholes) // 2] if wholes else None
            budget = None if median is None else 0 if median < POLICY_WHOLE else median // 8
            got = search(self.world, sets, self.dyn, self.deadline)
            if got is not None:
                res, graph = got
                self.by_search += 1
            else:
                res, graph = policy_then_whole(self.world, sets, self.dyn, self.deadline,
                                               budget=budget)  # fmt: skip
                if not graph.policy:
                    wholes.append(len(graph))
        except GraphTooLarge as err:
            self.undecided += 1
            raise Undecided(f"one sensor's check: {err}") from None
        n_nodes = len(graph)
        self.beliefs += n_nodes
        self.most_beliefs = max(self.most_beliefs, n_nodes)
        self.sizes.append(n_nodes)
        masks = [b.mask for b in graph.beliefs]
        win = {masks[i] for i in res.winning}
        # an early verdict (almostsure.py stops once the root is out) proves only the root
        lose = set(masks) - win if win and not graph.policy else {masks[graph.initial]}
        if graph.optimistic:  # the unexplored taken as won: a loss is a loss, a win nothing
            lose, win = set(masks) - win, set()
        if res.sufficient:
            if graph.policy:
                self.policy_plans += 1
                lose = set()
            return Verdict(True, win, lose, None, None, n_nodes)
        # the merged readings the root's losing part uses: first, where a start vertex can
        # never reach the goal, its futures' readings alone (almostsure.doomed_readings).
        # Else every belief reachable from the root through beliefs not known to win. A
        # partition R finer than this one that keeps each of them together reads those
        # beliefs exactly as this one does, and the winning beliefs they lead to still win
        # under R (refinement is monotone), so R fails; so does every coarsening of R,
        # i.e. every partition keeping them together. With no winning region known (the
        # fixpoint stopped early) that is every belief reached.
        merged = doomed_readings(graph, sets)
        if merged is None:
            known = res.winning
            seen = {graph.initial}
            todo = [graph.initial]
            merged = set()
            while todo:
                b = graph.beliefs[todo.pop()]
                if b.is_obs:
                    merged.update(s for s in b.readings if s.bit_count() > 1)
                for t in b.successors():
                    if t not in seen and t not in known:
                        seen.add(t)
                        todo.append(t)
        return Verdict(False, win, lose, None, tuple(sorted(merged)), n_nodes)

    def _strong_first(self, sets: Sequence[int]) -> Verdict | None:
        """The strong plan search's verdict where it finds a plan (every strong plan
        reaches the goal with probability one, SPEC section 11), else None: its losses
        say nothing here, so only its wins are kept (they are won with probability one
        too). One plan from the root, not the sensor's whole belief-support graph.

        The exception is a sensor of one reading: the belief then follows one path
        whatever the world does, so chance gives the robot nothing the worst case does
        not, and "fails" is final, and the trap is that one reading (only the blind sensor keeps
        it together)."""
        if self.world.stipulations:
            return None
        self.semantics = "strong"
        try:
            got = self.decide(sets)
        except Undecided:  # past the bound in the worst case: the fixpoint may still decide
            self.undecided -= 1
            self.calls -= 1
            return None
        finally:
            self.semantics = "almost-sure"
        if not got.sufficient:
            if len(sets) == 1:  # one reading: the worst case's "fails" is final here too
                return Verdict(False, set(), {self.dyn.initial}, None, tuple(sets),
                               got.beliefs, tuple(sets))  # fmt: skip
            self.calls -= 1  # one question asked: the fixpoint counts it
            return None
        self.strong_plans += 1
        return Verdict(True, got.win, set(), got.plan, None, got.beliefs)

    def summary(self) -> dict[str, int]:
        """What the calls so far cost: the numbers ``stats`` reports."""
        sizes = sorted(self.sizes)
        return {
            "oracle_calls": self.calls,
            "beliefs_explored": self.beliefs,
            "median_beliefs_one_sensor": sizes[len(sizes) // 2] if sizes else 0,
            "most_beliefs_one_sensor": self.most_beliefs,
        }

    def trap_beliefs(self) -> set[int]:
        """The beliefs (masks) of the trap of the last losing :meth:`decide`: each
        observation belief keeps one losing reading, each action belief every action."""
        return set(self._last_trap)

    def plan_beliefs(self) -> tuple[set[int], dict[int, int]]:
        """The beliefs (masks) of the plan of the last winning :meth:`decide`, and those
        of them that play the plan of a larger one (mask -> that one's mask)."""
        walk = self._last_walk() if callable(self._last_walk) else self._last_walk
        out, _, _, inside = _plan_walk(*walk, beliefs=True, deadline=self.deadline)
        return out, inside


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
            subs = sets.every(ym) if isinstance(sets, Family) else projections(sets, ym)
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
