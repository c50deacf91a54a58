"""One cover decided and its answer re-checked without the search: the one way to do it.

:func:`certified_check` asks the plan search (:mod:`jpsd.sensing.oracle`), then
rebuilds only the certificate's beliefs (the plan's, or the trap's) and runs the
solver-free checker (:mod:`jpsd.sensing.checker`) on them: every answer an engine
gives is re-decided here by independent code.

With probability one (SPEC section 11) the strong plan search goes first: its plan,
re-checked the same way, reaches the goal with probability one (and with one reading
its "fails" is final too). Where it finds none, the almost-sure plan search
(:mod:`jpsd.sensing.surely`) explores from the root, its plan re-checked by the pair
fixpoint on the plan's own beliefs and its loss on the explored beliefs with the
unexplored ones taken as won. Past its work budget the fixpoint decides on policies'
graphs, then on the sensor's whole belief-support graph
(:func:`~jpsd.sensing.policies.policy_then_whole`).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import Undecided
from ..world.model import World
from .beliefs import Dynamics
from .oracle import Oracle

#: why a sensor of one reading is decided by the worst case under probability one too
ONE_READING = (
    "With one reading the robot's belief follows one path whatever the world does, so "
    "chance cannot help it: probability one asks what the worst case asks (SPEC section 11)."
)


def certified_check(
    world: World,
    cover: Sequence[int],
    deadline: float | None = None,
    dynamics: Dynamics | None = None,
    expect: bool | None = None,
    semantics: str = "strong",
    known=None,
):
    """Decide one cover and re-check the answer without the search: the one way to do it.

    Returns ``(result, graph, verdict)``: a :class:`~jpsd.sensing.checker.CheckResult`
    computed by the solver-free checker on the certificate's own beliefs only —
    the plan's (actions restricted to the plan, every reading kept: winning
    there wins) or the trap's (readings restricted to the trap, every action
    kept: losing there loses). So a huge belief space costs only what the
    plan or the trap visits. With stipulations (no monotonicity, no oracle)
    the checker runs on the sensor's whole lazy graph and ``verdict`` is None.

    ``expect``: what the caller's engine claimed; a different answer raises
    ``RuntimeError`` naming the engine bug (never expected).

    ``known``: probability one's :class:`~jpsd.sensing.verdicts.Verdict` for this cover
    from the caller's oracle (``Oracle.verdicts``). A win that carries its plan
    (``policy``) is re-checked on that plan's graph, rebuilt here, by the pair fixpoint:
    the search is not run again.
    """
    from .beliefs import BeliefGraph
    from .checker import check
    from .covers import normalize

    cover = normalize(cover)
    verdict = None
    if semantics == "almost-sure":  # SPEC section 11
        from .beliefs import GraphTooLarge
        from .policies import policy_then_whole
        from .surely import search

        dyn = dynamics or Dynamics(world)
        # (not where a start is doomed in the worst case: no strong plan exists, and
        # with more than one reading its failure says nothing here)
        strong_hopeless = len(cover) > 1 and dyn.initial & dyn.doomed
        if not world.stipulations and not dyn.initial & dyn.doomed_surely and not strong_hopeless:
            # a strong plan, re-checked, is a plan with probability one: one plan from the
            # root instead of the sensor's whole belief-support graph
            try:
                res, graph, verdict = certified_check(world, cover, deadline, dyn)
            except Undecided:
                res = None
            if res is not None and not res.sufficient and len(cover) == 1:
                # one reading: the belief follows one path whatever the world does, so
                # chance gives the robot nothing the worst case does not
                if expect is True:
                    raise RuntimeError(f"engine bug: the blind sensor {cover} fails")
                res.reason = f"{res.reason}\n{ONE_READING}" if res.reason else ONE_READING
                return res, graph, verdict
            if res is not None and res.sufficient:
                if expect is False:
                    raise RuntimeError(f"engine bug: a strong plan exists for {cover}")
                return res, graph, verdict
        if known is not None and known.sufficient and known.policy is not None:
            from .almostsure import check_almost_sure

            pick = None if known.policy == "whole" else known.policy
            graph = BeliefGraph(world, None, deadline, cover=cover, dynamics=dyn, surely=True,
                                pick=pick, rep=known.rep)  # fmt: skip
            res = check_almost_sure(graph, cover, converge=pick is not None)
            if not res.sufficient:  # independent of the search: never
                raise AssertionError("the almost-sure plan search's plan did not re-check")
            if expect is False:
                raise RuntimeError(f"engine bug: almost-sure verdict differs for {cover}")
            return res, graph, None
        try:
            got = search(world, cover, dyn, deadline)
            res, graph = got if got is not None else policy_then_whole(world, cover, dyn, deadline)
        except GraphTooLarge as err:
            raise Undecided(f"one sensor's check: {err}") from None
        if expect is not None and res.sufficient != expect:
            raise RuntimeError(f"engine bug: almost-sure verdict differs for {cover}")
        return res, graph, None
    if world.stipulations:
        graph = _whole_graph(world, cover, dynamics, deadline)
    else:
        oracle = Oracle(world, dynamics)
        oracle.deadline = deadline
        verdict = oracle.decide(cover)
        keep, inside = verdict.plan_beliefs(deadline) if verdict.sufficient else (None, None)
        trap = None if verdict.sufficient else set(verdict.trap_beliefs)
        holds = None if verdict.sufficient else dict(verdict.held)
        graph = BeliefGraph(
            world,
            # the certificate's beliefs and no more (the search built them all already),
            # so --max-beliefs, which bounded the search, has nothing left to bound
            max_beliefs=len(keep or trap or ()) + len(holds or ()) + 1,
            cover=cover,
            dynamics=oracle.dyn,
            deadline=deadline,
            plan=keep,
            trap=trap,
            holds=holds,
            inside=inside,
        )
    res = check(graph, cover)
    held = [] if verdict is None or verdict.sufficient else list(verdict.held.values())
    if any(graph.index[h] in res.winning for h in held):  # each holding leaf needs its loss
        raise AssertionError("a trap belief held by a subsumed one wins on re-check")
    if verdict is not None and res.sufficient != verdict.sufficient:  # independent: never
        raise AssertionError(
            f"the plan search said {'suffices' if verdict.sufficient else 'fails'}, "
            "and its certificate did not re-check"
        )
    if expect is not None and res.sufficient != expect:
        raise RuntimeError(
            f"engine bug: a cover said to {'suffice' if expect else 'fail'} does not: {cover}"
        )
    return res, graph, verdict


def _whole_graph(world: World, cover: Sequence[int], dynamics, deadline):
    """The sensor's whole lazy graph; past --max-beliefs the check is undecided, never
    "fails" nor refused."""
    from .beliefs import BeliefGraph, GraphTooLarge

    try:
        return BeliefGraph(world, cover=cover, dynamics=dynamics, deadline=deadline)
    except GraphTooLarge as err:
        raise Undecided(f"one sensor's check: {err}") from None
