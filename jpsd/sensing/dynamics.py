"""What the world does to a belief, whatever the sensor (SPEC sections 2 and 6).

:class:`Dynamics` is one table per world, keyed by belief mask: a belief's status, its
readings' successors, its actions, and the per-world regions every search uses (the goal
distance, the doomed vertices of both semantics). :mod:`jpsd.sensing.beliefs` builds
graphs over it; this module knows no graph.

Invariant: every table is a pure function of the mask and the world, so forgetting one
(:meth:`Dynamics.trim`) costs only time.

>>> from jpsd.world.examples import door
>>> dyn = Dynamics(door())
>>> dyn.names_of_mask(dyn.initial)
('pL', 'pR')
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from functools import cached_property

from ..world.model import World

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

    @cached_property  # (read per belief by the searches: a dict hit, not a call)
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
            into = self.into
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

    @cached_property
    def hopeless(self) -> int:
        """Vertices from which no path of the world graph reaches a goal vertex (a mask)."""
        if "_hopeless" not in self.__dict__:
            self.goal_distance  # noqa: B018 - computes both
        return self.__dict__["_hopeless"]

    @cached_property
    def into(self) -> list[set[int]]:
        """Per vertex, the vertices with an edge into it (built once per world)."""
        got = self.__dict__.get("_into")
        if got is None:
            # (from the world's own edge list: no pass over the bits of every target mask)
            got = self.__dict__["_into"] = [set() for _ in self.vertex_names]
            vindex = self.vindex
            for v, edges in self.world.out_edges.items():
                i = vindex[v]
                for _, t in edges:
                    got[vindex[t]].add(i)
        return got

    @cached_property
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

    @cached_property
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
        names = self.vertex_names
        lines: list[str] = []
        for kind, u, lab, t, nxt in self.doomed_steps(v, most):
            if kind == "again":
                lines.append(f"{names[u]!r} again: the worst case can keep the robot "
                             "cycling, never forcing the goal")  # fmt: skip
            elif kind == "cut off":
                lines.append(f"no path of the world leads from {names[u]!r} to a goal vertex")
            elif kind == "observation":
                if len(self.by_label[u]) > 1 or t.bit_count() > 1:  # one edge on: no line
                    lines.append(f"at {names[u]!r}, observation {lab} may lead to {names[nxt]!r}")
            else:
                ends = (f"may end anywhere in {brief_names(self.names_of_mask(t))}, "
                        f"{names[nxt]!r} among them" if t.bit_count() > 1
                        else f"leads to {names[nxt]!r}")  # fmt: skip
                lines.append(f"at {names[u]!r}, no action forces the goal (even {lab}, the "
                             f"nearest to it, {ends})")  # fmt: skip
        return lines

    def doomed_steps(self, v: int, most: int = 200):
        """:meth:`doomed_walk`'s steps: ``(kind, vertex, label, targets mask, next)``, kind
        ``"observation"`` or ``"action"`` (the robot's nearest move, the worst case's
        doomed target), and last ``"again"`` or ``"cut off"`` (label, targets and next
        None)."""
        names, doomed, dist = self.vertex_names, self.doomed, self.goal_distance
        seen: set[int] = set()
        for _ in range(most):
            if v in seen:
                yield "again", v, None, None, None
                return
            if (self.hopeless >> v) & 1:
                yield "cut off", v, None, None, None
                return
            seen.add(v)
            options = self.by_label[v].items()

            def pick(t: int) -> int:  # a doomed target, a new one first, then the nearest
                return min(bits(t & doomed), key=lambda j: (j in seen, dist[j], names[j]))

            if (self.obs_mask >> v) & 1:
                lab, t = min(((lab, t) for lab, t in options if t & doomed), key=lambda lt: lt[0])
                kind = "observation"
            else:
                lab, t = min(options, key=lambda at: (min(dist[j] for j in bits(at[1])), at[0]))
                kind = "action"
            nxt = pick(t)
            yield kind, v, lab, t, nxt
            v = nxt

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
