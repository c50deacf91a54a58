"""The oracle's probability one: ``Oracle.decide`` under almost-sure (SPEC section 11).

One sensor of a lattice search: the strong plan first (a strong plan reaches the goal with
probability one), the sensor's whole graph where it is small, then the plan search of
:mod:`jpsd.sensing.surely` within :func:`lattice_cap`: past it the sensor is undecided,
never "fails" (``check`` alone goes on to policies' graphs, :mod:`jpsd.sensing.policies`).

Invariants
----------
- A verdict's trap is the merged readings its loss rests on (a partition keeping each of
  them together fails too); a win carries its plan (``Verdict.policy`` and ``rep``) so
  :func:`~jpsd.sensing.certify.certified_check` re-checks it without searching again.
- Verdicts are kept per sensor (``Oracle.verdicts``, the last :data:`VERDICTS`).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import Undecided
from .almostsure import check_almost_sure
from .beliefs import BeliefGraph, GraphTooLarge
from .surely import search
from .verdicts import Verdict

#: a lattice search's budget per sensor (the plan search's work): past it the sensor is
#: undecided there (``check`` alone has no such budget but
#: :data:`~jpsd.sensing.surely.WORK` and the belief bound). The slippery room map's wins
#: take up to 27,000; one sensor there is undecided at 500,000 beliefs, and cost optimize
#: 45 s of 54 before this budget. Global localisation with failing moves, 24 colours, has
#: one win at 63,000: undecided here, growth skips it, the optimum is still proved
LATTICE_WORK = 50_000
#: ``--max-beliefs`` above this raises the lattice budget to it (beliefs.MAX_BELIEFS)
DEFAULT_MAX_BELIEFS = 500_000
#: a lattice search decides a sensor on its whole graph first where that has at most
#: this many beliefs, until TOO_LARGE sensors in a row had more
SMALL_WHOLE = 2048
TOO_LARGE = 3


def _small_whole(oracle, sets: Sequence[int]):
    """``(result, graph)`` on the sensor's whole graph where it has at most
    :data:`SMALL_WHOLE` beliefs, else None. A lattice search asks similar sensors, so once
    :data:`TOO_LARGE` in a row had more, the oracle stops trying (a large world's loss is
    proved by the search in a few hundred beliefs; a small world's whole graph costs one
    fixpoint where the search's rounds cost several)."""
    if oracle._too_large >= TOO_LARGE:
        return None
    try:
        graph = BeliefGraph(oracle.world, SMALL_WHOLE, oracle.deadline, cover=sets,
                            dynamics=oracle.dyn, surely=True)  # fmt: skip
    except GraphTooLarge:
        oracle._too_large += 1
        return None
    oracle._too_large = 0
    return check_almost_sure(graph, sets), graph


# -- the oracle's probability one (``Oracle.decide`` under almost-sure) --------------
def oracle_verdict(oracle, sets: Sequence[int], assume_lose=(), assume_win=()) -> Verdict:
    """``oracle.decide(sets)`` with probability one (an :class:`~jpsd.sensing.oracle.Oracle`
    whose counters it keeps): the strong plan first, the whole graph where it is small,
    then :func:`search` within the lattice budget. The trap is the merged readings a
    failure rests on: a finer partition that keeps each of them together fails too (the
    cores of the partition search). Verdicts are kept per sensor (``oracle.verdicts``).

    ``assume_lose`` / ``assume_win``: beliefs known to lose / win under this sensor (a
    lattice search's, by monotonicity, SPEC section 11): leaves of the plan search. A
    win resting on them has no plan of its own (``policy`` None: a certificate is
    searched afresh), and a trap resting on one is no core (``trap`` None)."""
    key = tuple(sorted(sets))
    got = oracle.verdicts.get(key)
    if got is None:
        got, rests = _oracle_verdict(oracle, sets, assume_lose, assume_win)
        if rests:  # (kept only where it stands alone: a later caller may assume nothing)
            return got
        oracle.verdicts[key] = got
        if len(oracle.verdicts) > VERDICTS:  # the oldest first (dicts keep their order)
            del oracle.verdicts[next(iter(oracle.verdicts))]
    return got


#: probability one's verdicts an oracle keeps (each holds its won and lost beliefs)
VERDICTS = 64
#: searches stopped at a budget an oracle keeps, to go on with a larger one
PAUSED = 8


def _oracle_verdict(
    oracle, sets: Sequence[int], assume_lose=(), assume_win=()
) -> tuple[Verdict, bool]:
    """The verdict, and whether it rests on the assumptions."""
    from .almostsure import doomed_readings

    won = assume_win if isinstance(assume_win, set | frozenset) else frozenset(assume_win)
    lost = assume_lose if isinstance(assume_lose, set | frozenset) else frozenset(assume_lose)

    root = oracle.dyn.initial
    if root & oracle.dyn.doomed_surely:  # a start no sensor can save: no merge to blame
        oracle.calls += 1
        return Verdict(False, set(), {root}, None, (), 1, ()), False
    # a search a smaller budget stopped goes on (its strong plan and whole graph are
    # known to have answered nothing, and its assumptions still hold)
    paused = oracle.paused.pop(key := tuple(sorted(sets)), None)
    if paused is None:
        strong = _strong_first(oracle, sets)
        if strong is not None:
            return strong, False
    oracle.calls += 1
    try:
        got = _small_whole(oracle, sets) if paused is None else None
        assumed = got is None and bool(won or lost)  # (the whole graph assumes nothing)
        if paused is not None:
            assumed = assumed or paused["assumed"]
        if got is None:
            cap = lattice_cap(oracle)
            paused = paused or {}
            got = search(oracle.world, sets, oracle.dyn, oracle.deadline, budget=cap,
                         won=won, lost=lost, paused=paused)  # fmt: skip
            if got is None and "state" in paused:
                paused["assumed"] = assumed
                oracle.paused[key] = paused
                while len(oracle.paused) > PAUSED:  # the oldest first
                    del oracle.paused[next(iter(oracle.paused))]
            if got is None:
                # a lattice search asks hundreds of sensors: past the search's budget one
                # is undecided (policies' graphs after it decided nothing more on the
                # slippery room map nor on global localisation with failing moves, and
                # took 1.5-26 s a sensor; ``check`` alone still builds them)
                raise GraphTooLarge(
                    f"the almost-sure plan search passed its budget of {cap} beliefs "
                    "(--max-beliefs N above its default raises it)"
                )
        res, graph = got
        oracle.by_search += 1
    except GraphTooLarge as err:
        oracle.undecided += 1
        raise Undecided(f"one sensor's check: {err}") from None
    n_nodes = len(graph)
    oracle.beliefs += n_nodes
    oracle.most_beliefs = max(oracle.most_beliefs, n_nodes)
    oracle.sizes.append(n_nodes)
    masks = [b.mask for b in graph.beliefs]
    win = {masks[i] for i in res.winning}
    # an early verdict (almostsure.py stops once the root is out) proves only the root
    lose = set(masks) - win if win and not graph.policy else {masks[graph.initial]}
    if graph.optimistic:  # the unexplored taken as won: a loss is a loss, a win nothing
        win = set()
    # a verdict resting on the caller's assumptions: a win without a plan of its own, a
    # loss without a core (a finer partition need not lose where the assumed loser did)
    rests = assumed and any(m in won or m in lost for m in masks)
    if res.sufficient:
        if graph.policy:
            lose = set()
        if rests:
            return Verdict(True, win, lose, None, None, n_nodes), True
        return Verdict(True, win, lose, None, None, n_nodes, policy=graph.pick or "whole",
                       rep=dict(graph.rep)), False  # fmt: skip
    if rests and any(m in lost for m in masks):
        return Verdict(False, win, lose, None, None, n_nodes), True
    # the merged readings the root's losing part uses: first, where a start vertex can
    # never reach the goal, its futures' readings alone (almostsure.doomed_readings).
    # Else every belief reachable from the root through beliefs not known to win. A
    # partition R finer than this one that keeps each of them together reads those
    # beliefs exactly as this one does, and the winning beliefs they lead to still win
    # under R (refinement is monotone), so R fails; so does every coarsening of R,
    # i.e. every partition keeping them together. With no winning region known (the
    # fixpoint stopped early) that is every belief reached.
    merged = doomed_readings(graph, sets)
    if merged is None:
        known = res.winning
        seen = {graph.initial}
        todo = [graph.initial]
        merged = set()
        while todo:
            b = graph.beliefs[todo.pop()]
            if b.is_obs:
                merged.update(s for s in b.readings if s.bit_count() > 1)
            for t in b.successors():
                if t not in seen and t not in known:
                    seen.add(t)
                    todo.append(t)
    return Verdict(False, win, lose, None, tuple(sorted(merged)), n_nodes), False


def lattice_cap(oracle) -> int:
    """A lattice search's budget per sensor: the caller's bound, ``--max-beliefs`` where
    it was raised, else :data:`LATTICE_WORK`."""
    from . import beliefs

    if oracle.bound:
        return oracle.bound
    if beliefs.MAX_BELIEFS > DEFAULT_MAX_BELIEFS:
        return beliefs.MAX_BELIEFS
    return min(LATTICE_WORK, beliefs.MAX_BELIEFS)


def _strong_first(oracle, sets: Sequence[int]) -> Verdict | None:
    """The strong plan search's verdict where it finds a plan (every strong plan
    reaches the goal with probability one, SPEC section 11), else None: its losses
    say nothing here, so only its wins are kept (they are won with probability one
    too). One plan from the root, not the sensor's whole belief-support graph.

    The exception is a sensor of one reading: the belief then follows one path
    whatever the world does, so chance gives the robot nothing the worst case does
    not, and "fails" is final, and the trap is that one reading (only the blind sensor keeps
    it together)."""
    if oracle.world.stipulations:
        return None
    if len(sets) > 1 and oracle.dyn.initial & oracle.dyn.doomed:
        return None  # a start doomed in the worst case: no strong plan, and no trap here
    oracle.semantics = "strong"
    try:
        got = oracle.decide(sets)
    except Undecided:  # past the bound in the worst case: the fixpoint may still decide
        oracle.undecided -= 1
        oracle.calls -= 1
        return None
    finally:
        oracle.semantics = "almost-sure"
    if not got.sufficient:
        if len(sets) == 1:  # one reading: the worst case's "fails" is final here too
            return Verdict(False, set(), {oracle.dyn.initial}, None, tuple(sets),
                           got.beliefs, tuple(sets))  # fmt: skip
        oracle.calls -= 1  # one question asked: the fixpoint counts it
        return None
    oracle.strong_plans += 1
    return Verdict(True, got.win, set(), got.plan, None, got.beliefs)
