"""The cheapest sufficient sensor, with a proof that nothing cheaper suffices.

``readings``
    the fewest readings (preimages). Without stipulations the answer is
    always a partition: drop an observation shared by two readings from one
    of them and the sensor only gets finer, which never hurts (SPEC section
    9), so overlap never lowers the count and ``--overlap`` changes nothing.
``distinctions``
    the coarsest sufficient partition: the fewest pairs of observations told
    apart, or the cheapest by ``weights`` (pair -> cost, default 1).

Encoding, for worlds without stipulations: the local encoding (SPEC section
9) plus ``("same", a, b)`` for every pair of observations, an equivalence
relation (transitivity clauses). A local set S may lie in one reading only if
the down-closed family holds it: ``x(S) ∨ ¬same(a, b)`` over the pairs of S.
A reading is counted at its first observation (``("leader", y)``: no earlier
observation is the same). With stipulations a finer sensor may reveal too
much, so the general encoding is used with the number of chosen sets bounded.

Methods (all exact; measured in docs/history.md):

``sat``
    incremental SAT with a totalizer over the cost literals, descending:
    each sensor found is re-asked for one reading less until UNSAT, which
    is the proof. Unit costs only.
``rc2``
    pysat's RC2 MaxSAT (core-guided); weights allowed; no time limit.
``cpsat``
    OR-Tools CP-SAT with the cost as its objective; weights allowed; its
    bound is the proof.

Examples
--------
>>> from jpsd.world.examples import door
>>> r = optimize(door())
>>> r.cost, r.optimal, r.sets
(2, True, [['a'], ['b']])
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..encode.encoding import PartitionModel
from ..encode.partitions import partition_cost
from ..errors import InputError, TimeLimit
from ..runtime.run import Deadline, Stop
from ..sensing.beliefs import BeliefGraph
from ..sensing.checker import Plan, check
from ..sensing.covers import sensor_map, to_labels
from ..world.model import World, require_plain

METHODS = ("sat", "rc2", "cpsat")
MINIMIZE = ("readings", "distinctions")


@dataclass(kw_only=True)
class OptimizeResult:
    """The cheapest sufficient sensor found, and what is proved about it."""

    world: World
    minimize: str
    cost: int | None = None
    optimal: bool = False
    lower_bound: int = 0
    cover: tuple[int, ...] | None = None
    plan: Plan | None = None
    method: str
    seconds: float
    proof: str = ""
    note: str = ""
    trace: list[tuple[int, float]] = field(default_factory=list)  # (cost, seconds found)
    stats: dict[str, Any] = field(default_factory=dict)
    semantics: str = "strong"  # SPEC section 4, or "almost-sure" (section 11)

    @property
    def sets(self) -> list[list[str]] | None:
        return None if self.cover is None else to_labels(self.cover, self.world.observations)

    def __repr__(self) -> str:  # one line: the dataclass's would print the whole world
        if self.cover is None:
            return f"OptimizeResult(none found: {self.proof})"
        proved = "proved optimal" if self.optimal else "not proved optimal"
        sets = " ".join("{" + ",".join(s) + "}" for s in self.sets or [])
        shown = sets if len(sets) <= 120 else sets[:117] + "..."
        return f"OptimizeResult({self.minimize} = {self.cost}, {proved}: {shown})"

    def to_json(self) -> dict[str, Any]:
        ys = self.world.observations
        return {
            "instance": self.world.name,
            "minimize": self.minimize,
            "semantics": self.semantics,
            "cost": self.cost,
            "optimal": self.optimal,
            "lower_bound": self.lower_bound,
            "sets": self.sets,
            "sensor_map": None if self.cover is None else sensor_map(self.cover, ys),
            "plan": None if self.plan is None else self.plan.to_json(),
            "method": self.method,
            "proof": self.proof,
            "seconds": self.seconds,
            **({"note": self.note} if self.note else {}),
            **({"stopped_by": self.stats["stopped_by"]} if "stopped_by" in self.stats else {}),
            "trace": [{"cost": c, "seconds": s} for c, s in self.trace],
            "stats": self.stats,
        }


def read_weights(doc: Any, observations: Sequence[str], source: str) -> dict[frozenset, int]:
    """``{"a|b": cost, ...}`` -> pair -> cost; InputError on anything else."""
    if not isinstance(doc, dict):
        raise InputError(source, "", 'weights must be an object {"a|b": cost, ...}')
    ys = set(observations)
    out: dict[frozenset, int] = {}
    for key, cost in doc.items():
        parts = str(key).split("|")
        if len(parts) != 2 or parts[0] == parts[1] or not set(parts) <= ys:
            raise InputError(source, str(key)[:80], "must name two different observations as 'a|b'")
        if isinstance(cost, bool) or not isinstance(cost, int) or not 0 <= cost <= 10**9:
            raise InputError(
                source, str(key)[:80], f"cost must be an integer 0..1e9, got {cost!r}"[:120]
            )
        out[frozenset(parts)] = cost
    return out


def optimize(
    world: World,
    *,
    minimize: str = "readings",
    partition: bool = False,
    overlap: int | None = None,
    weights: Mapping[frozenset, int] | None = None,
    method: str | None = None,
    time_limit: float | None = None,
    graph: BeliefGraph | None = None,
    engine: str = "auto",
    semantics: str = "strong",
) -> OptimizeResult:
    """``jpsd.optimize``: the cheapest sufficient sensor and its proof of optimality.

    Without stipulations the finest sensor is checked first (lazily): if it
    fails, nothing suffices, and that is the answer. ``engine``: ``"oracle"``
    (an implicit-hitting-set loop over partitions, SPEC section 10),
    ``"local"`` (one encoding of every sensor's beliefs) or ``"auto"``, which
    takes the oracle for partitions and the local engine for covers with
    ``overlap`` and for ``method="rc2"``.
    ``semantics="almost-sure"`` (SPEC section 11) runs on the oracle engine only,
    over partitions (refining a partition stays monotone there).
    """
    if semantics != "strong":
        require_plain(world, "--semantics almost-sure")
        if engine == "local" or graph is not None:
            raise ValueError("--semantics almost-sure runs on the oracle engine (partitions)")
        engine = "oracle"
    if minimize not in MINIMIZE:
        raise ValueError(f"minimize must be one of {MINIMIZE}, not {minimize!r}")
    weighted = bool(weights) and any(c != 1 for c in weights.values())
    t0 = time.perf_counter()
    if not world.stipulations:
        from .finest import choose_engine, finest_first

        finest = finest_first(world, time_limit=time_limit, semantics=semantics)
        if finest is not None and not finest.sufficient:
            from ..sensing.checker import nothing_suffices

            return OptimizeResult(
                world=world,
                minimize=minimize,
                optimal=True,  # proved: nothing suffices
                method="finest-sensor check",
                seconds=round(time.perf_counter() - t0, 4),
                proof=nothing_suffices(finest),
                stats={"engine": "finest-sensor check", "beliefs": finest.beliefs},
                semantics=semantics,
            )
        if graph is not None or (engine == "auto" and (method == "rc2" or overlap)):
            chosen = "local"  # covers with overlap, or MaxSAT: questions of the local engine
        else:
            chosen = choose_engine(world, engine, finest, task="optimize")
        if chosen == "oracle":
            if method == "rc2":
                raise ValueError(
                    "rc2 runs on the local engine; the oracle engine takes sat or cpsat"
                )
            return _by_oracle(
                world,
                minimize,
                weights,
                method or ("cpsat" if weighted else "sat"),
                time_limit,
                t0,
                finest,
                semantics,
            )
    elif engine == "oracle":
        require_plain(world, "the oracle engine")
    method = method or ("cpsat" if weighted else "sat")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, not {method!r}")
    if method == "sat" and weighted:
        raise ValueError("--method sat needs unit costs; weights need rc2 or cpsat")
    if method == "rc2" and time_limit is not None:
        raise ValueError("rc2 cannot be stopped by a time limit; use sat or cpsat")
    if overlap is not None and overlap < 0:
        raise ValueError(f"overlap must be 0 or more, not {overlap}")
    # t0 is the call's start: the finest sensor's check already spent part of the limit
    deadline = Deadline.within(
        None if time_limit is None else time_limit - (time.perf_counter() - t0)
    )
    note = ""
    if not world.stipulations and overlap is not None and minimize == "readings":
        note = (
            "without stipulations overlap never lowers the number of readings: "
            "the optimum is a partition"
        )
    try:
        graph = graph or BeliefGraph(world, deadline=deadline.at)
        model = PartitionModel(graph, minimize, partition, overlap, weights, deadline.at)
    except TimeLimit:
        return OptimizeResult(
            world=world,
            minimize=minimize,
            method=method,
            seconds=round(time.perf_counter() - t0, 4),
            note="time limit while building",
        )
    run = {"sat": _by_sat, "rc2": _by_rc2, "cpsat": _by_cpsat}[method]
    best, optimal, lower, proof, trace = run(model, deadline, t0)
    plan = None
    if best is not None:
        res = check(graph, best)
        if not res.sufficient:
            raise RuntimeError(f"encoding bug: optimize proposed an insufficient sensor {best}")
        plan = res.plan
        cost = partition_cost(best, minimize, world.observations, weights)
    else:
        cost = None
    how = {
        "sat": "incremental SAT over the bound (totalizer)",
        "rc2": "RC2 MaxSAT",
        "cpsat": "CP-SAT objective",
    }[method]
    where = "local encoding (SPEC section 9)" if model.local else "general encoding"
    return OptimizeResult(
        world=world,
        minimize=minimize,
        cost=cost,
        optimal=optimal,
        lower_bound=lower,
        cover=best,
        plan=plan,
        method=f"{how}, {where}",
        seconds=round(time.perf_counter() - t0, 4),
        proof=proof,
        note=note,
        trace=trace,
        stats={"engine": "local" if model.local else "general", "beliefs": len(graph)},
    )


def _by_oracle(
    world, minimize, weights, method, time_limit, t0, finest, semantics="strong"
) -> OptimizeResult:
    """The implicit-hitting-set loop of :class:`~jpsd.search.cheapest.CheapestPartition`."""
    from ..sensing.certify import certified_check
    from .cheapest import CheapestPartition
    from .marco import LatticeLoop

    setting = CheapestPartition(
        world, minimize=minimize, weights=weights, method=method, semantics=semantics
    )
    if time_limit is not None:  # what the finest sensor's check left
        time_limit = max(0.01, time_limit - (time.perf_counter() - t0))
    run = LatticeLoop(setting, algorithm="hitting sets", time_limit=time_limit)
    try:
        setting.start()
        for _ in run:
            pass
    except TimeLimit as err:  # while growing the first upper bound (or it was undecided)
        run.stop = Stop(err.reason)
        setting.close()
    if run.stop_reason == "interrupted":
        raise KeyboardInterrupt
    best, cost = setting.best, setting.best_cost
    plan = None
    unchecked = False
    if best is not None:
        # the solver-free re-check and its plan: within the limit, plus a second's grace
        until = run.deadline.with_grace(1.0).at
        try:
            known = setting.oracle.verdicts.get(tuple(sorted(best)))
            res = certified_check(world, best, until, setting.oracle.dyn, expect=True,
                                  semantics=semantics, known=known)[0]  # fmt: skip
        except TimeLimit:
            unchecked = True  # the oracle's verdict stands; said in the proof
        else:
            plan = res.plan
        cost = partition_cost(best, minimize, world.observations, weights)
    optimal = setting.proved
    cores = len(setting.cores)
    if optimal and not cores and best is not None and len(best) == 1:
        proof = "no sensor needed: one reading for everything (a blind robot) suffices"
    elif optimal:
        from ..sensing.words import plural

        proof = (
            f"the map solver proved that every partition cheaper than {cost} holds one of "
            f"{plural(cores, 'fatal core')} the oracle found, and this one suffices"
        )
    else:
        from ..runtime.interrupts import memory_hit

        why = "time limit"
        if run.stop_reason == "belief bound":
            n_und = sum(setting.stats.get("undecided", {}).values()) or 1
            from ..sensing.words import plural

            why = f"belief bound ({plural(n_und, 'check')} passed --max-beliefs undecided)"
        elif run.stop_reason == "memory":
            why = (
                "memory bound (--max-memory)"
                if memory_hit()
                else ("belief bound (one sensor's own graph passed --max-beliefs)")
            )
        found = "not proved optimal" if best is not None else "no sufficient partition found yet"
        proof = f"{why}: {found}" + (
            f"; every partition cheaper than {setting.proved_lower()} fails"
            if setting.proved_lower() > 1
            else ""
        )
    if unchecked:
        proof += "; the plan was not rebuilt in time (the oracle's own check stands)"
    stats = dict(
        setting.stats,
        **({"stopped_by": run.stop_reason} if run.stop_reason and not optimal else {}),
        oracle_calls=setting.oracle.calls,
        cores=cores,
        all_sensors_estimate=None if finest is None else finest.estimate,
    )
    how = "SAT over the bound (totalizer)" if method == "sat" else "CP-SAT objective"
    return OptimizeResult(
        world=world,
        minimize=minimize,
        cost=cost,
        optimal=optimal,
        lower_bound=cost if optimal else setting.proved_lower(),
        cover=best,
        plan=plan,
        method=f"implicit hitting sets, {how}, oracle engine (SPEC section 10)",
        seconds=round(time.perf_counter() - t0, 4),
        proof=proof,
        trace=setting.trace,
        stats=stats,
        semantics=semantics,
    )


def _by_sat(model: PartitionModel, deadline, t0):
    from ..backends import Status, make_backend
    from ..encode.bound import CostBound

    enc = model.enc
    be = make_backend("sat", enc)
    bound = CostBound(model.cost, enc.pool, be.add_clause)
    best = None
    trace: list[tuple[int, float]] = []
    limit: int | None = None
    try:
        while True:
            assume = [] if limit is None else bound.at_most(limit)
            st, true = be.solve(assume, deadline.left())
            if st is Status.UNSAT:
                if best is None:
                    return None, True, 0, "no sensor suffices (UNSAT)", trace
                c = trace[-1][0]
                return best, True, c, f"UNSAT with at most {c - 1}: nothing cheaper suffices", trace
            if st is Status.UNKNOWN:
                lb = 0
                return best, False, lb, "time limit: not proved optimal", trace
            full = _true(be)
            c = model.value(full)
            best = model.sensor(full)
            trace.append((c, round(time.perf_counter() - t0, 4)))
            limit = c - 1
            if limit < 0:
                return best, True, c, "cost 0 is the least possible", trace
    finally:
        be.close()


def _true(be) -> set[int]:
    """Every true variable of the last model (the backend reports cover variables only)."""
    return be.model()


def _by_rc2(model: PartitionModel, deadline, t0):
    from pysat.examples.rc2 import RC2
    from pysat.formula import WCNF

    from ..backends.pysat_backend import cnf_of

    cnf = cnf_of(model.enc)
    w = WCNF()
    for c in cnf.clauses:
        w.append(c)
    for lit, cost in model.cost:
        w.append([-lit], weight=cost)
    with RC2(w, solver="g3") as rc2:
        m = rc2.compute()
        if m is None:
            return None, True, 0, "no sensor suffices (UNSAT)", []
        true = {v for v in m if v > 0}
        c = model.value(true)
        return (
            model.sensor(true),
            True,
            c,
            "RC2 proved the optimum (core-guided lower bound)",
            [(c, round(time.perf_counter() - t0, 4))],
        )


def _by_cpsat(model: PartitionModel, deadline, t0):
    from ..backends import Status, make_backend

    be = make_backend("cpsat", model.enc)
    trace: list[tuple[int, float]] = []

    def improved(cost: int) -> None:
        trace.append((cost, round(time.perf_counter() - t0, 4)))

    left = deadline.left()
    try:
        st, true, _, lb = be.minimize(
            model.cost, time_limit=None if left is None else max(left, 0.01), on_solution=improved
        )
    finally:
        be.close()
    if st is Status.UNSAT:
        return None, True, 0, "no sensor suffices (CP-SAT: infeasible)", trace
    if st is not Status.SAT:
        return None, False, lb, f"time limit: no sensor found; the best lower bound is {lb}", trace
    c = model.value(true)
    optimal = c == lb
    proof = (
        "CP-SAT proved its objective bound equals the cost"
        if optimal
        else f"time limit: not proved optimal; the best lower bound is {lb}"
    )
    return model.sensor(true), optimal, c if optimal else lb, proof, trace


def pareto(
    world: World,
    *,
    time_limit: float | None = None,
    method: str | None = None,
    max_overlap: int | None = None,
) -> dict[str, Any]:
    """Readings against the largest overlap allowed: 0, 1, 2, ... until it stops improving."""
    t0 = time.perf_counter()
    front = []
    last = None
    k = 0
    top = len(world.observations) if max_overlap is None else max_overlap
    while k <= top:
        left = None if time_limit is None else time_limit - (time.perf_counter() - t0)
        r = optimize(world, overlap=k, method=method, time_limit=left, partition=False)
        front.append({"overlap": k, "cost": r.cost, "optimal": r.optimal, "sets": r.sets})
        if not r.optimal or (last is not None and r.cost == last) or not world.stipulations:
            break  # without stipulations overlap never helps (see the module docstring)
        last = r.cost
        k += 1
    return {
        "instance": world.name,
        "minimize": "readings",
        "front": front,
        "seconds": round(time.perf_counter() - t0, 4),
        **(
            {"note": "without stipulations overlap never lowers the number of readings"}
            if not world.stipulations
            else {}
        ),
    }
