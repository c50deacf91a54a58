"""The reachable belief graph (SPEC sections 2 and 6).

Every distinct belief appears once. Internally a belief is an ``int`` bitmask
over world vertices and a set of observations is an ``int`` bitmask over Y (bit
``i`` is ``world.observations[i]``); names appear only at the edges of the
package. Observation beliefs get one transition per non-empty reading
projection ``S ⊆ Y(B)``; action beliefs one per common action, or per non-empty
set of common actions when the world has stipulations.

Examples
--------
>>> from jpsd.world.examples import door
>>> g = BeliefGraph(door())
>>> g.names(g.initial)
('pL', 'pR')
>>> len(g)
7
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..errors import TimeLimit
from ..runtime.interrupts import check_memory
from ..world.model import World

if TYPE_CHECKING:  # networkx costs 0.13 s to import: only to_networkx needs it
    import networkx as nx

#: refuse to grow a belief graph past this many beliefs (``--max-beliefs`` sets it)
MAX_BELIEFS = 500_000
#: refuse an observation belief that sees more observations than this at once:
#: it alone would have 2^k readings
MAX_VISIBLE = 20
#: refuse an action belief whose action sets (with stipulations) reach more distinct
#: successor beliefs than this
MAX_ACTION_SETS = 100_000


class GraphTooLarge(Exception):
    """The belief graph would pass a size bound; the message names the bound's flag."""


OPEN = "open"
GOAL = "goal"
LOSE = "lose"


def submasks(mask: int) -> Iterator[int]:
    """Every non-empty submask of ``mask``."""
    s = mask
    while s:
        yield s
        s = (s - 1) & mask


