"""The one backward attractor (jpsd.sensing.attractor) against a naive fixpoint."""

from hypothesis import given, settings
from hypothesis import strategies as st

from jpsd.sensing.attractor import Attractor


@st.composite
def and_or_graphs(draw):
    """Nodes 0..n-1, each AND or OR over a few successors; a few seeds."""
    n = draw(st.integers(1, 12))
    succ = [sorted(set(draw(st.lists(st.integers(0, n - 1), max_size=4)))) for _ in range(n)]
    is_and = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    seeds = sorted(set(draw(st.lists(st.integers(0, n - 1), max_size=3))))
    return succ, is_and, seeds


def _naive(succ, is_and, seeds):
    inside = set(seeds)
    while True:
        more = {
            p
            for p, ts in enumerate(succ)
            if p not in inside
            and ts
            and (all(t in inside for t in ts) if is_and[p] else any(t in inside for t in ts))
        }
        if not more:
            return inside
        inside |= more


def _build(succ, is_and):
    preds = [[] for _ in succ]
    for p, ts in enumerate(succ):
        for t in ts:
            preds[t].append(p)
    need = [(len(ts) if is_and[p] else 1) if ts else 0 for p, ts in enumerate(succ)]
    return Attractor(preds, need)


@settings(max_examples=300)
@given(and_or_graphs())
def test_the_attractor_is_the_least_fixpoint_and_its_ranks_rest_on_lower_ones(g):
    succ, is_and, seeds = g
    att = _build(succ, is_and)
    joined = att.add(seeds)
    want = _naive(succ, is_and, seeds)
    assert set(joined) == want == {i for i, r in enumerate(att.rank) if r >= 0}
    for p in want - set(seeds):
        r = att.rank[p]
        assert att.by[p] in succ[p] and att.rank[att.by[p]] == r - 1
        if is_and[p]:
            assert all(0 <= att.rank[t] < r for t in succ[p])


@settings(max_examples=200)
@given(and_or_graphs(), st.integers(0, 3))
def test_seeds_added_later_give_the_same_attractor(g, split):
    """add() again with more seeds: the same nodes join as with all seeds at once."""
    succ, is_and, seeds = g
    att = _build(succ, is_and)
    att.add(seeds[:split])
    att.add(seeds[split:])
    assert {i for i, r in enumerate(att.rank) if r >= 0} == _naive(succ, is_and, seeds)


@settings(max_examples=200)
@given(and_or_graphs())
def test_a_graph_met_lazily_gives_the_same_attractor(g):
    """Nodes and edges arriving one node at a time (extend, arrive), as the exhaustive
    twin explores: the same nodes join as on the graph given whole."""
    succ, is_and, seeds = g
    preds: list[list[int]] = [[] for _ in succ]
    att = Attractor(preds, ())
    for _ in succ:
        att.extend(0)
    att.add(seeds)
    for p, ts in enumerate(succ):
        if p in seeds or not ts:
            continue
        att.missing[p] = len(ts) if is_and[p] else 1
        for t in ts:
            preds[t].append(p)
            if att.rank[t] >= 0 and att.arrive(p, t):
                att.add([p])
    assert {i for i, r in enumerate(att.rank) if r >= 0} == _naive(succ, is_and, seeds)


@settings(max_examples=200)
@given(and_or_graphs(), st.data())
def test_a_resumed_attractor_joins_only_the_nodes_it_may(g, data):
    """resume(): nodes already ranked stay as they are; of the rest only those given a
    count may join, and they join exactly as the fixpoint with the others held out."""
    succ, is_and, seeds = g
    n = len(succ)
    ranked = set(data.draw(st.lists(st.integers(0, n - 1), max_size=4)))
    may = set(data.draw(st.lists(st.integers(0, n - 1), max_size=6))) - ranked
    rank = [0 if i in ranked else -1 for i in range(n)]
    preds = [[] for _ in succ]
    for p, ts in enumerate(succ):
        for t in ts:
            preds[t].append(p)
    need = {p: sum(1 for t in succ[p] if rank[t] < 0) if is_and[p] else 1 for p in may if succ[p]}
    start = [p for p in need if (need[p] == 0 if is_and[p] else any(rank[t] >= 0 for t in succ[p]))]
    att = Attractor.resume(preds, rank, need)
    att.add(start, 1)
    held_out = [ts if i in may or i in ranked else [] for i, ts in enumerate(succ)]
    want = _naive(held_out, is_and, sorted(ranked))
    assert {i for i, r in enumerate(rank) if r >= 0} == want
    assert all(rank[i] == 0 for i in ranked)
