"""Probability one as a search for one plan from the root (SPEC section 11, issue 47).

The almost-sure check used to build a sensor's whole belief-support graph (millions of
beliefs on a slippery map) to run the nested fixpoint once. Here the fixpoint runs on the
beliefs explored so far, the way LAO* runs value iteration on its explored graph:

1. Every explored belief has its successors; every unexplored one it leads to (the
   *frontier*) counts as won at an optimistic rank (twice its farthest goal distance).
2. The fixpoint of SPEC section 11 on that graph gives each belief a rank (steps to a
   goal belief or a frontier one along some outcome, every outcome staying in the
   region Z). A belief outside Z loses whatever the frontier holds: if the root is
   outside, the sensor fails.
3. The plan picks, at each action belief, the successor of least rank (a new one: the
   nearest to the goal, fewest vertices first). The beliefs it reaches from the root
   that are unexplored are explored next, up to as many as are explored already, each
   new action belief following its own pick, so a plan that walks toward the goal is
   explored in one round.
4. When the plan reaches no unexplored belief, every belief it reaches is in Z and has
   an outcome one rank lower: a plan with probability one on beliefs.
5. Subsumption: a new belief inside an explored belief of Z of its kind is not explored;
   the robot forgets into the smallest such and plays its plan (``_Search.rep``;
   :class:`BeliefGraph`'s ``rep`` sends every edge into it there). Knowing less never
   helps, so a win is a win; where the larger belief leaves Z, or the root loses while
   any belief is forgotten into one not known to win, those beliefs are explored after
   all and never forgotten again. On the slippery room map the 2-reading sensor's plan
   falls from 25,000 beliefs to 1,700 (33 s to 6 s).

Invariants
----------
- Sound both ways, complete: a frontier belief assumed won only helps the robot, so a
  loss is a loss (re-checked by the pair fixpoint of :mod:`jpsd.sensing.almostsure` on
  the explored graph with the frontier as goal leaves); a plan is re-checked by that
  fixpoint on the plan's own beliefs (pairs of true vertex and belief: a belief-level
  plan that waits for a reading the true vertex never gives is caught there, and the
  caller falls back to the fixpoint on policies' graphs). Every round explores a new
  belief or ends, so the search ends.
- Solver-free; keyed by belief mask, so it shares the world's :class:`Dynamics`.
- A belief holding an almost-surely doomed vertex (``Dynamics.doomed_surely``) is a
  losing leaf, never explored.
- A forgotten belief is never in a round's graph; the plan's re-check runs on the chain
  of (true vertex, remembered belief) pairs, so it checks the forgetting too. A loss is
  returned only when every forgotten belief rests on a finished plan (known to win).
"""

from __future__ import annotations

import bisect
import heapq
import time
from collections.abc import Sequence

from ..errors import TimeLimit
from ..runtime.interrupts import check_memory
from .almostsure import check_almost_sure
from .beliefs import GOAL, LOSE, OPEN, BeliefGraph, Dynamics, GraphTooLarge, bits
from .families import Readings
from .subsume import Smallest

INF = float("inf")
#: the work (beliefs summed over the rounds' fixpoints) after which ``check`` gives way
#: to the fixpoint on policies' graphs: a loss is proved in a few hundred beliefs (global
#: localisation with failing moves: 0.01-0.04 s where policies' graphs took 0.5-3 s), a
#: win may take dozens of rounds over thousands (with forgetting, a slippery map's win
#: takes up to 27,000 and is far cheaper here than on policies' graphs, so 200,000)
WORK = 200_000
#: the first round explores this many beliefs (each later one as many as there are): a
#: sensor's graph this small is built in one round and decided as a whole
FIRST = 256
#: a frontier smaller than the explored beliefs over this is explored to the end at once
TAIL = 8
#: the plan that walks toward the goal is tried first where it has at most this many beliefs
GREEDY = 1024


