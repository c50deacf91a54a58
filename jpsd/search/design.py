"""Which parts to buy: every minimal set of catalogue parts that suffices, and the cheapest.

A catalogue names real components; each is a cover of Y (reading -> the
observations that can show it; a noisy part shows one observation under
several readings). A set of parts is their *product sensor*: a reading is a
tuple of the parts' readings, its preimage the intersection of theirs, and
only non-empty intersections count. No parts at all is the one-reading
sensor. Adding a part refines the sensor, so on a world without stipulations
sufficiency is monotone in the set of parts (SPEC section 10).

Search: the loop of :mod:`jpsd.explore` over the lattice of *omitted* parts,
so its maximal sufficient points are exactly the minimal sufficient sets of
parts. A sufficient seed omits more parts while the rest suffices (the
beliefs already lost stay lost: fewer parts is coarser); an insufficient one
is shrunk to a minimal set of omissions that already fails ("buy at least one
of these"), which the map solver blocks. The cheapest set is an
implicit-hitting-set loop over the same cores: CP-SAT proposes the cheapest
set of parts that meets every core, the oracle accepts it (optimal) or adds a
core. Each oracle call is the lazy check of one product sensor.

Examples
--------
>>> from jpsd.world.examples import door
>>> eye = {"cost": 5, "readings": {"a": ["a"], "b": ["b"]}}
>>> parts = read_catalogue({"components": {"eye": eye}}, door(), "door-parts")
>>> d = design(door(), parts)
>>> [m.components for m in d.minimal], d.cheapest.cost, d.cheapest.optimal
([('eye',)], 5, True)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

from ..backends import Status
from ..errors import InputError, quote
from ..runtime.run import Deadline, Stop
from ..sensing.beliefs import Dynamics
from ..sensing.certify import certified_check
from ..sensing.oracle import Oracle, Verdict
from ..world.model import World, refuse_unknown, require_plain
from .lattice import grow_greedy, shrink_by_deletion
from .mapsolver import MapSolver
from .marco import LatticeLoop


@dataclass(frozen=True)
class Part:
    """One catalogue component: its name, its cost and its cover of Y (Y-bitmasks)."""

    name: str
    cost: int
    sets: tuple[int, ...]


def read_catalogue(doc: Any, world: World, source: str) -> list[Part]:
    """The parts of a catalogue document (see docs/format.md); InputError naming the field.

    ``readings`` maps each reading to the observations that can show it;
    ``field: K`` (with the catalogue's ``separator``, default ``/``) derives
    the readings from the K-th field of each observation label.
    """
    if not isinstance(doc, dict) or not isinstance(doc.get("components"), dict):
        raise InputError(source, "components", "a catalogue is {components: {name: {...}}}")
    # a typo ("cots: 5") would silently make a part free: refused, as in world files
    refuse_unknown(doc, ("separator", "components"), source, "")
    sep = doc.get("separator", "/")
    if not isinstance(sep, str) or not sep:
        raise InputError(source, "separator", f"must be a non-empty string, got {quote(sep)}")
    ys = world.observations
    index = {y: i for i, y in enumerate(ys)}
    parts = []
    for name, spec in doc["components"].items():
        where = f"components.{name}"
        if not isinstance(spec, dict):
            raise InputError(source, where, "must be {cost: N, readings: {...}} or {cost, field}")
        refuse_unknown(spec, ("cost", "field", "readings"), source, f"{where}.")
        cost = spec.get("cost", 0)
        if isinstance(cost, bool) or not isinstance(cost, int | float) or cost < 0:
            raise InputError(source, f"{where}.cost", f"must be a number >= 0, got {quote(cost)}")
        if "field" in spec:
            k = spec["field"]
            if isinstance(k, bool) or not isinstance(k, int) or k < 0:
                raise InputError(source, f"{where}.field", f"must be a field number, got {k!r}")
            readings: dict[str, list[str]] = {}
            for y in ys:
                fields = y.split(sep)
                if k >= len(fields):
                    raise InputError(
                        source, f"{where}.field", f"observation {quote(y)} has no field {k}"
                    )
                readings.setdefault(fields[k], []).append(y)
        else:
            readings = spec.get("readings")
            if not isinstance(readings, dict) or not readings:
                raise InputError(source, f"{where}.readings", "must map readings to observations")
        sets = []
        shown = 0
        for r, obs in readings.items():
            if not isinstance(obs, list) or not obs:
                raise InputError(source, f"{where}.readings.{r}", "must list observations")
            m = 0
            for y in obs:
                if y not in index:
                    raise InputError(
                        source, f"{where}.readings.{r}", f"{quote(y)} is not an observation"
                    )
                m |= 1 << index[y]
            sets.append(m)
            shown |= m
        missing = [y for i, y in enumerate(ys) if not shown >> i & 1]
        if missing:
            raise InputError(
                source, f"{where}.readings", f"observation {quote(missing[0])} shows no reading"
            )
        parts.append(
            Part(
                str(name),
                round(cost) if float(cost).is_integer() else cost,
                tuple(sorted(set(sets))),
            )
        )
    if not parts:
        raise InputError(source, "components", "the catalogue names no component")
    return parts


#: a product sensor with more readings than this is refused (noisy parts multiply them)
MAX_PRODUCT = 100_000


def product(parts: Sequence[Part], n: int) -> tuple[int, ...]:
    """The product sensor's cover: every non-empty intersection of one set per part."""
    cur = {(1 << n) - 1}
    for p in parts:
        cur = {a & s for a in cur for s in p.sets if a & s}
        if len(cur) > MAX_PRODUCT:
            raise InputError(
                "",
                "components",
                f"these parts together have more than {MAX_PRODUCT} readings "
                "(noisy parts multiply them); use fewer or less noisy parts",
            )
    return tuple(sorted(cur))


@dataclass
class Choice:
    components: tuple[str, ...]
    cost: int | float
    optimal: bool = True


@dataclass(kw_only=True)
class Design:
    """Everything ``jpsd design`` says; see :meth:`to_json`."""

    world: World
    parts: list[Part]
    minimal: list[Choice] = field(default_factory=list)
    cheapest: Choice | None = None
    complete: bool = True
    hopeless: str = ""  # even every part together fails: why
    stats: dict[str, Any] = field(default_factory=dict)
    semantics: str = "strong"  # SPEC section 4, or "almost-sure" (section 11)
    #: every subset of the parts (sorted names) -> whether it suffices, when asked for
    #: (``design(lattice=K)`` with at most K parts): what the report draws
    lattice: dict[tuple[str, ...], bool] = field(default_factory=dict)

    @property
    def essential(self) -> list[str]:
        """Parts in every minimal set (must buy); proved only when complete."""
        if not self.minimal:
            return []
        sets = [set(c.components) for c in self.minimal]
        return [p.name for p in self.parts if all(p.name in s for s in sets)]

    @property
    def never_needed(self) -> list[str]:
        """Parts in no minimal set; proved only when complete."""
        used = {n for c in self.minimal for n in c.components}
        return [p.name for p in self.parts if p.name not in used]

    def to_json(self) -> dict[str, Any]:
        cheap = self.cheapest
        return {
            "instance": self.world.name,
            "semantics": self.semantics,
            "components": [p.name for p in self.parts],
            "minimal": [{"components": list(c.components), "cost": c.cost} for c in self.minimal],
            "cheapest": None
            if cheap is None
            else {
                "components": list(cheap.components),
                "cost": cheap.cost,
                "optimal": cheap.optimal,
            },
            "essential": self.essential if self.complete else None,
            "never_needed": self.never_needed if self.complete else None,
            "complete": self.complete,
            **({"hopeless": self.hopeless} if self.hopeless else {}),
            "stats": self.stats,
        }


class _PartsMap(MapSolver):
    """Map-solver side shared by both settings: a variable per part, ``("omit", i)``."""

    def __init__(self, world: World, parts: list[Part], oracle: Oracle, backend: str) -> None:
        super().__init__()
        self.world, self.parts, self.oracle = world, parts, oracle
        self.n = len(world.observations)
        f = self.formula
        self.omit = [f.var(("omit", p.name)) for p in parts]
        f.user_vars = list(self.omit)
        self.open_map(backend)
        # self.cores: part indices, buy at least one of them
        self.stats.update(engine="oracle (parts)", backend=self.map.name)

    def sensor(self, bought: Sequence[int]) -> tuple[int, ...]:
        return product([self.parts[i] for i in bought], self.n)

    def decide(self, bought: Sequence[int], **assume) -> Verdict:
        self.deadline.check("design")
        return self.oracle.decide(self.sensor(bought), **assume)

    def point(self, true: set[int]) -> tuple[int, ...]:
        """The parts a model omits (indices)."""
        return tuple(i for i, v in enumerate(self.omit) if v in true)

    def check(self, point: tuple[int, ...]) -> Verdict:
        return self.decide(self._bought(point))

    def _bought(self, omitted: Sequence[int]) -> list[int]:
        out = set(omitted)
        return [i for i in range(len(self.parts)) if i not in out]

    def shrink(self, point: tuple[int, ...], verdict: Verdict) -> tuple[int, ...]:
        """A minimal set of omissions that already fails: buy back while it still fails."""
        won = set(verdict.win)  # more parts is finer: won beliefs stay won

        def fails(trial: list[int]) -> list[int] | None:
            v = self.decide(self._bought(trial), assume_win=won)
            if v.sufficient:
                return None
            won.update(v.win)
            return trial

        out = tuple(shrink_by_deletion(list(point), fails))
        self.keep_core(out)
        return out

    def block_point(self, point: tuple[int, ...]) -> bool:
        raise RuntimeError("a parts check is never undecided: it has no belief bound")

    def block_up(self, core: object) -> bool:
        """Buy back one of the core's omitted parts (empty: every part together fails)."""
        return self.add([-self.omit[i] for i in core])  # type: ignore[attr-defined]

    def close(self) -> None:
        self.stats.update(oracle_calls=self.oracle.calls, cores=len(self.cores))
        super().close()


class MinimalParts(_PartsMap):
    """MARCO over omitted parts: its maximal sufficient points are the minimal part sets."""

    def grow(self, point: tuple[int, ...], verdict: Verdict) -> tuple[tuple[int, ...], Verdict]:
        """Omit parts (dearest first) while the rest suffices."""
        lost = set(verdict.lose)  # fewer parts is coarser: lost beliefs stay lost

        def join(omitted: set[int], i: int) -> set[int] | None:
            v = self.decide(self._bought(omitted | {i}), assume_lose=lost)
            if not v.sufficient:
                return None
            lost.update(v.lose)
            return omitted | {i}

        dearest = sorted(self._bought(point), key=lambda i: -self.parts[i].cost)
        return tuple(sorted(grow_greedy(set(point), dearest, join))), verdict

    def block_down(self, point: tuple[int, ...]) -> bool:
        """No later seed buys a superset of what this one buys (empty: no part at all
        suffices, the only minimal set)."""
        return self.add([self.omit[i] for i in self._bought(point)])


class CheapestParts(_PartsMap):
    """Implicit hitting sets: the cheapest set of parts meeting every core, checked."""

    def __init__(self, world, parts, oracle, backend: str = "cpsat") -> None:
        super().__init__(world, parts, oracle, backend)
        self.costs = [(-v, p.cost) for v, p in zip(self.omit, parts, strict=True) if p.cost]
        self.lower = 0
        self.proved = False

    def add_core(self, core: tuple[int, ...]) -> None:
        if core:
            self.keep_core(core)
        self.block_up(core)

    def next_seed(self, left: float | None) -> tuple[Status, tuple[int, ...]]:
        st, true, value, bound = self.map.minimize(self.costs, time_limit=left)
        self.lower = max(self.lower, bound)
        if st is Status.SAT and value is not None and value == bound:
            return st, self.point(true)
        return (st if st is Status.UNSAT else Status.UNKNOWN), ()

    def accept(self, point: tuple[int, ...]) -> None:
        """The hitting-set loop's answer: the cheapest set of parts left, and it suffices."""
        self.proved = True


def design(
    world: World,
    parts: list[Part],
    *,
    time_limit: float | None = None,
    max_cost: float | None = None,
    semantics: str = "strong",
    lattice: int = 0,
) -> Design:
    """Every minimal sufficient set of ``parts``, the cheapest (proved), and what follows.

    ``max_cost`` keeps only minimal sets that cost at most that much. ``lattice``: with at
    most this many parts, whether each subset of them suffices too (``Design.lattice``,
    on the same oracle; not bounded by ``time_limit``, as 2^K checks of K parts are few). Under
    ``semantics="almost-sure"`` (SPEC section 11) adding a part to a product of parts
    stays monotone, so the same search answers with probability one.
    """
    require_plain(world, "jpsd design")
    t0 = time.perf_counter()
    deadline = Deadline.within(time_limit)
    oracle = Oracle(world, Dynamics(world), semantics)
    oracle.deadline = deadline.at  # the first check (every part together) is bounded too
    n = len(world.observations)
    every = oracle.decide(product(parts, n))
    if not every.sufficient:
        cover = product(parts, n)
        res = certified_check(
            world, cover, deadline.at, oracle.dyn, expect=False, semantics=semantics
        )[0]
        why = res.reason
        stats = {
            "engine": "oracle (parts)",
            "oracle_calls": oracle.calls,
            "seconds": round(time.perf_counter() - t0, 4),
        }
        return Design(world=world, parts=parts, hopeless=why, stats=stats, semantics=semantics)
    setting = MinimalParts(world, parts, oracle, "sat")
    run = LatticeLoop(setting, deadline=deadline)
    minimal = []
    for found in run:
        bought = setting._bought(found.point)
        cost = sum(parts[i].cost for i in bought)
        if max_cost is None or cost <= max_cost:
            minimal.append(Choice(tuple(parts[i].name for i in bought), cost))
    minimal.sort(key=lambda c: (c.cost, len(c.components), c.components))
    stats = dict(setting.stats, minimal_search_seconds=run.stats.get("seconds"))
    if run.stop is Stop.INTERRUPTED:
        raise KeyboardInterrupt
    cheapest = None
    crun = None
    if run.stop is not Stop.MEMORY:  # the bound fires once: a second search would run unbounded
        # the cheapest, by its own loop (a check on the listing, and the answer when it is
        # cut short)
        cheap = CheapestParts(world, parts, oracle)
        for core in setting.cores:
            cheap.add_core(core)
        crun = LatticeLoop(cheap, algorithm="hitting sets", time_limit=deadline.left(at_least=0.01))
        for found in crun:
            bought = cheap._bought(found.point)
            cost = sum(parts[i].cost for i in bought)
            if max_cost is None or cost <= max_cost:
                cheapest = Choice(tuple(parts[i].name for i in bought), cost, cheap.proved)
        if crun.stop is Stop.INTERRUPTED:
            raise KeyboardInterrupt
    if cheapest is None and minimal:  # cut short: the cheapest minimal set found, unproved
        best = minimal[0]
        cheapest = Choice(best.components, best.cost, False)
    stats.update(oracle_calls=oracle.calls, seconds=round(time.perf_counter() - t0, 4))
    complete = run.complete and crun is not None and crun.complete
    stopped = run.stop_reason or (crun.stop_reason if crun is not None else "")
    if stopped:
        stats["stopped_by"] = stopped
    subsets: dict[tuple[str, ...], bool] = {}
    if 0 < len(parts) <= lattice:
        oracle.deadline = None
        for r in range(len(parts) + 1):
            for group in combinations(sorted(parts, key=lambda p: p.name), r):
                names = tuple(p.name for p in group)
                subsets[names] = oracle.decide(product(list(group), n)).sufficient
    return Design(
        world=world,
        parts=parts,
        minimal=minimal,
        cheapest=cheapest,
        complete=complete,
        stats=stats,
        semantics=semantics,
        lattice=subsets,
    )