def bits(mask: int) -> Iterator[int]:
    """Indices of the set bits of ``mask``, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def strong_components(
    nodes: Iterable[int], succ: Callable[[int], Iterable[int]]
) -> list[list[int]]:
    """Strongly connected components (iterative Tarjan; no recursion limit).

    Written out rather than taken from networkx, whose import alone costs
    every run 0.13 s; ``tests/test_components.py`` holds it to networkx.

    >>> sorted(map(sorted, strong_components([1, 2, 3], {1: [2], 2: [1, 3], 3: []}.get)))
    [[1, 2], [3]]
    """
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    out: list[list[int]] = []
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(succ(root)))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(succ(w))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    out.append(comp)
    return out


@dataclass
class Belief:
    """One node of the belief graph.

    ``readings`` (observation beliefs) maps each non-empty projection ``S ⊆ Y(B)``
    to the successor belief id; ``actions`` (action beliefs) lists
    ``(action labels, successor id)``.
    """

    id: int
    mask: int
    is_obs: bool
    status: str
    reason: str = ""
    ymask: int = 0
    readings: dict[int, int] = field(default_factory=dict)
    actions: list[tuple[tuple[str, ...], int]] = field(default_factory=list)
    #: a plan certificate's belief that wins by playing the plan of a belief it lies
    #: inside (that belief's id; SPEC section 10: knowing more never hurts)
    within: int | None = None

    def successors(self) -> set[int]:
        if self.within is not None:
            return {self.within}
        if self.is_obs:
            return set(self.readings.values())
        return {t for _, t in self.actions}


class Dynamics:
    """What the world does to a belief, whatever the sensor: one table for every search.

    Keyed by belief mask, never by belief id, so one ``Dynamics`` serves every
    graph of a run (the all-sensors graph, and each sensor's own lazy graph in
    the oracle engine). Invariant: nothing here depends on a cover — the
    classification of a belief, its Y(B), the successor set of each single
    observation and of each action.
    """

    def __init__(self, world: World) -> None:
        self.world = world
        self.vertex_names = world.vertices
        self.vindex = {v: i for i, v in enumerate(self.vertex_names)}
        self.yindex = {y: i for i, y in enumerate(world.observations)}
        self.full_y = (1 << len(world.observations)) - 1
        self.obs_mask = sum(1 << self.vindex[v] for v in world.observation_vertices)
        self.goal_mask = sum(1 << self.vindex[v] for v in world.goal)
        self.initial = sum(1 << self.vindex[v] for v in world.initial)
        #: the adversary's lemma on this world so far: [won, lost, declined]
        #: (:mod:`jpsd.sensing.adversary`)
        self.lemma_record = [8, 1, 0]  # (a prior: it wins, until it is seen not to)
        # per vertex: observation -> target mask (observation vertices),
        # action -> target mask (action vertices)
        self.by_label: list[dict[str, int]] = []
        for v in self.vertex_names:
            d: dict[str, int] = {}
            for labels, t in world.out_edges[v]:
                for lab in labels:
                    d[lab] = d.get(lab, 0) | (1 << self.vindex[t])
            self.by_label.append(d)
        # per observation vertex: (y bit, target mask) pairs
        self._per_vertex_y = [
            [(self.yindex[lab], t) for lab, t in d.items()] if (self.obs_mask >> i) & 1 else []
            for i, d in enumerate(self.by_label)
        ]
        # whole-mask tests instead of a walk over a belief's vertices: dead ends, and per
        # action the action vertices that accept it
        self.dead_mask = sum(1 << i for i, d in enumerate(self.by_label) if not d)
        self._has_action: dict[str, int] = {}
        for i, d in enumerate(self.by_label):
            if not (self.obs_mask >> i) & 1:
                for a in d:
                    self._has_action[a] = self._has_action.get(a, 0) | 1 << i
        self._all_actions = sorted(self._has_action)
        self._status: dict[int, tuple[str, str]] = {}
        self._per_y: dict[int, dict[int, int]] = {}
        self._ymask: dict[int, int] = {}
        self._succ: dict[tuple[int, int], int] = {}
        self._actions: dict[int, list[tuple[tuple[str, ...], int]]] = {}
        self._targets: dict[int, tuple[int, ...]] = {}
        self._far: dict[int, int] = {}

    @property
    def goal_distance(self) -> list[float]:
        """Per vertex: the fewest world edges to a goal vertex (``inf``: none).

        A pure fact of the world graph, whatever the sensor or the plan; the
        plan search orders beliefs by it and drops beliefs holding an
        unreachable vertex (the true state may be that vertex, and from it no
        execution ever reaches the goal, so the belief loses under every sensor).
        """
        got = self.__dict__.get("_goal_distance")
        if got is None:
            n = len(self.vertex_names)
            into: list[list[int]] = [[] for _ in range(n)]
            for i, d in enumerate(self.by_label):
                for t in set(d.values()):
                    for j in bits(t):
                        into[j].append(i)
            got = [float("inf")] * n
            frontier = list(bits(self.goal_mask))
            for j in frontier:
                got[j] = 0
            step = 0
            while frontier:
                step += 1
                nxt = []
                for j in frontier:
                    for i in into[j]:
                        if got[i] == float("inf"):
                            got[i] = step
                            nxt.append(i)
                frontier = nxt
            self.__dict__["_goal_distance"] = got
            self.__dict__["_hopeless"] = sum(1 << i for i, d in enumerate(got) if d == float("inf"))
        return got

    def farthest(self, mask: int) -> int:
        """The largest goal distance of a vertex of ``mask`` (its unreachable ones aside).

        A binary search over the nested masks "distance at least d": a few
        whole-mask tests, not a walk over the belief's vertices.
        """
        got = self._far.get(mask)
        if got is not None:
            return got
        ge = self.__dict__.get("_at_least")
        if ge is None:
            dist = self.goal_distance
            top = max((d for d in dist if d != float("inf")), default=0)
            ge = [0] * (int(top) + 2)
            for i, d in enumerate(dist):
                if d != float("inf"):
                    ge[int(d)] |= 1 << i
            for d in range(len(ge) - 2, -1, -1):
                ge[d] |= ge[d + 1]
            self.__dict__["_at_least"] = ge
        lo, hi = 0, len(ge) - 1  # ge[hi] is empty; find the last d with mask & ge[d]
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if mask & ge[mid]:
                lo = mid
            else:
                hi = mid
        self._far[mask] = lo
        return lo

    @property
    def hopeless(self) -> int:
        """Vertices from which no path of the world graph reaches a goal vertex (a mask)."""
        if "_hopeless" not in self.__dict__:
            self.goal_distance  # noqa: B018 - computes both
        return self.__dict__["_hopeless"]

    @property
    def into(self) -> list[set[int]]:
        """Per vertex, the vertices with an edge into it (built once per world)."""
        got = self.__dict__.get("_into")
        if got is None:
            got = self.__dict__["_into"] = [set() for _ in self.vertex_names]
            for i, d in enumerate(self.by_label):
                for t in d.values():
                    for j in bits(t):
                        got[j].add(i)
        return got

    @property
    def doomed(self) -> int:
        """Vertices from which even a robot that always knows its vertex cannot force a
        goal vertex in the worst case (a mask; every hopeless vertex is one).

        The complement of the full-information attractor: a vertex wins if it is a goal
        vertex, if it is an observation vertex with out-edges all of whose targets win,
        or an action vertex with an action all of whose targets win. A belief holding a
        doomed vertex loses under every sensor (SPEC section 4): a plan for it, followed
        from that vertex, would force the goal there. So the plan search drops it at once
        instead of proving its loss sensor by sensor (a slippery 154-cell map: the finest
        sensor's check passed 500 000 beliefs without it). Strong semantics only: with
        probability one such a vertex may still reach the goal.
        """
        got = self.__dict__.get("_doomed")
        if got is None:
            n, into = len(self.vertex_names), self.into
            win = self.goal_mask
            queue = list(bits(win))
            while queue:
                for i in into[queue.pop()]:
                    if (win >> i) & 1:
                        continue
                    ts = self.by_label[i].values()
                    if (self.obs_mask >> i) & 1:
                        ok = all(not t & ~win for t in ts)  # ts is not empty: i has an edge
                    else:
                        ok = any(not t & ~win for t in ts)
                    if ok:
                        win |= 1 << i
                        queue.append(i)
            got = self.__dict__["_doomed"] = ((1 << n) - 1) & ~win
        return got

    @property
    def doomed_surely(self) -> int:
        """Vertices from which even a robot that always knows its vertex cannot reach a
        goal vertex with probability 1 when what branches is chance (SPEC section 11): a
        mask, inside :attr:`doomed`.

        The complement of the full-information MDP's almost-sure region, by the classic
        nested fixpoint: Z starts as every vertex; W grows back from the goal vertices
        through observation vertices whose every edge stays in Z and action vertices with
        an action whose every target stays in Z, each with a target in W; Z becomes W
        until stable. A belief holding such a vertex loses with probability one under
        every sensor: a plan for it, followed from that vertex, would be a full-information
        strategy reaching the goal almost surely. Linear per round, once per world.
        """
        got = self.__dict__.get("_doomed_surely")
        if got is None:
            n, into = len(self.vertex_names), self.into
            zone = ((1 << n) - 1) & ~self.hopeless
            while True:
                win = self.goal_mask & zone
                queue = list(bits(win))
                while queue:
                    j = queue.pop()
                    for i in into[j]:
                        if (win >> i) & 1 or not (zone >> i) & 1:
                            continue
                        ts = self.by_label[i].values()
                        if (self.obs_mask >> i) & 1:
                            ok = all(not t & ~zone for t in ts)
                        else:
                            ok = any(not t & ~zone and t & win for t in ts)
                        if ok:
                            win |= 1 << i
                            queue.append(i)
                if win == zone:
                    break
                zone = win
            got = self.__dict__["_doomed_surely"] = ((1 << n) - 1) & ~zone
        return got

    def doomed_surely_reason(self, mask: int) -> str:
        """Why a belief holding an almost-surely doomed vertex loses, in words."""
        far = mask & self.hopeless
        if far:
            v = self.vertex_names[(far & -far).bit_length() - 1]
            return f"no path of the world leads from {v!r} to a goal vertex"
        v = self.names_of_mask(mask & self.doomed_surely)[0]
        return (
            f"even a robot that knows it is at {v!r} cannot reach a goal vertex with "
            "probability 1 from there (whatever it does, chance may keep it away for good)"
        )

    def doomed_reason(self, mask: int) -> str:
        """Why a belief holding a doomed vertex loses, in words: one vertex named, and
        (not merely cut off from the goal) the worst case's walk from it."""
        far = mask & self.hopeless
        if far:
            v = self.vertex_names[(far & -far).bit_length() - 1]
            return f"no path of the world leads from {v!r} to a goal vertex"
        i = self.vindex[self.names_of_mask(mask & self.doomed)[0]]  # as the finest check names
        return "\n".join([
            f"even a robot that knows it is at {self.vertex_names[i]!r} cannot force a goal "
            "vertex from there (the worst case picks the outcomes)",
            *self.doomed_walk(i),
        ])  # fmt: skip

    def doomed_walk(self, v: int, most: int = 200) -> list[str]:
        """The worst case's answer to a robot that knows it is at doomed vertex ``v``, one
        line a choice of the robot's: the move a person would try (the one nearest the
        goal) and the doomed vertex it may end at, until the walk repeats a vertex or
        meets one cut off from the goal. Each action of a doomed vertex has a doomed
        target, so the walk never stops short."""
        names, doomed, dist = self.vertex_names, self.doomed, self.goal_distance
        lines: list[str] = []
        seen: set[int] = set()
        while len(lines) < most:
            if v in seen:
                lines.append(f"{names[v]!r} again: the worst case can keep the robot "
                             "cycling, never forcing the goal")  # fmt: skip
                break
            if (self.hopeless >> v) & 1:
                lines.append(f"no path of the world leads from {names[v]!r} to a goal vertex")
                break
            seen.add(v)
            options = self.by_label[v].items()

            def pick(t: int) -> int:  # a doomed target, a new one first, then the nearest
                return min(bits(t & doomed), key=lambda j: (j in seen, dist[j], names[j]))

            if (self.obs_mask >> v) & 1:
                lab, t = min(((lab, t) for lab, t in options if t & doomed), key=lambda lt: lt[0])
                nxt = pick(t)
                if len(options) > 1 or t.bit_count() > 1:  # a single edge on needs no line
                    lines.append(f"at {names[v]!r}, observation {lab} may lead to {names[nxt]!r}")
            else:
                a, t = min(options, key=lambda at: (min(dist[j] for j in bits(at[1])), at[0]))
                nxt = pick(t)
                ends = (f"may end anywhere in {brief_names(self.names_of_mask(t))}, "
                        f"{names[nxt]!r} among them" if t.bit_count() > 1
                        else f"leads to {names[nxt]!r}")  # fmt: skip
                lines.append(f"at {names[v]!r}, no action forces the goal (even {a}, the "
                             f"nearest to it, {ends})")  # fmt: skip
            v = nxt
        return lines

    #: beliefs remembered before :meth:`trim` forgets them all (about 1 KiB each)
    MEMO = 100_000

    def trim(self) -> None:
        """Forget every remembered belief once there are more than :data:`MEMO`.

        The tables are a cache of pure functions of the mask, so forgetting
        only costs time; it keeps a long search's memory flat.
        """
        if len(self._status) > self.MEMO:
            for table in (
                self._status,
                self._per_y,
                self._ymask,
                self._succ,
                self._actions,
                self._targets,
                self._far,
            ):
                table.clear()

    def is_obs(self, mask: int) -> bool:
        return bool(mask & self.obs_mask)

    def classify(self, mask: int) -> tuple[str, str]:
        """(status, reason) of a belief: open, goal or lose (SPEC section 2)."""
        got = self._status.get(mask)
        if got is None:
            got = self._status[mask] = self._classify(mask)
        return got

    def _classify(self, mask: int) -> tuple[str, str]:
        if self.world.stipulations:
            names = frozenset(self.names_of_mask(mask))
            for st in self.world.stipulations:
                if not st.holds(names):
                    return LOSE, f"breaks stipulation '{st}'"
        if mask & ~self.goal_mask == 0:
            return GOAL, ""
        dead = mask & self.dead_mask
        if dead:  # name a non-goal dead end first: that is what makes the belief lose
            dead = dead & ~self.goal_mask or dead
            i = (dead & -dead).bit_length() - 1
            return LOSE, f"vertex {self.vertex_names[i]!r} has no out-edges"
        if not self.is_obs(mask) and not self.common_actions(mask):
            return LOSE, "no action is available at every vertex"
        return OPEN, ""

    def common_actions(self, mask: int) -> list[str]:
        """The actions every vertex of ``mask`` (an action belief) accepts, sorted."""
        return [a for a in self._all_actions if not mask & ~self._has_action[a]]

    def per_y(self, mask: int) -> dict[int, int]:
        """Observation belief: y -> every target of an edge bearing y (the keys are Y(B))."""
        got = self._per_y.get(mask)
        if got is None:
            got = {}
            for i in bits(mask):
                for y, t in self._per_vertex_y[i]:
                    got[y] = got.get(y, 0) | t
            self._per_y[mask] = got
        return got

    def ymask(self, mask: int) -> int:
        """Y(B) as a Y-bitmask."""
        got = self._ymask.get(mask)
        if got is None:
            got = self._ymask[mask] = sum(1 << y for y in self.per_y(mask))
        return got

    def after(self, mask: int, s: int) -> int:
        """The belief after reading projection ``s`` (a Y-bitmask inside Y(B))."""
        key = (mask, s)
        got = self._succ.get(key)
        if got is None:
            py = self.per_y(mask)
            got = 0
            for y in bits(s):
                got |= py[y]
            self._succ[key] = got
        return got

    def actions(self, mask: int) -> list[tuple[tuple[str, ...], int]]:
        """Action belief: (action labels, successor mask) per allowed choice (SPEC 2, 6)."""
        got = self._actions.get(mask)
        if got is None:
            got = self._actions[mask] = self._make_actions(mask)
        return got

    def targets(self, mask: int) -> tuple[int, ...]:
        """Action belief: its distinct successor masks."""
        got = self._targets.get(mask)
        if got is None:
            got = self._targets[mask] = tuple({t for _, t in self.actions(mask)})
        return got

    def _make_actions(self, mask: int) -> list[tuple[tuple[str, ...], int]]:
        common = self.common_actions(mask)
        per_a: dict[str, int] = dict.fromkeys(common, 0)
        for i in bits(mask):  # one pass over the vertices, every action at once
            for a, t in self.by_label[i].items():
                if a in per_a:
                    per_a[a] |= t
        if not self.world.stipulations:
            return [((a,), per_a[a]) for a in common]
        # every non-empty action set (SPEC 6) leads to the union of its actions' targets:
        # only the distinct unions matter, and their closure costs O(k·d), not 2^k
        reps: dict[int, tuple[str, ...]] = {}
        for a in common:
            t_a = per_a[a]
            add: dict[int, tuple[str, ...]] = {} if t_a in reps else {t_a: (a,)}
            for t, c in reps.items():
                u = t | t_a
                if u not in reps and u not in add:
                    add[u] = (*c, a)
            reps.update(add)
            if len(reps) > MAX_ACTION_SETS:
                raise GraphTooLarge(
                    f"an action belief has more than {MAX_ACTION_SETS} distinct action-set "
                    "successors (stipulations expand every set of common actions)"
                )
        return sorted(((c, t) for t, c in reps.items()), key=lambda ct: len(ct[0]))

    def names_of_mask(self, mask: int) -> tuple[str, ...]:
        return tuple(sorted(self.vertex_names[i] for i in bits(mask)))


#: a belief with more vertices than this is written as the first few and a count in text
BRIEF = 8


def natural(name: str) -> tuple:
    """A sort key reading the numbers in a name as numbers: ``c2_0`` < ``c10_0``."""
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name))