class _Search:
    """The explored beliefs of one cover: their successors, and the plan's choices."""

    def __init__(self, world, cover: Sequence[int], dyn: Dynamics, won=frozenset(),
                 lost=frozenset()) -> None:  # fmt: skip
        self.world, self.cover, self.dyn = world, tuple(cover), dyn
        #: beliefs the caller knows to win / lose under this cover: leaves (``search``)
        self.won, self.lost = won, lost
        #: how every round's graph is built (the assumptions made leaves there too)
        self.graph_kw = {"cover": self.cover, "dynamics": dyn, "surely": True, "won": won,
                         "lost": lost}  # fmt: skip
        self.readings = Readings(self.cover, len(world.observations))
        self.status: dict[int, str] = {}
        #: explored beliefs: an observation belief's reading successors, an action
        #: belief's action successors (distinct masks)
        self.succ: dict[int, tuple[int, ...]] = {}
        #: per explored action belief the plan reaches, its successors (chosen by the
        #: fixpoint's layers; more than one: the robot chooses among them at random)
        self.best: dict[int, set[int]] = {}
        #: beliefs whose plan is finished (every belief it reaches explored, in Z, with
        #: its choices): their choices, kept for good, and their rank; later rounds
        #: take them as won leaves at that rank (Z only shrinks as the frontier is
        #: explored, and a finished plan never meets the frontier, so it stays a plan)
        self.frozen: dict[int, set[int] | None] = {}
        self.frozen_rank: dict[int, int] = {}
        self.h: dict[int, int] = {}
        self._keys: dict[int, tuple[float, float, int]] = {}
        #: subsumption: an unexplored belief inside an explored belief of Z of its kind is
        #: not explored but forgotten into the smallest such (the robot plays that one's
        #: plan: knowing less never helps, so a win there is a win); a belief whose larger
        #: one leaves Z is explored after all, and never forgotten again (``norep``)
        self.rep: dict[int, int] = {}
        self.norep: set[int] = set()
        self._larger: dict[bool, Smallest] = {}

    def state(self, mask: int) -> str:
        got = self.status.get(mask)
        if got is None:
            got, _ = self.dyn.classify(mask)
            if got == OPEN and mask & self.dyn.doomed_surely:
                got = LOSE
            elif got == OPEN and mask in self.won:
                got = GOAL
            elif got == OPEN and mask in self.lost:
                got = LOSE
            self.status[mask] = got
        return got

    def hope(self, mask: int) -> int:
        """A frontier belief's optimistic rank: twice (an observation and an action a
        step) its farthest goal distance."""
        got = self.h.get(mask)
        if got is None:
            got = self.h[mask] = 2 * self.dyn.farthest(mask) + (not self.dyn.is_obs(mask))
        return got

    def key(self, mask: int) -> tuple[float, float, int]:
        """How good a new belief's successor looks, as a person would try them: a goal,
        then the smallest farthest goal distance, then the smallest nearest one (some
        outcome one step closer: what the fixpoint's layers need), then the fewest
        vertices; a lost belief last."""
        st = self.state(mask)
        if st == GOAL:
            return (0, 0, 0)
        if st == LOSE:
            return (INF, INF, 0)
        got = self._keys.get(mask)
        if got is None:
            dist = self.dyn.goal_distance
            near = min((dist[v] for v in bits(mask)), default=INF)
            got = self._keys[mask] = (self.hope(mask), near, mask.bit_count())
        return got

    def expand(self, mask: int) -> tuple[int, ...]:
        dyn = self.dyn
        if dyn.is_obs(mask):
            subs = self.readings.ordered(dyn.ymask(mask))
            succ = tuple(dict.fromkeys(dyn.after(mask, s) for s in subs))
        else:
            succ = dyn.targets(mask)
        self.succ[mask] = succ
        for t in succ:
            self.state(t)
        return succ

    def remembered(self, ts) -> set[int]:
        """The beliefs the robot holds after ``ts``: each forgotten one as the larger."""
        rep = self.rep
        return {rep.get(t, t) for t in ts}

    def frontier(self) -> set[int]:
        """The unexplored beliefs an explored one leads to (forgotten ones aside)."""
        out = self.remembered(t for ts in self.succ.values() for t in ts)
        return {t for t in out if t not in self.succ}

    def index_larger(self, graph, inz) -> None:
        """The explored beliefs of this round's Z a new belief may be forgotten into, per
        kind, by size: open ones, and finished ones (known to win)."""
        by_kind: dict[bool, list[int]] = {True: [], False: []}
        for m, bid in graph.index.items():
            if (
                inz[bid]
                and m in self.succ
                and m not in self.rep
                and (graph.beliefs[bid].status == OPEN or m in self.frozen)
            ):
                by_kind[self.dyn.is_obs(m)].append(m)
        self._larger = {k: Smallest(ms) for k, ms in by_kind.items() if ms}

    def larger(self, mask: int) -> int | None:
        """The smallest belief of :meth:`index_larger` strictly holding ``mask``."""
        if mask in self.norep:
            return None
        got = self._larger.get(self.dyn.is_obs(mask))
        return (got.find(mask) or None) if got is not None else None

    def drop_reps(self, keep) -> bool:
        """Forget no more into the beliefs ``keep`` rejects: those beliefs are explored
        after all. Whether any was dropped."""
        bad = [t for t, big in self.rep.items() if not keep(big)]
        for t in bad:
            self.norep.add(t)
            del self.rep[t]
        return bool(bad)

    def pick(self, mask: int) -> int:
        """A new action belief's successor: the best-looking (:meth:`key`)."""
        return min(self.succ[mask], key=lambda t: (self.key(t), t))


