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
from collections.abc import Iterable, Sequence

from ..errors import TimeLimit, Undecided
from ..runtime.interrupts import check_memory
from ..world.model import World, require_plain
from . import beliefs as _beliefs
from .adversary import Trap, Win, adversary_search
from .attractor import Attractor
from .beliefs import Dynamics
from .families import ConflictFamily, Readings
from .subsume import Holders, Inside
from .verdicts import (  # noqa: F401 - Proof, Verdict and trap_of: read from here too
    _ACT,
    _LOSE,
    _OBS,
    _WIN,
    Proof,
    Verdict,
    _plan_masks,
    _plan_walk,
    _proofs_of,
    node_kind,
    proofs_of_win,
    trap_of,
    walk_of_win,
)

#: lost (won) beliefs up to this size are indexed for subsumption; a query tries this many
_SUBSUME_SIZE = 64
_SUBSUME_TRIES = 256
#: one expansion in this many takes the largest frontier belief instead of the smallest:
#: the small ones find plans, the large ones the traps that refute a sensor (0: never)
REFUTE_EVERY = 0
#: under a noisy sensor (overlapping readings) the adversary's search
#: (jpsd.sensing.adversary) first, this many beliefs deep (0: the plan search first). On
#: every check of the 32-colour world's upper-cover search it decided each one, 40x
#: faster than the plan search. Partitions keep the plan search alone: its traps choose,
#: at each belief, the smallest of all the losing readings it has met, so the cores the
#: partition search and optimize learn from them are stronger (on a harmful-walls random
#: 32x32 map optimize needed 408 cores with the adversary's traps, 315 without, and took
#: twice as long; on the maze it was 4x faster, docs/history.md)
ADVERSARY_FIRST = 200_000
#: where it gives up, the plan search, which lets it try again, with more, once it has
#: built this many beliefs (then at 4x, 16x, ...) ...
REFUTE_FROM = 4096
#: ... with this many times as many beliefs as the plan search has built (a belief costs
#: the adversary's search a few microseconds: several times less than the plan search)
ADVERSARY_SHARE = 4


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
        #: one call stops with TimeLimit past this (time.monotonic()); the loop sets it
        self.deadline: float | None = None
        #: a plan search past this many beliefs is Undecided (None: --max-beliefs)
        self.bound: int | None = None
        #: almost-sure checks answered by a strong plan (no fixpoint needed)
        self.strong_plans = 0
        self.by_search = 0  # almost-sure checks the plan search decided (jpsd.sensing.surely)
        self._too_large = 0  # sensors in a row whose whole graph was not small (surely_oracle.py)
        #: probability one's verdicts by sensor (sorted sets): a lattice search asks the
        #: same sensor again (the hitting sets' seed after growth found it), and each
        #: may take a plan of 10^4 beliefs
        self.verdicts: dict[tuple[int, ...], Verdict] = {}
        #: probability one's searches stopped at a budget below the lattice's, by sensor:
        #: asked again with more, they go on (:func:`~jpsd.sensing.surely.search`)
        self.paused: dict[tuple[int, ...], dict] = {}
        #: the adversary's first search, this many beliefs (None: ADVERSARY_FIRST, within
        #: ``bound``); a caller may give it more than the plan search, being cheaper
        self.adversary_budget: int | None = None

    def decide(
        self,
        sets: Sequence[int] | ConflictFamily,
        assume_lose: Iterable[int] | set[int] = frozenset(),
        assume_win: Iterable[int] | set[int] = frozenset(),
        hints: dict[int, tuple[int, ...]] | None = None,
        replay: dict[int, tuple[int, ...]] | None = None,
    ) -> Verdict:
        """Does the sensor with these preimages (Y-bitmasks covering Y) suffice? ``sets``
        may be a :class:`~jpsd.sensing.families.ConflictFamily` instead: its readings are found
        at each belief as the search meets it (none listed over all of Y).

        Under a noisy sensor, first the adversary's depth-first search
        (:mod:`jpsd.sensing.adversary`), up to ``ADVERSARY_FIRST`` beliefs: it closes a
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

        Wins and losses propagate through two backward attractors
        (:class:`~jpsd.sensing.attractor.Attractor`, the one the exhaustive twin and the
        winning region use), and wins join at ranks that never fall as the search goes on:
        every win rests on lower ranks only, so the plan is acyclic (the least fixpoint of
        SPEC section 4). When the frontier runs out, the undecided beliefs
        reachable from the root through undecided beliefs form a trap (each
        keeps a successor inside or has every successor lost), so they lose:
        the verdict is exact, as :func:`~jpsd.sensing.exhaustive.decide_exhaustive`'s.

        ``hints`` (beliefs with what their proofs under a similar sensor rested on, as in
        :meth:`Verdict.proved`) order the adversary's choices, never its verdict;
        ``replay`` hands it beliefs whose readings it need not list (see
        :func:`~jpsd.sensing.adversary.adversary_search`).

        Under ``semantics="almost-sure"`` (SPEC section 11): the strong plan first, the
        sensor's whole graph where it is small, then the plan search of
        :mod:`jpsd.sensing.surely` within a budget
        (:func:`~jpsd.sensing.surely_oracle.oracle_verdict`; the assumptions are leaves
        of the plan search, where a win resting on them carries no plan of its own).
        Its naive twin is
        :func:`~jpsd.sensing.exhaustive.decide_exhaustive` under either semantics.
        """
        check_memory("one sensor's check")
        dyn = self.dyn
        dyn.trim()
        family = sets if isinstance(sets, ConflictFamily) else None
        if self.semantics == "almost-sure":
            if family is not None:
                raise ValueError("probability one needs an explicit cover, not a ConflictFamily")
            return self._decide_almost_sure(sets, assume_lose, assume_win)  # type: ignore[arg-type]
        self.calls += 1
        assume_lose = assume_lose if isinstance(assume_lose, set | frozenset) else set(assume_lose)
        assume_win = assume_win if isinstance(assume_win, set | frozenset) else set(assume_win)
        readings = Readings(sets, self.n)
        partition = readings.partition
        # overlapping readings give nested beliefs (a reading showing less: a subset): there
        # wins are worth indexing; on partitions it measured no gain (bench_plansearch)
        noisy = not partition
        doomed = dyn.doomed  # every belief holding one loses, whatever the sensor
        ids: dict[int, int] = {}
        masks: list[int] = []
        kind: list[int] = []
        state: list[int] = []  # 0 undecided, 1 won, 2 lost
        # what only some nodes have lives in dicts (a node is made far more often than
        # it is expanded): ``i in succ`` is "expanded"
        succ: dict[int, list[int]] = {}  # distinct successor ids
        proj: dict[int, list[int]] = {}  # obs nodes: reading projections, parallel to ``step``
        step: dict[int, list[int]] = {}  # obs nodes: the successor of each projection
        preds: list[list[int]] = []
        # wins and losses propagate up through one backward attractor each (SPEC section
        # 4's fixpoint, met lazily): a node's counts are set when it is expanded (an
        # observation belief needs every successor won, one lost; an action belief one
        # won, every one lost), before it is among its successors' ``preds``. Wins join
        # at ranks that never fall as the search goes on, so a win rests on lower ranks
        # only: the plan steps down (``wins.rank`` is the plan walk's order)
        wins = Attractor(preds, ())
        losses = Attractor(preds, ())
        order, wmiss, lmiss, lrank = wins.rank, wins.missing, losses.missing, losses.rank
        top = [0]  # the highest win rank so far
        heap: list[tuple[int, float, int, int]] = []
        # subsumption (SPEC section 10): a belief holding a lost belief loses. Lost
        # expanded beliefs are indexed by their lowest vertex; ``via`` names the
        # lost belief a subsumed one contains (the trap goes on through it)
        via: dict[int, int] = {}
        lost_index = Inside(_SUBSUME_TRIES)

        def lost_inside(m: int) -> int:
            """A lost node whose belief lies inside ``m`` (-1: none found; bounded work)."""
            t = lost_index.find(m)
            return ids[t] if t else -1

        # and a belief inside a won one wins (its plan follows the larger one's): won
        # expanded beliefs are indexed by each of their vertices; ``wvia`` names the holder
        won_index = Holders(_SUBSUME_TRIES)
        wvia: dict[int, int] = {}

        def won_over(m: int) -> int:
            """A won expanded node whose belief holds ``m`` (-1: none found; newest first)."""
            t = won_index.find(m)
            return ids[t] if t else -1

        def node(m: int) -> int:
            i = ids.get(m)
            if i is not None:
                return i
            i = len(masks)
            ids[m] = i
            masks.append(m)
            k = node_kind(dyn, m, assume_win, assume_lose, doomed)
            s = 1 if k == _WIN else 2 if k == _LOSE else 0
            if k >= _OBS:
                if lost_index:
                    j = lost_inside(m)
                    if j >= 0:
                        k, s = _LOSE, 2
                        via[i] = j
                if not s and won_index:
                    j = won_over(m)
                    if j >= 0 and kind[j] == k:
                        wvia[i] = j
                        s = 1
            kind.append(k)
            state.append(s)
            preds.append([])
            wmiss.append(0)
            lmiss.append(0)
            wins.by.append(-1)
            losses.by.append(-1)
            # a leaf: a goal (or assumed winner) rests on nothing, a belief inside a
            # win on its holder (so above it)
            order.append(0 if k == _WIN else top[0] + 1 if s == 1 else -1)
            lrank.append(0 if s == 2 else -1)
            if s == 1 and k != _WIN:
                top[0] += 1
            return i

        def settle(i: int, s: int) -> None:
            """Node i is decided (1 won, 2 lost): pass it on to its parents."""
            if s == 1:
                joined = wins.add((i,), top[0] + 1)
                top[0] = order[joined[-1]]
                for p in joined:
                    state[p] = 1
                    if noisy and masks[p].bit_count() <= _SUBSUME_SIZE:
                        won_index.add(masks[p])
            else:
                for p in losses.add((i,)):
                    state[p] = 2
                    if kind[p] >= _OBS and masks[p].bit_count() <= _SUBSUME_SIZE:
                        lost_index.add(masks[p])

        farthest = dyn.farthest

        big: list[tuple[int, int]] = []  # the same frontier, largest first
        every = REFUTE_EVERY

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
        if not state[root] and ADVERSARY_FIRST and noisy:
            given = self.adversary_budget or min(ADVERSARY_FIRST, bound)
            other = adversary_search(dyn, sets, given, assume_lose=assume_lose,
                                     assume_win=assume_win, deadline=deadline,
                                     hints=hints, replay=replay)  # fmt: skip
            if other is not None:
                return self._adversary(other, sets, 0, assume_win)
        refute_at = REFUTE_FROM
        while (heap or big) and not state[root]:
            steps += 1
            if not steps & 63:  # one sensor's graph can be huge: bounded like any build
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeLimit("one sensor's check")
                if noisy and len(masks) >= refute_at:
                    # the adversary's turn again, with more than it had before
                    refute_at *= 4
                    share = min(ADVERSARY_SHARE * len(masks), bound)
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
            if lost_index:
                j = lost_inside(m)
                if j >= 0:  # a belief lost since this one was made lies inside it
                    via[i] = j
                    settle(i, 2)
                    continue
            if kind[i] == _OBS:
                ym = dyn.ymask(m)
                ps = proj[i] = readings.at(ym)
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
                wmiss[i] = left = sum(1 for t in out if not state[t])
                lmiss[i] = 1
                if not left:
                    settle(i, 1)
                    continue
            else:
                if any(state[t] == 1 for t in out):
                    settle(i, 1)
                    continue
                lmiss[i] = left = sum(1 for t in out if not state[t])
                wmiss[i] = 1
                if not left:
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
            self.held_wins += len(wvia)
            return Verdict(True, win, lose, _plan_masks(lambda: walk), None, n_nodes,
                           proofs=lambda: _proofs_of(walk), walk=walk)  # fmt: skip
        par = {i: step[i] if kind[i] == _OBS else out for i, out in succ.items()}
        trap, assumed, beliefs = trap_of(
            root, kind, par, proj, masks, assume_lose, lambda t: state[t] == 2, via
        )
        held = {masks[i]: masks[j] for i, j in via.items() if masks[i] in beliefs}
        return Verdict(False, win, lose, None, None if assumed else trap, n_nodes, trap,
                       trap_beliefs=beliefs, held=held)  # fmt: skip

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

            return Verdict(True, got.won, got.lost, _plan_masks(walk), None, n_nodes,
                           proofs=lambda: proofs_of_win(self.dyn, got), walk=walk)  # fmt: skip
        beliefs = set(got.beliefs) | set(got.holds)
        return Verdict(False, got.won, set(beliefs), None,
                       None if got.assumed else got.merged, n_nodes, got.merged,
                       proofs=lambda: proofs_of_win(self.dyn, got), trap_beliefs=beliefs,
                       held=dict(got.holds))  # fmt: skip

    def _decide_almost_sure(self, sets: Sequence[int], assume_lose=(), assume_win=()) -> Verdict:
        """Probability one: :func:`jpsd.sensing.surely_oracle.oracle_verdict`."""
        from .surely_oracle import oracle_verdict

        return oracle_verdict(self, sets, assume_lose, assume_win)

    def summary(self) -> dict[str, int]:
        """What the calls so far cost: the numbers ``stats`` reports."""
        sizes = sorted(self.sizes)
        return {
            "oracle_calls": self.calls,
            "beliefs_explored": self.beliefs,
            "median_beliefs_one_sensor": sizes[len(sizes) // 2] if sizes else 0,
            "most_beliefs_one_sensor": self.most_beliefs,
        }