def brief_names(names) -> str:
    """``{a,b,c}`` in natural order; past :data:`BRIEF` names, the first four and the
    count.

    >>> brief_names(["c10_0", "c2_0", "c1_0"])
    '{c1_0,c2_0,c10_0}'
    >>> brief_names([f"c{i}_0" for i in range(12)])
    '{c0_0,c1_0,c2_0,c3_0,…: 12 in all}'
    """
    names = sorted(names, key=natural)
    if len(names) <= BRIEF:
        return "{" + ",".join(names) + "}"
    return "{" + ",".join(names[:4]) + f",…: {len(names)} in all" + "}"


class BeliefGraph:
    """Every belief reachable from the initial belief under some sensor and plan.

    With ``cover`` (Y-bitmasks), only the beliefs reachable under *that* sensor
    (SPEC section 10, the lazy check): the readings at observation belief B are
    ``{G ∩ Y(B) : G ∈ cover} \\ {∅}``, at most ``len(cover)``, never 2^|Y(B)|,
    so no size bound on Y(B) applies. :mod:`jpsd.sensing.checker` decides the cover on
    it exactly as on the all-sensors graph (the same beliefs, restricted).
    """

    def __init__(
        self,
        world: World,
        max_beliefs: int | None = None,
        deadline: float | None = None,
        tick=None,
        *,
        cover: Sequence[int] | None = None,
        dynamics: Dynamics | None = None,
        plan: set[int] | frozenset[int] | None = None,
        trap: set[int] | frozenset[int] | None = None,
        holds: dict[int, int] | None = None,
        inside: dict[int, int] | None = None,
        surely: bool = False,
        pick=None,
    ) -> None:
        self.world = world
        # ``surely``: built for probability one (SPEC section 11), a belief holding an
        # almost-surely doomed vertex is a losing leaf (the fixpoint would find it lost)
        self._surely = surely
        # ``pick(mask, actions)``: the choices kept at an action belief (a policy's graph:
        # fewer choices for the robot, every outcome and reading kept, so a win here is
        # a win in the whole graph)
        self._pick = pick
        #: built for a policy (``pick``): a belief that loses here may win in the whole graph
        self.policy = pick is not None
        # a certificate's own beliefs (with ``cover``): ``plan`` keeps the actions into
        # it (all readings stay: winning here wins in the full graph); ``trap`` keeps
        # the readings into it (all actions stay: losing here loses in the full graph)
        # ``holds``: trap beliefs that lose because they hold another trap belief (SPEC
        # section 10's monotonicity): leaves here, and the held one is built too, so
        # the caller can see that it loses (certified_check does)
        self._plan = plan
        self._trap = trap
        self._holds = holds or {}
        # ``inside``: plan beliefs that win by playing the plan of a larger plan belief
        # (the subsumed wins of the plan search): leaves here, resting on that one
        self._inside = inside or {}
        max_beliefs = MAX_BELIEFS if max_beliefs is None else max_beliefs
        self.dyn = dyn = dynamics or Dynamics(world)
        self.cover = None if cover is None else tuple(cover)
        #: per observation, the positions of the cover's sets that hold it: a belief's
        #: readings come from the sets its Y(B) meets, not from a pass over every set
        #: (a sensor of 10^4 readings made that the whole cost)
        self.sets_at: list[list[int]] | None = None
        if self.cover is not None:
            self.sets_at = [[] for _ in range(len(world.observations))]
            for i, g in enumerate(self.cover):
                for y in bits(g):
                    self.sets_at[y].append(i)
        self._deadline = deadline
        self.vertex_names = dyn.vertex_names
        self.vindex = dyn.vindex
        self.yindex = dyn.yindex
        self.full_y = dyn.full_y
        self.obs_mask = dyn.obs_mask
        self.goal_mask = dyn.goal_mask
        self._by_label = dyn.by_label
        self.beliefs: list[Belief] = []
        self.index: dict[int, int] = {}
        self.initial = self._add(dyn.initial)
        todo = [self.initial]
        for held in self._holds.values():
            if held not in self.index:
                todo.append(self._add(held))
        while todo:
            b = self.beliefs[todo.pop()]
            if b.status != OPEN:
                continue
            if not b.id & 0x3F:
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeLimit("belief-graph construction")
                check_memory("belief-graph construction")
                if tick is not None:
                    tick()
            for t in self._expand(b):
                if t not in self.index:
                    if len(self.beliefs) >= max_beliefs:
                        raise GraphTooLarge(
                            f"the belief graph passed {max_beliefs} beliefs "
                            "(--max-beliefs N raises the bound)"
                        )
                    todo.append(self._add(t))
                    # one wide belief can add 2^k beliefs at once: checked as they come
                    if not len(self.beliefs) & 0x3FF and deadline is not None:
                        if time.monotonic() > deadline:
                            raise TimeLimit("belief-graph construction")
            if b.mask in self._inside:
                b.within = self.index[self._inside[b.mask]]
            elif b.is_obs:
                b.readings = {s: self.index[t] for s, t in b.readings.items()}
            else:
                b.actions = [(a, self.index[t]) for a, t in b.actions]

    # -- construction -------------------------------------------------------
    def _add(self, mask: int) -> int:
        bid = len(self.beliefs)
        status, reason = self.dyn.classify(mask)
        if status == OPEN and mask in self._holds:
            held = self.label_of_mask(self._holds[mask])
            status, reason = (
                LOSE,
                f"it holds {held}, which loses (so does every larger belief)",
            )
        elif self._trap is not None and status == OPEN and mask & self.dyn.doomed:
            status, reason = LOSE, self.dyn.doomed_reason(mask)
        elif self._surely and status == OPEN and mask & self.dyn.doomed_surely:
            status, reason = LOSE, self.dyn.doomed_surely_reason(mask)
        self.beliefs.append(Belief(bid, mask, self.dyn.is_obs(mask), status, reason))
        self.index[mask] = bid
        return bid

    def _expand(self, b: Belief) -> list[int]:
        """Fill ``b``'s transitions with successor *masks*; return them."""
        dyn = self.dyn
        if b.mask in self._inside:
            return [self._inside[b.mask]]
        if not b.is_obs:
            b.actions = list(dyn.actions(b.mask))  # the graph rewrites it with ids
            if self._plan is not None:
                b.actions = [(a, t) for a, t in b.actions if t in self._plan]
                return list({t for _, t in b.actions})
            if self._pick is not None:
                b.actions = self._pick(b.mask, b.actions)
                return list({t for _, t in b.actions})
            return list(dyn.targets(b.mask))
        per_y = dyn.per_y(b.mask)
        b.ymask = ymask = dyn.ymask(b.mask)
        succ: dict[int, int] = {}
        if self.cover is not None:
            sets_at, cover = self.sets_at, self.cover
            assert sets_at is not None
            for i in sorted({i for y in bits(ymask) for i in sets_at[y]}):  # cover order
                s = cover[i] & ymask
                if s not in succ:
                    succ[s] = dyn.after(b.mask, s)
            if self._trap is not None:  # never none: no readings would be a vacuous win
                succ = {s: t for s, t in succ.items() if t in self._trap} or succ
            b.readings = succ
            return list(set(succ.values()))
        if len(per_y) > MAX_VISIBLE:
            raise GraphTooLarge(
                f"belief {self.label_of_mask(b.mask)} can see {len(per_y)} observations at "
                f"once: 2^{len(per_y)} readings, past the bound of 2^{MAX_VISIBLE}"
            )
        deadline = self._deadline
        for i, s in enumerate(sorted(submasks(ymask))):
            if not i & 0x3FFF and deadline is not None and time.monotonic() > deadline:
                raise TimeLimit("belief-graph construction (one belief's 2^k readings)")
            low = s & -s
            rest = s ^ low
            single = per_y[low.bit_length() - 1]
            succ[s] = single | succ[rest] if rest else single
        b.readings = succ
        return list(set(succ.values()))

    def _common_actions(self, mask: int) -> list[str]:
        return self.dyn.common_actions(mask)

    # -- access -------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.beliefs)

    def held(self, bid: int) -> int | None:
        """The certificate's trap belief that belief ``bid`` loses by holding (None: it
        holds none, or that one is not in this graph)."""
        h = self._holds.get(self.beliefs[bid].mask)
        return None if h is None else self.index.get(h)

    def __getitem__(self, bid: int) -> Belief:
        return self.beliefs[bid]

    def names_of_mask(self, mask: int) -> tuple[str, ...]:
        return tuple(sorted(self.vertex_names[i] for i in bits(mask)))

    def label_of_mask(self, mask: int) -> str:
        return brief_names(self.names_of_mask(mask))

    def names(self, bid: int) -> tuple[str, ...]:
        """The world vertices of belief ``bid``, sorted."""
        return self.names_of_mask(self.beliefs[bid].mask)

    def brief(self, bid: int) -> str:
        """A belief as text says it: its vertices in natural order (``c2_0`` before
        ``c10_0``), and past :data:`BRIEF` of them the first few and the count
        (``{c0_0,c0_1,c0_2,c0_3,…: 154 in all}``). JSON keeps :meth:`label`."""
        return brief_names(self.names(bid))

    def label(self, bid: int) -> str:
        """A belief's full name, e.g. ``{pL,pR}`` (made once per belief): the key of
        plans in JSON; text uses :meth:`brief`."""
        labels = self.__dict__.setdefault("_labels", {})
        got = labels.get(bid)
        if got is None:
            got = labels[bid] = "{" + ",".join(self.names(bid)) + "}"
        return got

    def labels_of(self, ymask: int) -> tuple[str, ...]:
        """Observation labels of a Y-bitmask, in the order of Y."""
        return tuple(self.world.observations[i] for i in bits(ymask))

    def to_networkx(self) -> nx.DiGraph:
        """The belief graph as a DiGraph.

        Nodes carry ``vertices``, ``kind`` (observation/action), ``status``
        (open/goal/lose) and ``reason``; edges carry ``readings`` (list of
        observation tuples) or ``actions`` (list of action tuples).
        """
        import networkx as nx

        g = nx.DiGraph()
        for b in self.beliefs:
            g.add_node(
                b.id,
                vertices=self.names(b.id),
                kind="observation" if b.is_obs else "action",
                status=b.status,
                reason=b.reason,
                label=self.label(b.id),
            )
        for b in self.beliefs:
            if b.is_obs:
                for s, t in b.readings.items():
                    if not g.has_edge(b.id, t):
                        g.add_edge(b.id, t, readings=[])
                    g.edges[b.id, t]["readings"].append(self.labels_of(s))
            else:
                for a, t in b.actions:
                    if not g.has_edge(b.id, t):
                        g.add_edge(b.id, t, actions=[])
                    g.edges[b.id, t]["actions"].append(a)
        return g
