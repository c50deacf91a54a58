"""The exhaustive per-sensor check: every belief a sensor reaches, then the fixpoint.

The independent reference :meth:`jpsd.sensing.oracle.Oracle.decide` (the plan
search) is tested against (``tests/test_plansearch.py``) and measured against
(``scripts/bench_plansearch.py``). Same question, same call, same :class:`Verdict`, under
either semantics (an almost-sure oracle's twin builds the sensor's whole graph and runs
the plain fixpoint of SPEC section 11); a strong loss is still found early, a win only
after the sensor's whole graph is built. Both fixpoints are the one attractor of
:mod:`jpsd.sensing.attractor`.

>>> from jpsd.sensing.oracle import Oracle
>>> from jpsd.world.examples import door
>>> o = Oracle(door())
>>> decide_exhaustive(o, [0b01, 0b10]).sufficient, decide_exhaustive(o, [0b11]).sufficient
(True, False)
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence

from ..errors import MemoryLimit, TimeLimit
from . import beliefs as _beliefs
from .attractor import Attractor
from .families import Readings
from .oracle import _ACT, _LOSE, _OBS, _WIN, Oracle, Verdict, trap_of
from .verdicts import node_kind


def decide_exhaustive(
    self: Oracle,
    sets: Sequence[int],
    assume_lose: Iterable[int] | set[int] = frozenset(),
    assume_win: Iterable[int] | set[int] = frozenset(),
) -> Verdict:
    """The same question by exploring *every* belief the sensor reaches.

    Kept as the independent reference the plan search is tested against
    (and measured against in ``scripts/bench_plansearch.py``); a loss is
    still found early, a win only after the whole graph is built.

    Under an almost-sure oracle (SPEC section 11) the sensor's whole graph is built and
    decided by the plain fixpoint (:func:`~jpsd.sensing.almostsure.check_almost_sure`):
    the naive twin of the probability-one search, with the same call and the same
    :class:`Verdict`'s ``sufficient``, ``win`` and ``lose`` (assumptions are ignored,
    which is always sound).
    """
    if self.semantics == "almost-sure":
        return _almost_sure(self, sets)
    self.calls += 1
    dyn = self.dyn
    dyn.trim()
    assume_lose = assume_lose if isinstance(assume_lose, set | frozenset) else set(assume_lose)
    assume_win = assume_win if isinstance(assume_win, set | frozenset) else set(assume_win)
    readings = Readings(sets, self.n)
    ids: dict[int, int] = {}
    masks: list[int] = []
    kind: list[int] = []
    succ: list[list[int]] = []  # per node: successor ids (obs: parallel to proj)
    proj: list[list[int]] = []  # obs nodes: the reading projections
    ymasks: list[int] = []
    preds: list[list[int]] = []
    # the losses, as the graph grows: an observation node falls with one successor, an
    # action node once every successor has (its count is set when it is expanded)
    lost = Attractor(preds, ())
    assumed = False  # a proof of loss used an assumed loser

    def node(m: int) -> int:
        i = ids.get(m)
        if i is not None:
            return i
        i = len(masks)
        ids[m] = i
        masks.append(m)
        k = node_kind(dyn, m, assume_win, assume_lose)
        kind.append(k)
        succ.append([])
        proj.append([])
        ymasks.append(0)
        preds.append([])
        lost.extend(1)
        if k == _LOSE:
            lost.add([i])  # (no predecessor yet: it falls alone)
        return i

    def dead(i: int) -> bool:
        return lost.rank[i] >= 0

    root = node(dyn.initial)
    fell = kind[root] == _LOSE
    stack = [root]
    deadline, bound, steps = self.deadline, _beliefs.MAX_BELIEFS, 0
    while stack and not fell:
        steps += 1
        if not steps & 63:  # one sensor's graph can be huge: bounded like any build
            if deadline is not None and time.monotonic() > deadline:
                raise TimeLimit("one sensor's check")
            if len(masks) > bound:
                raise MemoryLimit(f"one sensor's check (past {bound} beliefs; --max-beliefs)")
        i = stack.pop()
        k = kind[i]
        if (k != _OBS and k != _ACT) or succ[i]:
            continue  # a leaf, or expanded already
        m = masks[i]
        out = succ[i]
        if k == _OBS:
            ymasks[i] = ym = dyn.ymask(m)
            ps = proj[i] = readings.at(ym)
            for s in ps:
                out.append(node(dyn.after(m, s)))
        else:
            out.extend([node(t) for t in dyn.targets(m)])
            lost.missing[i] = len(out)
        for t in out:
            preds[t].append(i)
            if dead(t):
                if lost.arrive(i, t) and root in lost.add([i]):
                    fell = True
                    break
            elif kind[t] >= _OBS and not succ[t]:
                stack.append(t)
    n_nodes = len(masks)
    self.beliefs += n_nodes
    self.most_beliefs = max(self.most_beliefs, n_nodes)
    self.sizes.append(n_nodes)
    if fell:
        lose = {masks[i] for i in range(n_nodes) if dead(i)}
        trap, assumed, _ = trap_of(root, kind, succ, proj, masks, assume_lose, dead)
        return Verdict(False, set(), lose, None, None if assumed else trap, n_nodes)
    # complete exploration: the least fixpoint by the backward attractor of the wins
    back: list[list[int]] = [[] for _ in range(n_nodes)]
    for i in range(n_nodes):
        if kind[i] >= _OBS:
            for t in set(succ[i]):
                back[t].append(i)
    wins = Attractor(back, (len(set(succ[i])) if kind[i] == _OBS else 1 for i in range(n_nodes)))
    wins.add(i for i in range(n_nodes) if kind[i] == _WIN)
    rank = wins.rank
    win = {masks[i] for i in range(n_nodes) if rank[i] >= 0}
    lose = {masks[i] for i in range(n_nodes) if rank[i] < 0}
    if rank[root] >= 0:
        plan: set[int] = set()
        seen_nodes = {root}
        work = [root]
        while work:
            i = work.pop()
            if kind[i] == _OBS:
                plan.add(ymasks[i])
                nxt = succ[i]
            elif kind[i] == _ACT:
                r = rank[i]
                nxt = [next(t for t in succ[i] if 0 <= rank[t] < r)]
            else:
                continue
            for t in nxt:
                if t not in seen_nodes:
                    seen_nodes.add(t)
                    work.append(t)
        # a plan that ends at assumed winners is no certificate of its own
        masks_of_plan = None if assume_win else tuple(plan)
        return Verdict(True, win, lose, masks_of_plan, None, n_nodes)
    trap, assumed, _ = trap_of(root, kind, succ, proj, masks, assume_lose, lambda t: rank[t] < 0)
    return Verdict(False, win, lose, None, None if assumed else trap, n_nodes)


def _almost_sure(self: Oracle, sets: Sequence[int]) -> Verdict:
    """:func:`decide_exhaustive` under probability one: the whole graph, the fixpoint."""
    from .almostsure import check_almost_sure
    from .beliefs import BeliefGraph

    self.calls += 1
    graph = BeliefGraph(self.world, deadline=self.deadline, cover=sets, dynamics=self.dyn,
                        surely=True)  # fmt: skip
    res = check_almost_sure(graph, sets, converge=True)
    masks = [b.mask for b in graph.beliefs]
    win = {masks[i] for i in res.winning}
    self.beliefs += len(masks)
    self.most_beliefs = max(self.most_beliefs, len(masks))
    self.sizes.append(len(masks))
    return Verdict(res.sufficient, win, set(masks) - win, None, None, len(masks))
