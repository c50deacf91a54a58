"""Probability one decided on policies' graphs: where the plan search of
:mod:`jpsd.sensing.surely` gives way (past its work budget).

A policy's graph keeps some choices per action belief (ranked nearest the goal first) and
every outcome and reading, so a win there is a win (the robot plays the policy, choosing
at random among the kept choices where there are several); where the root loses, the
choices grow only where the loss runs through, and after :data:`POLICY_ROUNDS` rounds the
sensor's whole graph decides.
"""

from __future__ import annotations

from collections.abc import Sequence

from .almostsure import check_almost_sure
from .beliefs import OPEN, BeliefGraph, bits


def ranked_pick(dyn, kept: dict[int, int]):
    """A policy for :class:`BeliefGraph`'s ``pick``: at each action belief the first
    ``kept.get(mask, 1)`` choices in the order a person would try them, scored by their
    successor: no almost-surely doomed vertex, then the smallest farthest goal distance,
    then the smallest nearest one (some outcome one step closer: what the fixpoint's
    layers need), then the fewest vertices."""
    dist, doomed = dyn.goal_distance, dyn.doomed_surely
    far = len(dist) + 1
    ranked: dict[int, list] = {}

    def score(t: int) -> tuple[bool, float, float, int]:
        ds = [dist[v] for v in bits(t)]
        return (bool(t & doomed), max(ds, default=far), min(ds, default=far), t.bit_count())

    def pick(mask: int, actions: list) -> list:
        k = kept.get(mask, 1)
        if len(actions) <= k:
            return actions
        order = ranked.get(mask)
        if order is None:
            order = ranked[mask] = sorted(actions, key=lambda at: (score(at[1]), at[0]))
        return order[:k]

    return pick


#: policy graphs built before the sensor's whole graph is built instead, and the growth
#: of one round over the last below which it is built at once (a policy that grows this
#: slowly is closing in on a failure, which the whole graph proves faster)
POLICY_ROUNDS = 6
POLICY_GROWTH = 1.1


def policy_then_whole(
    world, cover: Sequence[int], dyn, deadline=None, max_beliefs=None, budget=None
):  # ``budget``: the beliefs summed over the policies' graphs (None: no bound)
    """Probability one decided on a policy's graph that grows only where it loses:
    ``(result, graph)``.

    Round one keeps one choice per action belief (:func:`ranked_pick`): where moving
    toward the goal works (slippery grids) that graph, a small part of the sensor's,
    already wins. Where the root loses, every action belief reachable from the root
    through beliefs outside the winning region gets its next choice, and the graph is
    built again. That is exact when no such belief has a choice left: a winning strategy
    of the whole graph, played until it meets the winning region, uses only those
    beliefs' choices, every outcome and reading of which the graph keeps. Beliefs holding
    an almost-surely doomed vertex are losing leaves throughout. After
    :data:`POLICY_ROUNDS` rounds, or past ``max_beliefs`` in one, the sensor's whole
    graph decides (its GraphTooLarge is the caller's). ``graph.policy`` says which:
    outside the winning region of a policy's graph a belief is not known to lose, but
    for those the root reaches through losing beliefs."""
    from .beliefs import GraphTooLarge

    kept: dict[int, int] = {}
    pick = ranked_pick(dyn, kept)
    last = spent = 0
    for _ in range(POLICY_ROUNDS if budget is None or budget > 0 else 0):
        try:
            graph = BeliefGraph(world, max_beliefs, deadline, cover=cover, dynamics=dyn,
                                surely=True, pick=pick)  # fmt: skip
        except GraphTooLarge:
            break
        res = check_almost_sure(graph, cover, converge=True)
        if res.sufficient:
            return res, graph
        spent += len(graph)
        if last and len(graph) < POLICY_GROWTH * last or budget is not None and spent > budget:
            break
        last = len(graph)
        grew = False
        seen, todo = {graph.initial}, [graph.initial]
        while todo:
            node = graph.beliefs[todo.pop()]
            if node.status != OPEN:
                continue
            if not node.is_obs:
                every = len(dyn.actions(node.mask))
                k = kept.get(node.mask, 1)
                if k < every:
                    kept[node.mask] = k + 1
                    grew = True
            for t in node.successors():
                if t not in seen and t not in res.winning:
                    seen.add(t)
                    todo.append(t)
        if not grew:
            return res, graph
    graph = BeliefGraph(world, max_beliefs, deadline, cover=cover, dynamics=dyn, surely=True)
    return check_almost_sure(graph, cover), graph