def _choose(m: int, graph, inz, layers, steps) -> set[int]:
    """The plan's successors at an explored action belief ``m`` in Z.

    Each vertex v of ``m`` has its pair's layer r (steps to the goal, some outcome
    at a time); a choice *moves v on* if some pair it leads to is in a lower layer.
    The choices are taken greedily until every vertex is moved on by one (the most new
    vertices first, then the smaller successor): one choice where one moves them all, else
    a random choice among a few. Either way every pair keeps a positive chance of a
    lower layer at each step inside Z, so the plan reaches the goal with probability 1
    (a finite chain, the goal reachable from each of its states)."""
    beliefs = graph.beliefs
    bid = graph.index[m]
    node = beliefs[bid]
    mine = layers[bid]  # m's vertices by the round they joined in
    act, table = steps.act, steps.steps  # the table read inline: the search's hot loop
    options = []
    for acts, t in node.actions:
        if not inz[t]:
            continue
        rounds, cum, union = [], [], 0
        for r, mk in layers[t]:
            union |= mk
            rounds.append(r)
            cum.append(union)
        moved = 0
        for r, mk in mine:  # a vertex of round r moves on into t's rounds below r
            k = bisect.bisect_left(rounds, r) - 1
            if k < 0:
                continue
            below = cum[k]
            while mk:
                low = mk & -mk
                mk ^= low
                v = low.bit_length() - 1
                got = table.get((v, acts))
                if got is None:
                    got = act(v, acts)
                if got & below:
                    moved |= low
        options.append((moved, beliefs[t].mask))
    need, chosen = m, set()
    while need and options:
        moved, t = max(options, key=lambda o: ((o[0] & need).bit_count(), -o[1].bit_count()))
        if not moved & need:
            break
        chosen.add(t)
        need &= ~moved
    return chosen or {options[0][1]}


def _freeze(s: _Search, graph, inz, layers, seen: set[int]) -> None:
    """Keep for good the plan below each belief this round's plan reaches whose plan is
    finished: every belief it leads to (under the plan's choices, every reading) was in
    this round's graph, explored, and in Z. Each vertex there moves on to a lower layer
    inside that part, so it is a plan with probability one whatever the rounds still to
    come find; later rounds take these beliefs as won leaves at their rank and build
    nothing below them (a slippery map's plan of 23,000 beliefs was rebuilt and re-ranked
    each round)."""
    index, beliefs = graph.index, graph.beliefs
    edges: dict[int, tuple[int, ...]] = {}
    dirty: list[int] = []
    for m in seen:
        if m in s.frozen or s.state(m) != OPEN:
            continue
        bid = index.get(m)
        if bid is None or beliefs[bid].status != OPEN or not inz[bid] or m not in s.succ:
            dirty.append(m)  # new this round, a frontier leaf, or outside Z
            continue
        edges[m] = (tuple(s.best.get(m, ())) if not s.dyn.is_obs(m)
                    else tuple(s.remembered(s.succ[m])))  # fmt: skip
        if not s.dyn.is_obs(m) and m not in s.best:
            dirty.append(m)
    back: dict[int, list[int]] = {}
    for m, ts in edges.items():
        for t in ts:
            back.setdefault(t, []).append(m)
    bad = set(dirty)
    while dirty:
        for a in back.get(dirty.pop(), ()):
            if a not in bad:
                bad.add(a)
                dirty.append(a)
    for m in edges.keys() - bad:
        s.frozen[m] = None if s.dyn.is_obs(m) else set(s.best[m])
        s.frozen_rank[m] = layers[index[m]][-1][0] if layers[index[m]] else 0


