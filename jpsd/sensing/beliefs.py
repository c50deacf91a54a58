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

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..errors import TimeLimit
from ..runtime.interrupts import check_memory
from ..world.model import World
from .dynamics import (  # noqa: F401 - re-exported: the package reads them from here
    BRIEF,
    GOAL,
    LOSE,
    MAX_ACTION_SETS,
    MAX_VISIBLE,
    OPEN,
    Dynamics,
    GraphTooLarge,
    bits,
    brief_names,
    natural,
    submasks,
)
from .families import Readings

if TYPE_CHECKING:  # networkx costs 0.13 s to import: only to_networkx needs it
    import networkx as nx

#: refuse to grow a belief graph past this many beliefs (``--max-beliefs`` sets it)
MAX_BELIEFS = 500_000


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
        hope: set[int] | None = None,
        rep: dict[int, int] | None = None,
        won: set[int] | frozenset[int] = frozenset(),
        lost: set[int] | frozenset[int] = frozenset(),
    ) -> None:
        self.world = world
        # ``won`` / ``lost``: beliefs the caller knows to win / lose under this sensor (a
        # lattice search's, by monotonicity: won under a coarser sensor, lost under a
        # finer one): leaves here, so a verdict on this graph rests on them
        self._won, self._lost = won, lost
        # ``surely``: built for probability one (SPEC section 11), a belief holding an
        # almost-surely doomed vertex is a losing leaf (the fixpoint would find it lost)
        self._surely = surely
        # ``pick(mask, actions)``: the choices kept at an action belief (a policy's graph:
        # fewer choices for the robot, every outcome and reading kept, so a win here is
        # a win in the whole graph)
        self._pick = pick
        #: the policy's choices (None: every action kept)
        self.pick = pick
        #: built for a policy (``pick``): a belief that loses here may win in the whole graph
        self.policy = pick is not None
        # ``hope``: unexplored beliefs taken as won leaves (an optimistic graph: a loss
        # here is a loss in the whole graph, a win means nothing)
        self._hope = hope or set()
        self.optimistic = bool(hope)
        # ``rep``: a belief the robot forgets into a larger one of its kind (probability
        # one's subsumption, :mod:`jpsd.sensing.surely`): every edge into it goes to that
        # one instead, so the graph is the chain of (true vertex, remembered belief)
        # pairs, whose win is a win (the robot plays the larger belief's plan)
        self.rep = rep or {}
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
        #: the cover's readings at a belief (through the sets its Y(B) meets)
        self.readings: Readings | None = None
        if self.cover is not None:
            self.readings = Readings(self.cover, len(world.observations))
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
        if status == OPEN and (self._won or self._lost):  # (known before hoped)
            if mask in self._won:
                status, reason = GOAL, "it wins under a coarser sensor (so under this one)"
            elif mask in self._lost:
                status, reason = LOSE, "it loses under a finer sensor (so under this one)"
        if status == OPEN and mask in self._hope:
            status, reason = GOAL, "not explored (taken as won)"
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
            rep = self.rep
            if rep:
                b.actions = [(a, rep.get(t, t)) for a, t in b.actions]
            if self._pick is not None or rep:
                return list({t for _, t in b.actions})
            return list(dyn.targets(b.mask))
        per_y = dyn.per_y(b.mask)
        b.ymask = ymask = dyn.ymask(b.mask)
        succ: dict[int, int] = {}
        if self.cover is not None:
            assert self.readings is not None
            for s in self.readings.ordered(ymask):
                succ[s] = dyn.after(b.mask, s)
            if self._trap is not None:  # never none: no readings would be a vacuous win
                succ = {s: t for s, t in succ.items() if t in self._trap} or succ
            if self.rep:
                succ = {s: self.rep.get(t, t) for s, t in succ.items()}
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
