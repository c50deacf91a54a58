"""Probability one (SPEC section 11): almost-sure reachability on one cover's belief graph.

Everything that branches is chance with unknown positive probabilities: where
the robot starts, which observation a vertex emits, which edge an action takes,
which of a noisy sensor's readings is given. Only supports matter. A cover
suffices when some plan reaches a goal belief with probability 1 and never a
losing belief; plans may loop ("retry until the reading changes").

Invariants
----------
- The decision is SPEC section 11's nested fixpoint, taken on pairs (true
  vertex, belief) rather than on beliefs alone. On beliefs alone it is not
  exact: a reading some vertex of a belief can give is not one the *true*
  vertex can give, so a robot that waits "until the goal shows" may wait
  forever (``tests/test_almostsure.py``, the wait-for-a world). Z starts as
  the beliefs not lost; a belief's *allowed* actions are those whose successor
  stays in Z, and an observation belief stays only if every reading does; W is
  every pair from which a goal belief is reachable through allowed actions
  and possible readings; Z keeps the beliefs all of whose pairs are in W;
  repeat until stable (the randomised belief-support strategies of
  Chatterjee et al., ICRA 2015: choose among the allowed actions at random).
- Every strong plan is an almost-sure plan, so whatever suffices under SPEC
  section 4 suffices here (``tests/test_almostsure.py`` holds the two, and an
  independent end-component algorithm, to each other).
- No pair graph is built: a pair's moves are masks (:class:`_Steps`), W is a
  backward search through the world's inverse edges that follows only the
  vertices each belief gained in the last round, and Z shrinks by worklist. A
  check costs a few passes over the sensor's beliefs, with bit operations.
- Solver-free, like :mod:`jpsd.sensing.checker`. The witness plan picks one allowed
  action per belief (the one that brings the most vertices nearest the goal)
  and is kept only if the Markov chain it makes on pairs reaches the goal
  from every pair; otherwise the cover still suffices, with the plan that
  picks among the allowed actions at random (``plan`` is None, ``reason``
  names the choices).

Examples
--------
A move that may slip back, forever in the worst case; the robot sees whether
it arrived (``g``) or not (``y``):

>>> from jpsd.world.model import world_from_dict
>>> slip = world_from_dict({
...     "name": "slip", "observation_vertices": ["p", "G"], "action_vertices": ["a", "aG"],
...     "edges": [{"from": "p", "to": "a", "labels": ["y"]},
...               {"from": "a", "to": "G", "labels": ["go"]},
...               {"from": "a", "to": "p", "labels": ["go"]},
...               {"from": "G", "to": "aG", "labels": ["g"]},
...               {"from": "aG", "to": "G", "labels": ["go"]}],
...     "initial": ["p"], "goal": ["G"]})
>>> from jpsd.sensing.beliefs import BeliefGraph
>>> from jpsd.sensing.checker import check
>>> finest = (0b01, 0b10)  # g, y
>>> g = BeliefGraph(slip, cover=finest)
>>> check(g, finest).sufficient, check_almost_sure(g, finest).sufficient
(False, True)
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from ..errors import TimeLimit
from .attractor import Attractor
from .beliefs import GOAL, LOSE, OPEN, BeliefGraph, bits
from .checker import CheckResult, Plan
from .covers import normalize
from .families import Readings

SEMANTICS = ("strong", "almost-sure")


class _Steps:
    """One cover's pair steps, computed on belief masks: never a pair graph.

    A pair (true vertex v, belief B) moves to pairs (t, B') for t in a *mask*: an
    observation vertex v emitting y moves, under each set g that shows y, to the
    vertices ``tmask(v, y)`` of ``B' = readings[g ∩ Y(B)]``; an action vertex under
    choice ``(acts, B')`` to the union of its ``acts`` edges in B'. So "can some
    successor of v reach the goal" is an AND of two masks, not a walk over pairs.
    """

    def __init__(self, graph: BeliefGraph, cover: Sequence[int]) -> None:
        dyn = graph.dyn
        self.by_label = dyn.by_label
        self.per_y = dyn._per_vertex_y
        #: per observation, the sets holding it (their masks: read inline below)
        at = Readings(cover, len(graph.world.observations)).index()
        self.sets_at = [[cover[i] for i in pos] for pos in at]
        #: (v, labels) -> the vertices v reaches by them: read inline by hot loops
        self.steps: dict[tuple[int, tuple[str, ...]], int] = {}

    def act(self, v: int, acts: tuple[str, ...]) -> int:
        """The vertices action vertex ``v`` can reach under the labels ``acts``."""
        key = (v, acts)
        got = self.steps.get(key)
        if got is None:
            row = self.by_label[v]
            got = 0
            for a in acts:
                got |= row.get(a, 0)
            self.steps[key] = got
        return got


def _tick(graph: BeliefGraph) -> None:
    """The fixpoint is bounded by the deadline its graph was built under (one pass over
    the graph at most past it)."""
    deadline = getattr(graph, "_deadline", None)
    if deadline is not None and time.monotonic() > deadline:
        raise TimeLimit("the almost-sure fixpoint")


def _predecessors(graph: BeliefGraph) -> list[list[int]]:
    """Per belief id, the open beliefs with a reading or a choice into it (with repeats:
    one entry per choice, so an action belief can count the choices it loses)."""
    pred: list[list[int]] = [[] for _ in graph.beliefs]
    for b in graph.beliefs:
        if b.status != OPEN:
            continue
        if b.is_obs:
            for t in set(b.readings.values()):
                pred[t].append(b.id)
        else:
            for _, t in b.actions:
                pred[t].append(b.id)
    return pred


def _inverse(graph: BeliefGraph) -> tuple[list[list[tuple[int, int]]], dict[str, int]]:
    """The world's edges backwards, per target vertex u: (label id, the vertices with a
    ``label`` edge into u). Observations keep their Y index as label id; actions come
    after them. One table per world (kept on its ``Dynamics``)."""
    dyn = graph.dyn
    got = getattr(dyn, "_almost_sure_inverse", None)
    if got is None:
        n_y = len(graph.world.observations)
        act_id: dict[str, int] = {}
        inv: list[dict[int, int]] = [{} for _ in dyn.by_label]
        # (label ids in the order of dyn.by_label's rows, then the world's own edge list:
        # no pass over the bits of every target mask)
        for v, row in enumerate(dyn.by_label):
            if not dyn.obs_mask >> v & 1:
                for lab in row:
                    act_id.setdefault(lab, n_y + len(act_id))
        vindex, yindex = dyn.vindex, graph.yindex
        for name, edges in graph.world.out_edges.items():
            v = vindex[name]
            is_obs = dyn.obs_mask >> v & 1
            for labels, t in edges:
                d = inv[vindex[t]]
                for lab in labels:
                    lid = yindex[lab] if is_obs else act_id[lab]
                    d[lid] = d.get(lid, 0) | 1 << v
        got = ([list(d.items()) for d in inv], act_id)
        dyn._almost_sure_inverse = got
    return got


def _into(graph: BeliefGraph, choice: dict[int, int] | None = None):
    """Per belief t, (predecessor a, label ids by which a's vertices can step into t): an
    observation belief's readings into t, an action belief's choices into t (or only
    ``choice[a]``)."""
    _, act_id = _inverse(graph)
    into: list[list[tuple[int, int]]] = [[] for _ in graph.beliefs]
    for b in graph.beliefs:
        if b.status != OPEN:
            continue
        by_t: dict[int, int] = {}
        if b.is_obs:
            for sread, t in b.readings.items():
                by_t[t] = by_t.get(t, 0) | sread
        else:
            if choice is None:
                picked = b.actions
            elif b.id in choice:  # the chain moves only inside Z, where each has one
                picked = [b.actions[choice[b.id]]]
            else:
                continue
            for acts, t in picked:
                for lab in acts:
                    by_t[t] = by_t.get(t, 0) | 1 << act_id[lab]
        for t, lids in by_t.items():
            into[t].append((b.id, lids))
    return into


#: vertex sets whose steps :func:`_reach` keeps per world before it starts again
SRC_CACHE = 200_000


def _reach(graph, inz: list[bool], into, delay: dict[int, int] | None = None):
    """Per belief, the vertices v whose pair (v, B) reaches a goal belief through beliefs
    of Z (observation beliefs by any reading, action beliefs by the steps ``into`` lists),
    and per belief ``(round, new mask)`` layers: the round a vertex joins in is its
    pair's distance to the goal.

    ``delay``: goal beliefs (ids) that join at a later round (an unexplored belief taken
    as won at its estimated distance, :mod:`jpsd.sensing.surely`): which beliefs win is
    the same, only the layers say how near each looks.

    Backwards and incremental: only the vertices a belief gained last round are
    followed, through the world's inverse edges, as masks."""
    inv, _ = _inverse(graph)
    # the step into a vertex set, per label, is the world's alone: kept on its Dynamics,
    # since each round (and each search round) meets the same beliefs' layers again
    cache = graph.dyn.__dict__.setdefault("_almost_sure_src", {})
    if len(cache) > SRC_CACHE:
        cache.clear()
    beliefs = graph.beliefs
    won = [0] * len(beliefs)
    layers: list[list[tuple[int, int]]] = [[] for _ in beliefs]
    frontier = []
    pending: dict[int, list[int]] = {}
    for b in beliefs:
        if inz[b.id] and b.status == GOAL:
            late = delay.get(b.id, 0) if delay else 0
            if late > 0:
                pending.setdefault(late, []).append(b.id)
                continue
            won[b.id] = b.mask
            layers[b.id].append((0, b.mask))
            frontier.append((b.id, b.mask))
    r = 0
    masks = [b.mask for b in beliefs]
    while frontier or pending:
        _tick(graph)
        if not frontier:
            r = min(pending) - 1
        r += 1
        gain: dict[int, int] = {}
        for a in pending.pop(r, ()):
            gain[a] = masks[a]
        for t, new in frontier:
            got = cache.get(new)
            if got is None:
                src: dict[int, int] = {}  # label id -> vertices stepping into ``new`` by it
                have = 0  # the label ids of ``src``, as a mask
                rest = new
                while rest:
                    low = rest & -rest
                    rest ^= low
                    for lid, vs in inv[low.bit_length() - 1]:
                        src[lid] = src.get(lid, 0) | vs
                        have |= 1 << lid
                got = cache[new] = (src, have)
            src, have = got
            for a, lids in into[t]:
                common = lids & have
                if not common or not inz[a]:
                    continue
                m = 0
                while common:
                    low = common & -common
                    common ^= low
                    m |= src[low.bit_length() - 1]
                m &= masks[a] & ~won[a]
                if m:
                    gain[a] = gain.get(a, 0) | m
        frontier = []
        for a, m in gain.items():
            m &= ~won[a]
            if not m:
                continue
            won[a] |= m
            layers[a].append((r, m))
            frontier.append((a, m))
    return won, layers


def almost_sure_region(
    graph: BeliefGraph,
    cover: Sequence[int],
    converge: bool = False,
    delay: dict[int, int] | None = None,
):
    """(in Z per belief, the goal-reaching vertices and their layers per belief, the
    steps, and whether Z is final). ``converge``: go on to the final Z even once the
    initial belief is out (the winning region then names what a failure rests on).

    A belief leaving Z tells only its predecessors (an observation belief leaves
    with any reading, an action belief once its last choice into Z is gone); W is
    recomputed per round on masks. Rounds end when W keeps every vertex of Z.
    """
    steps = _Steps(graph, cover)
    beliefs = graph.beliefs
    inz = [True] * len(beliefs)
    into = _into(graph)
    # leaving Z is the losing side's attractor: a reading that leaves takes an observation
    # belief out, an action belief leaves once its last choice has (one entry per choice)
    outside = Attractor(
        _predecessors(graph),
        (len(b.actions) if b.status == OPEN and not b.is_obs else 1 for b in beliefs),
    )

    def shrink(out: list[int]) -> None:
        """Take ``out`` and everything that must follow out of Z."""
        for a in outside.add(out):
            inz[a] = False

    shrink([b.id for b in beliefs if b.status == LOSE or (b.status == OPEN and not b.is_obs
                                                           and not b.actions)])  # fmt: skip
    while True:
        won, layers = _reach(graph, inz, into, delay)
        out = [b.id for b in beliefs if inz[b.id] and won[b.id] != b.mask]
        if not out or (not converge and graph.initial in out):
            # Z only shrinks: once the initial belief is out, the verdict is known (Z is
            # then not final, and says nothing of the other beliefs: ``converged`` False)
            for a in out:
                inz[a] = False
            return inz, (won, layers), steps, not out
        shrink(out)


def doomed_readings(graph: BeliefGraph, cover: Sequence[int]) -> set[int] | None:
    """The merged readings a hopeless start uses, or None when every start vertex has some
    path to a goal belief.

    A start vertex v whose pair (v, initial) reaches no goal belief by any moves and
    readings fails the cover whatever the plan (v is a start of positive probability).
    The readings of v's possible futures (pairs reached from (v, initial)) are what that
    rests on: a finer partition keeping each of them inside one block reads every one
    of those beliefs exactly as this cover does (its block of a shown y lies inside
    ours and holds the reading), so v is as doomed there. Usually far fewer than every
    merged reading of the graph: the cores of the partition search stay small.
    """
    cover = normalize(cover)
    won, _ = _reach(graph, [True] * len(graph.beliefs), _into(graph))
    root = graph.beliefs[graph.initial]
    lost = root.mask & ~won[graph.initial]
    if not lost:
        return None
    merged: set[int] = set()

    def keep(sread: int) -> None:
        if sread & (sread - 1):
            merged.add(sread)

    for _ in _forward(graph, _Steps(graph, cover), lost & -lost, lambda b: b.actions, keep):
        pass
    return merged


class _Rounds:
    """Per belief, the round each vertex joined W in (its pair's distance to the goal),
    read off the layers once per belief asked about: a belief far from the goal has
    hundreds of layers, and every choice's score asks about each of its vertices."""

    def __init__(self, layers: list[list[tuple[int, int]]]) -> None:
        self.layers = layers
        self.table: dict[int, dict[int, int]] = {}

    def first(self, t: int, tmask: int) -> int:
        """The nearest goal distance among the pairs of ``tmask`` in belief ``t`` (-1:
        none reaches it)."""
        d = self.table.get(t)
        if d is None:
            d = self.table[t] = {v: r for r, m in self.layers[t] for v in bits(m)}
        return min((d[v] for v in bits(tmask) if v in d), default=-1)


def _chain_reaches(graph, steps: _Steps, inz, choice: dict[int, int]) -> bool:
    """The Markov chain the fixed ``choice`` makes on pairs reaches a goal belief from every
    pair it reaches from the initial belief (a finite chain: then with probability 1).
    Forward on masks from the initial belief; inside Z no losing belief is reachable."""
    won, _ = _reach(graph, inz, _into(graph, choice))
    start = graph.beliefs[graph.initial].mask
    picks = lambda b: [b.actions[choice[b.id]]]  # noqa: E731 - the chain's one choice
    return not any(new & ~won[a] for a, new in _forward(graph, steps, start, picks))


def _forward(graph, steps: _Steps, start: int, picks, reading=None):
    """Pairs reached forward from (the vertices ``start`` of) the initial belief: yields
    (belief id, vertices newly reached there), following every reading a true vertex can
    give (each told to ``reading``) and, at action beliefs, the choices ``picks(b)``."""
    beliefs = graph.beliefs
    seen = [0] * len(beliefs)
    seen[graph.initial] = start
    todo = [(graph.initial, start)]
    while todo:
        a, new = todo.pop()
        yield a, new
        b = beliefs[a]
        if b.status != OPEN:
            continue
        out: dict[int, int] = {}
        if b.is_obs:
            for v in bits(new):
                for y, tm in steps.per_y[v]:
                    for g in steps.sets_at[y]:
                        sread = g & b.ymask
                        if reading is not None:
                            reading(sread)
                        t = b.readings[sread]
                        out[t] = out.get(t, 0) | tm
        else:
            for acts, t in picks(b):
                m = 0
                for v in bits(new):
                    m |= steps.act(v, acts)
                out[t] = out.get(t, 0) | m
        for t, m in out.items():
            m &= ~seen[t]
            if m:
                seen[t] |= m
                todo.append((t, m))


def check_almost_sure(
    graph: BeliefGraph, cover: Sequence[int], converge: bool = False, region=None
) -> CheckResult:
    """Does ``cover`` suffice with probability one? With a (looping) plan or a reason.

    ``converge``: a failure's ``winning`` is the whole winning region (else it may be
    empty: the fixpoint stops once the initial belief is out). ``region``: what
    :func:`almost_sure_region` already gave for this graph and cover."""
    cover = normalize(cover)
    inz, (won, layers), steps, final = region or almost_sure_region(graph, cover, converge)
    winning = frozenset(i for i, z in enumerate(inz) if z) if final else frozenset()
    if not inz[graph.initial]:
        reason = _explain(graph, cover, inz, won)
        return CheckResult(False, cover, reason=reason, winning=winning)
    far = 1 << 62
    rounds = _Rounds(layers)
    allowed: dict[int, list[int]] = {}
    choice: dict[int, int] = {}
    for b in graph.beliefs:
        if not inz[b.id] or b.status != OPEN or b.is_obs:
            continue
        ks = [k for k, (_, t) in enumerate(b.actions) if inz[t]]
        allowed[b.id] = ks

        def score(k: int, b=b) -> tuple[int, int, int]:
            acts, t = b.actions[k]
            best = [rounds.first(t, steps.act(v, acts)) for v in bits(b.mask)]
            return (-sum(r >= 0 for r in best), sum(r if r >= 0 else far for r in best), k)

        choice[b.id] = ks[0] if len(ks) == 1 else min(ks, key=score)

    if not _chain_reaches(graph, steps, inz, choice):
        names = []
        for b_id, ks in sorted(allowed.items()):
            # a belief with one vertex is an MDP state: the fixed choice there is fine
            if len(ks) > 1 and graph.beliefs[b_id].mask.bit_count() > 1:
                acts = " or ".join("+".join(graph.beliefs[b_id].actions[k][0]) for k in ks)
                names.append(f"at {graph.brief(b_id)}: {acts}")
        return CheckResult(
            True,
            cover,
            reason="suffices when the robot chooses at random among the allowed actions "
            "(the fixed choice per belief that was tried can loop forever): "
            + "; ".join(names[:6]),
            winning=winning,
        )
    plan = Plan(graph, cover, graph.initial)
    todo = [graph.initial]
    while todo:
        b_id = todo.pop()
        if b_id in plan.steps:
            continue
        node = graph.beliefs[b_id]
        if node.status == GOAL:
            plan.steps[b_id] = ("goal",)
        elif node.is_obs:
            groups: dict[int, list[int]] = {}
            for i, m in enumerate(cover, start=1):
                if m & node.ymask:
                    groups.setdefault(m & node.ymask, []).append(i)
            branches = [(s, node.readings[s], tuple(idx)) for s, idx in groups.items()]
            plan.steps[b_id] = ("observation", branches)
            todo.extend(t for _, t, _ in branches)
        else:
            acts, t = node.actions[choice[b_id]]
            plan.steps[b_id] = ("action", acts, t)
            todo.append(t)
    return CheckResult(True, cover, plan=plan, winning=winning)


def _explain(graph: BeliefGraph, cover: Sequence[int], inz: list[bool], won: list[int]) -> str:
    """A walk outside the almost-sure region, to a losing belief, a repeat, or a vertex
    from which the goal cannot be reached however the robot chooses."""
    lines = []
    b = graph.initial
    on_path: list[int] = []
    while True:
        node = graph.beliefs[b]
        if node.status == LOSE:
            lines.append(f"{graph.brief(b)} is losing: {node.reason}")
            break
        if b in on_path:
            lines.append(
                f"{graph.brief(b)} repeats: the robot can be kept among these beliefs, or "
                "sent where it loses, with positive probability whatever it does"
            )
            break
        on_path.append(b)
        if node.is_obs:
            bad = [
                (i, m & node.ymask)
                for i, m in enumerate(cover, start=1)
                if (m & node.ymask) in node.readings and not inz[node.readings[m & node.ymask]]
            ]
            if not bad:
                v = next(v for v in bits(node.mask) if not won[b] >> v & 1)
                lines.append(
                    f"at {graph.brief(b)}, if the robot is really at {graph.vertex_names[v]!r}, "
                    "no choice the readings allow ever reaches the goal (it may wait forever)"
                )
                break
            i, s = bad[0]
            t = node.readings[s]
            lines.append(
                f"at {graph.brief(b)}, reading {i} shows {{{','.join(graph.labels_of(s))}}} "
                f"(with positive probability) and leads to {graph.brief(t)}"
            )
        else:
            a, t = next(((a, t) for a, t in node.actions if t not in on_path), node.actions[0])
            lines.append(
                f"at {graph.brief(b)}, no action reaches the goal with probability 1 "
                f"(e.g. {'+'.join(a)} leads to {graph.brief(t)})"
            )
        b = t
    return "\n".join(lines)