def _greedy(s: _Search, world, cover: Sequence[int], deadline):
    """The plan that walks toward the goal (each action belief's best-looking successor,
    :meth:`_Search.pick`), where its beliefs are at most :data:`GREEDY` and the pair
    fixpoint on them wins: ``(result, graph)``, else None. One graph and one fixpoint, no
    rounds: a slippery grid's answer (Storm's benchmark grids: a plan of 48 beliefs)."""
    from .almostsure import check_almost_sure

    root, plan = s.dyn.initial, {}
    seen, todo = {root}, [root]
    while todo:
        m = todo.pop()
        if s.state(m) != OPEN:
            continue
        if m not in s.succ:
            if len(s.succ) >= GREEDY:
                return None
            s.expand(m)
        if s.dyn.is_obs(m):
            nxt = s.succ[m]
        else:
            nxt = plan[m] = (s.pick(m),)
        for t in nxt:
            if t not in seen:
                seen.add(t)
                todo.append(t)

    def pick(mask: int, actions: list) -> list:
        return [at for at in actions if at[1] == plan[mask][0]][:1] or actions[:1]

    graph = BeliefGraph(world, None, deadline, pick=pick, **s.graph_kw)
    res = check_almost_sure(graph, cover, converge=True)
    if not res.sufficient:
        return None
    graph.searched = len(s.succ)
    return res, graph


