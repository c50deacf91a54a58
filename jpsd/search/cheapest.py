"""The cheapest sufficient partition on the oracle engine: implicit hitting sets.

:class:`CheapestPartition` is :func:`jpsd.search.optimizer.optimize`'s oracle
engine (SPEC section 10): a candidate is the cheapest partition that holds no
fatal core found so far; the lazy check accepts it (then it is optimal) or
hands over a core to block.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from ..backends import Status
from ..encode.bound import CostBound
from ..encode.partitions import Pair, forest_of, partition_cost
from ..errors import TimeLimit
from ..sensing.beliefs import Dynamics
from ..sensing.covers import finest_cover
from ..sensing.oracle import Verdict
from ..world.model import World
from .coarsest import PartitionSearch


class CheapestPartition(PartitionSearch):
    """``optimize`` on the oracle engine: an implicit-hitting-set loop (SPEC section 10).

    The map solver proposes the cheapest partition that holds no fatal core
    found so far; the oracle either accepts it — then it is optimal, since
    every cheaper partition holds a core — or refutes it, and its minimal core
    is blocked. Unit costs climb a totalizer bound on one incremental SAT
    solver (each UNSAT proves the bound); weights take CP-SAT's objective
    and its proved bound. The finest sensor, grown, is the first upper bound,
    so a time limit still leaves a sufficient sensor and a lower bound.

    ``minimize``: ``"readings"`` (the number of blocks) or
    ``"distinctions"`` (pairs told apart, priced by ``weights``).
    """

    def __init__(
        self,
        world: World,
        *,
        minimize: str = "readings",
        weights: dict[frozenset, int] | None = None,
        method: str = "sat",
        dynamics: Dynamics | None = None,
        semantics: str = "strong",
    ) -> None:
        if method not in ("sat", "cpsat"):
            raise ValueError(f"the oracle engine optimizes with sat or cpsat, not {method}")
        backend = "cpsat" if method == "cpsat" else "sat"
        super().__init__(
            world,
            backend=backend,
            dynamics=dynamics,
            semantics=semantics,
            leaders=minimize == "readings",
        )
        self.minimize, self.method = minimize, method
        if minimize == "readings":
            self.costs = self.merges.readings_cost()
        else:
            self.costs = self.merges.distinctions_cost(world.observations, weights)
        self.weights = weights or {}
        self.lower = 0
        self.best: tuple[int, ...] | None = None
        self.best_cost: int | None = None
        self.trace: list[tuple[int, float]] = []
        self.proved = False
        self.sound_lower: int | None = None  # the bound when the first seed was undecided
        self.bound: CostBound | None = None
        self.t0 = time.perf_counter()
        self.stats["engine"] = "oracle (implicit hitting sets)"

    def cost(self, point: Sequence[int]) -> int:
        """The cost of a partition, from the partition itself (not from a model)."""
        return partition_cost(point, self.minimize, self.world.observations, self.weights)

    def start(self) -> bool:
        """Grow the finest sensor: the first upper bound. False if even the finest fails."""
        finest = finest_cover(self.n)
        v = self.oracle.decide(finest)
        if not v.sufficient:
            return False
        self._improve(finest)
        try:
            self._improve(self.grow(finest, v)[0])
        except TimeLimit:  # the finest sensor is still an upper bound; the loop stops itself
            pass
        return True

    def _grown(self, point) -> None:
        self._improve(tuple(sorted(point)))

    def _improve(self, point: tuple[int, ...]) -> None:
        c = self.cost(point)
        if self.best_cost is None or c < self.best_cost:
            self.best, self.best_cost = point, c
            self.trace.append((c, round(time.perf_counter() - self.t0, 4)))

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        if self.method == "cpsat":
            st, true, value, bound = self.map.minimize(self.costs, time_limit=left)
            self.lower = max(self.lower, bound)
            if st is Status.SAT and value is not None and value == bound:
                return st, self._partition(true)
            if st is Status.UNSAT:  # the best found is below every core
                return (Status.SAT, self.best) if self.best else (st, ())
            return Status.UNKNOWN, ()
        if self.bound is None:
            self.bound = CostBound(self.costs, self.formula.pool, self.map.add_clause)
        while True:
            if self.best_cost is not None and self.lower >= self.best_cost:
                return Status.SAT, self.best  # every cheaper partition holds a core
            st, _ = self.map.solve(self.bound.at_most(self.lower), left)
            if st is Status.UNSAT:
                if self.lower >= self.bound.total:
                    return st, ()
                self.lower += 1  # proved: every partition of cost <= lower holds a core
                continue
            if st is not Status.SAT:
                return st, ()
            return st, self._partition(self.map.model())

    def _partition(self, true: set[int]) -> tuple[int, ...]:
        return self.merges.partition(true)

    #: checks that build more beliefs than this on average are "dear": cores go unshrunk
    DEAR_BELIEFS = 250

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[Pair, ...]:
        """A minimal core where checks are cheap; the trap's own core where they are dear.

        A deletion shrink costs about one check per merge of the core; leaving the
        core as the trap names it (only the merged readings its losing beliefs use)
        costs more hitting-set rounds instead, each one map-solver call (about a
        millisecond) and one check (some 40 microseconds a belief). So the choice is
        by what the run's checks have cost so far, in beliefs (counted, not timed, so
        a run is the same run every time): past :data:`DEAR_BELIEFS` beliefs a check, the
        rounds are cheaper. Measured (``optimize``, docs/history.md): 32x32 maps
        with harmful walls, about 2 000 beliefs a check: unshrunk, random 31.8 s ->
        17.9 s, maze 14.5 s -> 9.6 s; a 24-colour global-localisation world, about 50
        beliefs a check: shrunk, 0.7 s against 27.6 s (11 498 weak cores unshrunk).
        Almost-sure always shrinks: its "trap" is every merged reading the graph uses;
        except the blind sensor's, whose trap is its one reading.
        """
        o = self.oracle
        dear = o.calls and o.beliefs > self.DEAR_BELIEFS * o.calls
        # one reading (a blind robot): its core is every merge, whatever the semantics (a
        # shrink would ask finer sensors, each a win, and with probability one a dear one)
        dear = dear or len(point) == 1
        if (
            not dear
            or verdict.trap is None
            or self.oracle.semantics == "almost-sure"
            and (len(point) > 1)
        ):
            return super().shrink(point, verdict)
        core = tuple(forest_of(verdict.trap))
        if core:
            self.keep_core(core)
        return core

    def block_point(self, point: tuple[int, ...]) -> bool:
        # an undecided seed is skipped unproved: from here on the bound proves nothing
        if self.sound_lower is None:
            self.sound_lower = self.lower
        return super().block_point(point)

    def proved_lower(self) -> int:
        return self.lower if self.sound_lower is None else self.sound_lower

    def accept(self, point: tuple[int, ...]) -> None:
        """The hitting-set loop's answer: the cheapest partition left, and it suffices."""
        self._improve(point)
        self.lower = max(self.lower, self.cost(point))
        self.proved = self.sound_lower is None
