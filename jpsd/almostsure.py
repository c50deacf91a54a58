"""Probability one (SPEC section 11): almost-sure reachability on one cover's belief graph.

Everything that branches is chance with unknown positive probabilities: where
the robot starts, which observation a vertex emits, which edge an action takes,
which of a noisy sensor's readings is given. Only supports matter. A cover
suffices when some plan reaches a goal belief with probability 1 and never a
losing belief; plans may loop ("retry until the reading changes").

Invariants
----------
- The decision is SPEC section 11's nested fixpoint on the cover's lazily built
  belief graph (observation beliefs are chance nodes, action beliefs the
  robot's): Z starts as the beliefs not lost; W is the least fixpoint of goal
  beliefs, observation beliefs of Z whose every reading stays in Z and one
  reaches W, and action beliefs of Z with a choice into W; Z := W until stable.
- Every strong plan is an almost-sure plan, so whatever suffices under SPEC
  section 4 suffices here (``tests/test_almostsure.py`` holds the two, and an
  independent end-component algorithm, to each other).
- Solver-free, like :mod:`jpsd.checker`; the plan is a choice in every belief
  of Z that keeps to Z and steps down W's layers (so every loop can be left).

Examples
--------
A move that may slip back, forever in the worst case; the robot sees whether
it arrived (``g``) or not (``y``):

>>> from jpsd.world import world_from_dict
>>> slip = world_from_dict({
...     "name": "slip", "observation_vertices": ["p", "G"], "action_vertices": ["a", "aG"],
...     "edges": [{"from": "p", "to": "a", "labels": ["y"]},
...               {"from": "a", "to": "G", "labels": ["go"]},
...               {"from": "a", "to": "p", "labels": ["go"]},
...               {"from": "G", "to": "aG", "labels": ["g"]},
...               {"from": "aG", "to": "G", "labels": ["go"]}],
...     "initial": ["p"], "goal": ["G"]})
>>> from jpsd.beliefs import BeliefGraph
>>> from jpsd.checker import check
>>> finest = (0b01, 0b10)  # g, y
>>> g = BeliefGraph(slip, cover=finest)
>>> check(g, finest).sufficient, check_almost_sure(g, finest).sufficient
(False, True)
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

from .beliefs import GOAL, LOSE, OPEN, BeliefGraph
from .checker import CheckResult, Plan, required_successors
from .covers import normalize

SEMANTICS = ("strong", "almost-sure")


def almost_sure_region(graph: BeliefGraph, cover: Sequence[int]) -> tuple[list[bool], list[int]]:
    """(in Z, rank in the last round's W) per belief; rank -1 outside Z."""
    n = len(graph)
    req = required_successors(graph, cover)
    succ: list[set[int]] = []
    for b in graph.beliefs:
        if b.status != OPEN:
            succ.append(set())
        elif b.is_obs:
            succ.append(req[b.id] or set())
        else:
            succ.append({t for _, t in b.actions})
    inz = [b.status != LOSE for b in graph.beliefs]
    while True:
        rank = [-1] * n
        preds: list[list[int]] = [[] for _ in range(n)]
        missing = [0] * n
        queue: deque[int] = deque()
        for b in graph.beliefs:
            i = b.id
            if not inz[i]:
                continue
            if b.status == GOAL:
                rank[i] = 0
                queue.append(i)
            elif b.is_obs:
                if all(inz[t] for t in succ[i]):  # every reading stays in Z
                    missing[i] = 1  # one reading into W is enough
                    for t in succ[i]:
                        preds[t].append(i)
            else:
                for t in succ[i]:
                    if inz[t]:
                        preds[t].append(i)
        while queue:
            t = queue.popleft()
            for p in preds[t]:
                if rank[p] >= 0:
                    continue
                rank[p] = rank[t] + 1
                queue.append(p)
        w = [r >= 0 for r in rank]
        if w == inz:
            return inz, rank
        inz = w


def check_almost_sure(graph: BeliefGraph, cover: Sequence[int]) -> CheckResult:
    """Does ``cover`` suffice with probability one? With a (looping) plan or a reason."""
    cover = normalize(cover)
    inz, rank = almost_sure_region(graph, cover)
    winning = frozenset(i for i, z in enumerate(inz) if z)
    if not inz[graph.initial]:
        return CheckResult(False, cover, reason=_explain(graph, cover, inz), winning=winning)
    plan = Plan(graph, cover, graph.initial)
    todo = [graph.initial]
    while todo:
        b = todo.pop()
        if b in plan.steps:
            continue
        node = graph.beliefs[b]
        if node.status == GOAL:
            plan.steps[b] = ("goal",)
        elif node.is_obs:
            groups: dict[int, list[int]] = {}
            for i, m in enumerate(cover, start=1):
                if m & node.ymask:
                    groups.setdefault(m & node.ymask, []).append(i)
            branches = [(s, node.readings[s], tuple(idx)) for s, idx in groups.items()]
            plan.steps[b] = ("observation", branches)
            todo.extend(t for _, t, _ in branches)
        else:  # down W's layers: from every belief of the plan the goal stays reachable
            _, k = min((rank[t], k) for k, (_, t) in enumerate(node.actions) if 0 <= rank[t])
            acts, t = node.actions[k]
            plan.steps[b] = ("action", acts, t)
            todo.append(t)
    return CheckResult(True, cover, plan=plan, winning=winning)


def _explain(graph: BeliefGraph, cover: Sequence[int], inz: list[bool]) -> str:
    """A walk outside the almost-sure region, to a losing belief or a repeat."""
    lines = []
    b = graph.initial
    on_path: list[int] = []
    while True:
        node = graph.beliefs[b]
        if node.status == LOSE:
            lines.append(f"{graph.label(b)} is losing: {node.reason}")
            break
        if b in on_path:
            lines.append(
                f"{graph.label(b)} repeats: the robot can be kept among these beliefs, or "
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
            i, s = bad[0]
            t = node.readings[s]
            lines.append(
                f"at {graph.label(b)}, reading {i} shows {{{','.join(graph.labels_of(s))}}} "
                f"(with positive probability) and leads to {graph.label(t)}"
            )
        else:
            a, t = next(((a, t) for a, t in node.actions if t not in on_path), node.actions[0])
            lines.append(
                f"at {graph.label(b)}, no action reaches the goal with probability 1 "
                f"(e.g. {'+'.join(a)} leads to {graph.label(t)})"
            )
        b = t
    return "\n".join(lines)