def search(
    world,
    cover: Sequence[int],
    dyn: Dynamics,
    deadline: float | None = None,
    max_beliefs: int | None = None,
    budget: int | None = WORK,
    won: set[int] | frozenset[int] = frozenset(),
    lost: set[int] | frozenset[int] = frozenset(),
    paused: dict | None = None,
):
    """``(result, graph)``, or None past ``budget`` (beliefs summed over the rounds'
    fixpoints): see the module docstring. ``paused``: a dict this call fills when it stops
    at its budget, and that a later call with a larger one (the same cover) resumes from,
    its work counted in that budget: a search asked again with more costs only the rest.
    Past ``max_beliefs`` explored beliefs GraphTooLarge, past ``deadline`` TimeLimit.
    ``won`` / ``lost``: beliefs known to win / lose under this cover (a lattice search's,
    by monotonicity), leaves of every graph: the verdict then rests on them (a resumed
    search keeps the ones it started with).

    A win's graph is the plan's own (``graph.policy``: the choices kept at each belief);
    a loss's is the explored beliefs with the frontier as won leaves
    (``graph.optimistic``: what wins there is not known to win)."""
    from .almostsure import _Steps, almost_sure_region
    from .beliefs import MAX_BELIEFS

    bound = MAX_BELIEFS if max_beliefs is None else max_beliefs
    root = dyn.initial
    if paused:  # the search a smaller budget stopped: on from where it was
        s, steps, work, rounds = paused.pop("state")
    else:
        s = _Search(world, cover, dyn, won, lost)
        steps = None
        work = rounds = 0
        if s.state(root) == OPEN:
            s.expand(root)
            got = _greedy(s, world, cover, deadline)
            if got is not None:
                return got
    while True:
        if deadline is not None and time.monotonic() > deadline:
            raise TimeLimit("the almost-sure plan search")
        check_memory("the almost-sure plan search")
        rounds += 1
        frontier = s.frontier()
        frozen = s.frozen
        graph = BeliefGraph(world, None, deadline, hope=frontier | frozen.keys(), rep=s.rep,
                            **s.graph_kw)  # fmt: skip
        if budget is not None and work + len(graph) > budget:
            if paused is not None:  # (this round is built again when it resumes)
                paused["state"] = (s, steps, work, rounds - 1)
            return None
        work += len(graph)
        if steps is None:
            steps = _Steps(graph, cover)
        s.best = {}
        if not frontier and not frozen and not s.rep:  # the whole graph: decided as a whole
            graph.searched = len(s.succ)
            return check_almost_sure(graph, cover), graph
        delay = {graph.index[m]: s.hope(m) for m in frontier if m in graph.index}
        for m, r in s.frozen_rank.items():
            if m in graph.index:
                delay[graph.index[m]] = r
        region = almost_sure_region(graph, cover, False, delay)
        inz, (won, layers), _, _ = region
        index, beliefs = graph.index, graph.beliefs
        if not inz[graph.initial]:
            # forgetting may be what lost: explore what was forgotten into beliefs not
            # known to win, and go on; without that, the loss is a loss
            if s.drop_reps(frozen.__contains__):
                continue
            graph.searched = len(s.succ)
            return check_almost_sure(graph, cover, region=region), graph
        s.drop_reps(lambda big, index=index, inz=inz: big not in index or inz[index[big]])
        s.index_larger(graph, inz)
        added = 0
        # the plan's beliefs from the root; the unexplored ones are explored next, each
        # new action belief following its own pick, up to a round's quota
        quota = max(FIRST, len(s.succ))
        spent = 0
        seen = {root}
        todo = [root]
        while todo:
            m = todo.pop()
            if s.state(m) != OPEN or m in frozen:
                continue
            if m not in s.succ:
                big = s.larger(m)
                if big is not None:
                    s.rep[m] = big
                    added += 1
                    if big not in seen:
                        seen.add(big)
                        todo.append(big)
                    continue
                if spent >= quota:
                    continue
                if len(s.succ) >= bound:
                    raise GraphTooLarge(
                        f"the almost-sure plan search passed {bound} beliefs "
                        "(--max-beliefs N raises the bound)"
                    )
                s.expand(m)
                spent += 1
                if not spent & 0xFF and deadline is not None and time.monotonic() > deadline:
                    raise TimeLimit("the almost-sure plan search")
            if dyn.is_obs(m):
                nxt = s.remembered(s.succ[m])
            elif m in index and inz[index[m]] and beliefs[index[m]].status == OPEN:
                nxt = s.best[m] = _choose(m, graph, inz, layers, steps)
            else:  # explored this round: its best-looking successor
                nxt = s.remembered((s.pick(m),))
            for t in nxt:
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
        if spent or added:
            _freeze(s, graph, inz, layers, seen)
            # the first round's quota filled on the frontier elsewhere, nearest first (a
            # small world's whole graph at once); later rounds explore only where the
            # plan goes (a loss is found there), unless the frontier left is so small
            # that the graph is nearly built: then the rest at once, rather than a
            # fixpoint per few beliefs
            rest = [(s.key(t), t) for t in s.frontier() if s.state(t) == OPEN]
            # (not while beliefs are forgotten: the frontier is then small because they are)
            tail = not s.rep and len(rest) * TAIL < len(s.succ)
            most = bound if tail else quota if rounds == 1 else 0
            heapq.heapify(rest)
            while rest and spent < most and len(s.succ) < bound:
                _, m = heapq.heappop(rest)
                if m in s.succ or m in s.rep or s.state(m) != OPEN:
                    continue
                spent += 1
                for u in s.expand(m):
                    if u not in s.succ and u not in s.rep and s.state(u) == OPEN:
                        heapq.heappush(rest, (s.key(u), u))
            continue
        # every belief the plan reaches is explored: the plan, re-checked on pairs
        plan = {**{m: c for m, c in frozen.items() if c is not None}, **s.best}

        rep = dict(s.rep)

        def pick(mask: int, actions: list, plan=plan, rep=rep) -> list:
            ts = plan.get(mask)
            return [at for at in actions if rep.get(at[1], at[1]) in ts] if ts else actions[:1]

        graph = BeliefGraph(world, None, deadline, pick=pick, rep=rep, **s.graph_kw)
        res = check_almost_sure(graph, cover, converge=True)
        if res.sufficient:
            graph.searched = len(s.succ)
            return res, graph
        # each pair of the plan moves on with a positive chance, so only forgetting can
        # have lost here: explore what was forgotten, and go on
        if s.drop_reps(frozen.__contains__):
            continue
        return None
