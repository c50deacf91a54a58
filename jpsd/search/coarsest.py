"""The coarsest sufficient partitions (SPEC section 10), on either engine.

:class:`PartitionSearch` is the oracle engine's setting of the MARCO loop
(:mod:`jpsd.search.marco`) over pair merges, each sensor checked on its own
beliefs; :class:`LocalCoarsest` is the same question on the all-sensors
encoding. :class:`CoarsestPartitions` runs either one and re-checks every
answer with the solver-free checker.

Examples
--------
>>> from jpsd.search.marco import LatticeLoop
>>> from jpsd.world.examples import door
>>> run = LatticeLoop(PartitionSearch(door()))
>>> [found.point for found in run], run.complete
([(1, 2)], True)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from itertools import combinations
from typing import Any

from ..encode.partitions import (
    Pair,
    PairMerges,
    block_ids,
    blocks_of_pairs,
    forest_of,
    subforest,
)
from ..errors import TimeLimit, Undecided
from ..runtime.run import Deadline, RunState, Stop
from ..sensing.beliefs import Dynamics, bits
from ..sensing.certify import certified_check
from ..sensing.covers import normalize
from ..sensing.oracle import Oracle, Verdict
from ..sensing.surely_oracle import lattice_cap
from ..world.model import World, require_plain
from .finest import Finest
from .lattice import grow_greedy, shrink_by_deletion
from .mapsolver import MapSolver
from .marco import LatticeLoop, Sufficient

#: under probability one, growth first asks each merge within this share of a sensor's
#: budget (the rest only if no other merge holds): on the slippery room map one merge,
#: {open} against the rest, is undecided after all of it (5 s of optimize's 10 s)
GROWTH_SHARE = 4


def merge_blocks(
    point: Sequence[int],
    holds: Callable[[list[int]], bool | None],
    *,
    free: Callable[[int, int], bool] | None = None,
    order: Callable[[int, int], int] | None = None,
    tick: Callable[[], None],
    again: Callable[[list[int]], bool] | None = None,
) -> list[int]:
    """``point`` coarsened by merging two blocks at a time while ``holds(trial)``.

    :func:`~jpsd.search.lattice.grow_greedy` over block merges. ``free(x, y)``: a
    merge known to hold without asking (taken at once); ``order(x, y)``: the
    trials' sort key, least first. After each accepted merge the moves are made
    anew. A merge that fails is never tried again, nor any merge of larger blocks
    that holds it: it fails under every coarsening (sufficiency is monotone).

    ``holds`` may answer None: undecided within a first, smaller budget. Such a merge
    waits, and is asked again of ``again`` (the whole budget) only if no other merge of
    the same blocks holds: a check that would end undecided after seconds costs a
    fraction of them wherever an easier merge exists. The result is still maximal as
    far as the whole budget decides: every merge of its own blocks was asked with it.
    """
    state: dict[str, Any] = {"blocks": list(point), "full": False}
    failed: list[tuple[int, int]] = []  # block pairs whose merge fails (as masks)
    waiting: list[tuple[int, int]] = []  # undecided within the first budget, at these blocks
    hard: list[tuple[int, int]] = []  # every merge that has waited

    def like(xy: tuple[int, int], h: tuple[int, int]) -> bool:
        (x, y), (i, j) = xy, h
        return (i & x == i and j & y == j) or (i & y == i and j & x == j)

    def known_bad(x: int, y: int) -> bool:
        return any((i & x == i and j & y == j) or (i & y == i and j & x == j) for i, j in failed)

    def moves():
        while True:
            blocks = state["blocks"]
            pairs = [(x, y) for x, y in combinations(blocks, 2) if not known_bad(x, y)]
            taken = next(((x, y) for x, y in pairs if free is not None and free(x, y)), None)
            if taken is not None:
                x, y = taken
                state["blocks"] = [b for b in blocks if b not in taken] + [x | y]
                continue
            if order is not None:
                pairs.sort(key=lambda xy: (order(*xy), *xy))
            # a merge like one that waited (its blocks hold that one's) is likely as hard:
            # asked after the others
            pairs.sort(key=lambda xy: any(like(xy, h) for h in hard))
            waiting.clear()
            for k, move in enumerate(pairs):
                # the last merge, none waiting: nothing else could hold, so all the budget
                state["full"] = k == len(pairs) - 1 and not waiting
                yield move
                if state["blocks"] is not blocks:
                    break  # accepted: new blocks, new moves
            else:
                state["full"] = True  # none held: the ones that waited, with all the budget
                for move in list(waiting):
                    yield move
                    if state["blocks"] is not blocks:
                        break
                else:
                    return

    def join(_point: object, move: tuple[int, int]) -> list[int] | None:
        x, y = move
        trial = [b for b in state["blocks"] if b != x and b != y] + [x | y]
        ok = again(trial) if state["full"] and again is not None else holds(trial)
        if ok:
            state["blocks"] = trial
            return trial
        if ok is None and again is not None and not state["full"]:
            waiting.append(move)
            hard.append(move)
        else:
            failed.append(move)
        return None

    grow_greedy(point, moves(), join, tick=tick)
    return state["blocks"]


class PartitionSearch(MapSolver):
    """The coarsest sufficient partitions: MARCO over pair merges, the lazy check as oracle.

    The map solver has ``("same", a, b)`` for every pair of observations,
    with transitivity, so a model is a partition; its default phase (false)
    proposes the finest partition the blocks allow.

    grow
        Merge whole blocks while the sensor suffices. A merge of two blocks
        that no observation belief of the current plan sees together leaves
        the plan winning: done with no oracle call. Other merges are tried
        once each (a merge that fails fails under every coarsening), fewest
        plan beliefs disturbed first, with the beliefs already lost under
        the current partition assumed lost (they lose under coarsenings).
    shrink
        The oracle's trap names the merged readings it uses; the merges that
        keep them together already fail. Deletion then makes that core
        minimal, each trial with the beliefs won so far assumed won (they win
        under refinements). The map then blocks "all of these merges".
    cores
        Every core met is kept: a trial partition that holds one fails
        without an oracle call, and the map solver blocks it.
    """

    def __init__(
        self,
        world: World,
        *,
        backend: str = "sat",
        dynamics: Dynamics | None = None,
        semantics: str = "strong",
        leaders: bool = False,
    ) -> None:
        super().__init__()
        self.world = world
        self.n = len(world.observations)
        self.oracle = Oracle(world, dynamics, semantics)
        f = self.formula
        self.merges = PairMerges(self.n, f.var, f.add_clause, leaders=leaders)
        self.same = self.merges.same
        f.user_vars = list(self.same.values())
        self.open_map(backend)
        self.minimal_cores: list[tuple[Pair, ...]] = []  # shrunk ones: each merge needed
        self.stats.update(engine="oracle (coarsest partitions)", backend=self.map.name)

    # -- map solver -------------------------------------------------------------
    def point(self, true: set[int]) -> tuple[int, ...]:
        return self.merges.partition(true)

    def block_down(self, point: tuple[int, ...]) -> bool:
        """Every later seed merges some pair that ``point`` tells apart."""
        return self.add(self.merges.apart(point))

    def block_up(self, core: object) -> bool:
        """No later seed makes every merge of ``core`` (empty: the finest fails)."""
        return self.add(self.merges.all_of(core))  # type: ignore[arg-type]

    def block_point(self, point: tuple[int, ...]) -> bool:
        """No later seed is ``point`` itself (its check was undecided: nothing follows)."""
        return self.add(self.merges.exactly(point))

    # -- oracle, grow, shrink -----------------------------------------------------
    def check(self, point: tuple[int, ...]) -> Verdict:
        self.deadline.check("growth")
        try:
            return self.oracle.decide(point)
        except Undecided:
            return self._undecided("seeds")

    def _undecided(self, where: str) -> Verdict:
        """A check past --max-beliefs: unknown, never "fails" (counted in ``stats``)."""
        self.undecided(where)
        return Verdict(None)  # type: ignore[arg-type]

    def _holds_core(self, point: Sequence[int]) -> bool:
        block = block_ids(self.n, point)
        return any(all(block[a] == block[b] for a, b in c) for c in self.cores)

    def _learn(self, verdict: Verdict) -> None:
        """Keep (and block) the core a failed trial's trap names, when it stands alone."""
        if verdict.trap is not None:
            core = tuple(forest_of(verdict.trap))
            if core:
                self.keep_core(core, block=True)

    def _grown(self, point: list[int]) -> None:
        """A growth step that still suffices (the cheapest search keeps it as its best so
        far, so a time limit mid-growth reports the coarsest reached, not the finest)."""

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Verdict]:
        """:func:`merge_blocks` with the oracle: merges no belief of the current plan sees
        together are free; the others are tried fewest plan beliefs disturbed first, with
        the beliefs lost so far assumed lost (they lose under coarsenings)."""
        state = {"verdict": verdict, "plan": verdict.plan_masks}
        lost = set(verdict.lose)

        def touch(b: int) -> int:  # the plan beliefs that see block b (-1: no plan)
            plan = state["plan"]
            return -1 if plan is None else sum(1 << k for k, m in enumerate(plan) if m & b)

        def holds(trial: list[int], first: bool = False) -> bool | None:
            if self._holds_core(trial):
                return False
            saved = self.oracle.bound
            if first:
                self.oracle.bound = max(1, lattice_cap(self.oracle) // GROWTH_SHARE)
            try:
                v = self.oracle.decide(trial, assume_lose=lost)
            except Undecided:  # not merged, not learnt: this point's maximality is unproved
                if first:
                    return None  # asked again with the whole budget if nothing else holds
                self._undecided("growth")
                return False
            finally:
                self.oracle.bound = saved
            if not v.sufficient:
                self._learn(v)
                return False
            state.update(verdict=v, plan=v.plan_masks)
            lost.update(v.lose)
            self._grown(trial)
            self.oracle.paused.clear()  # (new blocks: no merge that waited is asked again)
            return True

        # under probability one a sensor's check has a budget (the lattice's): growth asks
        # each merge within a share of it first (sure = the whole budget at once)
        sure = self.oracle.semantics == "strong"
        blocks = merge_blocks(
            point,
            holds if sure else lambda trial: holds(trial, first=True),
            free=lambda x, y: not touch(x) & touch(y),
            order=lambda x, y: (touch(x) & touch(y)).bit_count(),
            tick=lambda: self.deadline.check("growth"),
            again=None if sure else holds,
        )
        return normalize(blocks), state["verdict"]

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[Pair, ...]:
        """A minimal set of pair merges whose closure fails (empty: the finest fails).

        :func:`shrink_by_deletion` over the merges the trap's readings use: a trial
        that still fails hands over its own trap, and the core becomes the merges *of
        the trial* that join the trap's readings (:func:`subforest`), so the core only
        shrinks and every merge found needed stays needed. Each trial assumes the
        beliefs won so far won (won under a coarsening of every later trial).
        """
        if verdict.trap is None:  # check() assumes nothing, so this is a safeguard
            verdict = self.oracle.decide(point)
        won = set(verdict.win)

        def fails(rest: list[Pair]) -> list[Pair] | None:
            try:
                v = self.oracle.decide(blocks_of_pairs(self.n, rest), assume_win=won)
            except Undecided:  # kept: the core still fails, its minimality is unproved
                self._undecided("shrinking")
                return None
            if v.sufficient:
                return None
            won.update(v.win)
            return subforest(rest, v.trap) if v.trap is not None else rest

        core = shrink_by_deletion(
            forest_of(verdict.trap or ()), fails, tick=lambda: self.deadline.check("growth")
        )
        return self._keep_core(core)

    def _keep_core(self, core: Sequence[Pair]) -> tuple[Pair, ...]:
        out = tuple(core)
        if out:
            self.keep_core(out)
        if out and out not in self.minimal_cores:
            self.minimal_cores.append(out)
        return out

    def never_merge(self, limit: int = 50) -> list[list[int]]:
        """The minimal fatal cores found, smallest first, each as the blocks its merges
        make: a sensor that puts each of those blocks in one reading fails, and undoing any
        one merge of a core no longer does (on its own)."""
        if not self.minimal_cores:  # none shrunk yet: shrink the smallest learned ones
            self.deadline = Deadline.within(1.0)  # a second at most, after the search
            try:
                for core in sorted(self.cores, key=len)[:limit]:
                    point = blocks_of_pairs(self.n, core)
                    self.shrink(point, self.oracle.decide(point))
            except TimeLimit:
                pass
        out = []
        for core in sorted(self.minimal_cores, key=len)[:limit]:
            out.append([m for m in blocks_of_pairs(self.n, core) if m.bit_count() > 1])
        return out

    def close(self) -> None:
        self.stats.update(self.oracle.summary())
        self.stats["cores"] = len(self.cores)
        super().close()


class LocalCoarsest(MapSolver):
    """The coarsest partitions on the all-sensors encoding (``--engine local``), as a setting.

    Seeds come from the local partition encoding (SPEC section 9 plus pair
    merges), so each is sufficient; growth merges block pairs while the
    checker on the all-sensors graph says it still suffices (sufficiency is
    monotone, so a partition is coarsest iff no merge of two blocks suffices);
    ``block_down`` is "some pair this partition tells apart is together",
    which excludes exactly its refinements.
    """

    def __init__(
        self, world: World, *, backend: str = "sat", graph=None, deadline: Deadline | None = None
    ) -> None:
        from ..encode.encoding import PartitionModel
        from ..sensing.beliefs import BeliefGraph

        require_plain(world, "--coarsest")
        super().__init__()
        self.world = world
        self.deadline = deadline or Deadline()  # building the all-sensors graph is bounded too
        self.stats["engine"] = "local (coarsest partitions)"
        self.graph = graph or BeliefGraph(world, deadline=self.deadline.at)
        self.model = PartitionModel(self.graph, "readings", True, None, None, self.deadline.at)
        self.open_map(backend, self.model.enc)
        self.stats.update(
            beliefs=len(self.graph),
            local_sets=len(self.model.enc.local_sets),
            backend=self.map.name,
        )

    def point(self, true: set[int]) -> tuple[int, ...]:
        return self.model.sensor(self.map.model())

    def check(self, point: tuple[int, ...]) -> Sufficient:
        return Sufficient()

    def grow(self, point: tuple[int, ...], verdict: Any) -> tuple[tuple[int, ...], Any]:
        """:func:`merge_blocks` with the checker on the all-sensors graph."""
        from ..sensing.checker import suffices

        blocks = merge_blocks(
            point,
            lambda trial: suffices(self.graph, trial),
            tick=lambda: self.deadline.check("growth"),
        )
        return normalize(blocks), verdict

    def shrink(self, point: tuple[int, ...], verdict: Any) -> object:
        raise RuntimeError("encoding bug: the local partition encoding proposed a failing seed")

    def block_down(self, point: tuple[int, ...]) -> bool:
        return self.add(self.model.merges.apart(point))

    def block_up(self, core: object) -> bool:
        return True

    def block_point(self, point: tuple[int, ...]) -> bool:
        raise RuntimeError("the checker decides every seed of the local engine")


class CoarsestPartitions(RunState):
    """``enumerate --partition --coarsest``, as an Enumeration-like run, on either engine.

    ``engine="oracle"``: :class:`PartitionSearch`, each sensor on its own
    beliefs; ``"local"``: :class:`LocalCoarsest`, over the all-sensors graph.
    Yields :class:`~jpsd.sensing.results.CoverResult` objects, each re-decided by the
    solver-free :func:`jpsd.sensing.checker.check` (on the partition's own lazily
    built graph, or on the all-sensors graph), which also gives the plan. A
    time limit that ends while the all-sensors graph is built yields nothing,
    with ``stop_reason`` "time limit".
    """

    def __init__(
        self,
        world: World,
        *,
        engine: str = "oracle",
        backend: str = "sat",
        limit: int | None = None,
        time_limit: float | None = None,
        progress=None,
        finest: Finest | None = None,
        graph=None,
        semantics: str = "strong",
    ) -> None:
        self.world = world
        self.engine = engine
        self.semantics = semantics
        self.dyn = Dynamics(world)
        t0 = time.perf_counter()
        deadline = Deadline.within(time_limit)
        self.graph = None  # the oracle engine has no one graph: each sensor has its own
        self.run: LatticeLoop | None = None
        self.stats: dict[str, Any] = {}
        self.covers: list[tuple[int, ...]] = []
        self._stop = Stop.RUNNING
        try:
            if engine == "oracle":
                setting: Any = PartitionSearch(
                    world, backend=backend, dynamics=self.dyn, semantics=semantics
                )
            else:
                setting = LocalCoarsest(world, backend=backend, graph=graph, deadline=deadline)
                self.graph = setting.graph
        except TimeLimit as err:  # the all-sensors graph did not fit the time limit
            self._stop = Stop.TIME
            self.stats = {
                "engine": "local (coarsest partitions)",
                "stopped_in": err.phase,
                "solver_calls": 0,
                "seconds": round(time.perf_counter() - t0, 4),
            }
            return
        self.run = LatticeLoop(setting, limit=limit, deadline=deadline, progress=progress)
        self.stats = self.run.stats
        if finest is not None:
            self.stats["finest_beliefs"] = finest.beliefs
            self.stats["all_sensors_estimate"] = finest.estimate

    @property  # type: ignore[override]
    def stop(self) -> Stop:
        return self.run.stop if self.run is not None else self._stop

    @stop.setter
    def stop(self, value: Stop) -> None:
        if self.run is not None:
            self.run.stop = value
        self._stop = value

    def __iter__(self):
        from ..sensing.checker import check
        from ..sensing.results import CoverResult

        if self.run is None:
            return
        it = iter(self.run)
        try:
            for found in it:
                cover = found.point
                if self.graph is not None:
                    g, res = self.graph, check(self.graph, cover)
                    if not res.sufficient:
                        raise RuntimeError(f"{self.engine} engine bug: insufficient {cover}")
                else:
                    try:  # the re-check gets the run's time and a second's grace
                        res, g, _ = certified_check(
                            self.world,
                            cover,
                            self.run.deadline.with_grace(1.0).at,
                            self.dyn,
                            expect=True,
                            semantics=self.semantics,
                            known=self.run.setting.oracle.verdicts.get(tuple(sorted(cover))),
                        )
                    except TimeLimit as err:  # found but not re-checked in time: not reported
                        it.close()
                        self.stop = Stop(err.reason)
                        return
                self.covers.append(cover)
                yield CoverResult(g, cover=cover, plan=res.plan, seconds=found.seconds)
        finally:
            setting = self.run.setting
            if type(setting) is PartitionSearch:  # what no sensor may merge, in words
                ys = self.world.observations
                self.stats["never_merge"] = [
                    [[ys[i] for i in bits(m)] for m in core] for core in setting.never_merge()
                ]
