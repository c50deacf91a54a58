"""The finest sensor first, and the one place that chooses an engine.

The finest sensor is checked by the lazy plan search before anything else
(milliseconds at any |Y|): if it fails, no sensor suffices and every task
says so at once; if it succeeds, the size of its certificate estimates what
the all-sensors belief graph would cost, which is what
:func:`choose_engine` weighs.

Examples
--------
>>> from jpsd.world.examples import door
>>> f = finest_first(door())
>>> f.sufficient, f.beliefs
(True, 4)
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import TimeLimit
from ..runtime.run import Deadline
from ..sensing.beliefs import Dynamics
from ..sensing.certify import certified_check
from ..sensing.covers import finest_cover
from ..world.model import World, require_plain

# -- finest sensor first, and the choice of engine -------------------------------

#: the all-sensors engines are chosen (``--engine auto``) up to this estimate of their graph
ALL_SENSORS_BELIEFS = 20_000


@dataclass
class Finest:
    """The finest sensor, checked lazily: whether anything can suffice, and the size to expect.

    ``estimate`` sums 2^|Y(B)| over the observation beliefs the finest sensor
    reaches: each of them alone has that many readings in the all-sensors
    belief graph (SPEC section 10), so it is what that graph would cost.
    ``widest`` is the largest |Y(B)| among them.
    """

    sufficient: bool
    reason: str
    beliefs: int
    estimate: int
    widest: int


def finest_first(
    world: World,
    dynamics: Dynamics | None = None,
    time_limit: float | None = None,
    semantics: str = "strong",
) -> Finest | None:
    """Check the finest sensor by the plan search (milliseconds at any |Y|).

    It gets a quarter of ``time_limit`` (at least a second): if even it is that
    slow, the main search makes better use of the rest.

    ``beliefs`` counts the certificate's own beliefs (the plan's or the trap's).
    ``None`` when the search passes the deadline or the belief bound: the answer
    is unknown, and the caller goes on without it.

    >>> from jpsd.world.examples import door
    >>> f = finest_first(door())
    >>> f.sufficient, f.beliefs
    (True, 4)
    """
    from ..sensing.beliefs import OPEN, GraphTooLarge

    finest = finest_cover(len(world.observations))
    try:  # the estimate is over the certificate's beliefs: a lower bound, as before
        deadline = Deadline.within(time_limit).share(0.25, at_least=1.0)
        res, g, _ = certified_check(world, finest, deadline.at, dynamics, semantics=semantics)
    except (TimeLimit, GraphTooLarge):
        return None
    cut = g.dyn.initial & g.dyn.hopeless
    if cut:  # one line for a map in pieces, not a walk through beliefs
        names = g.names_of_mask(cut)
        res.reason = (
            f"{len(names)} of {g.dyn.initial.bit_count()} start vertices are not connected "
            f"to the goal (e.g. {names[0]!r}): from there no path of the world reaches it"
        )
    elif semantics == "strong" and g.dyn.initial & g.dyn.doomed:
        doomed = g.dyn.initial & g.dyn.doomed
        names = g.names_of_mask(doomed)
        res.reason = (
            f"{len(names)} of {g.dyn.initial.bit_count()} start vertices lose whatever the "
            f"sensor (e.g. {names[0]!r}): even a robot that always knows where it is cannot "
            "force a goal vertex from there, the worst case picking the outcomes (with "
            "--semantics almost-sure they are chance, and it may reach the goal with probability 1)"
        )
        # the worst case's walk from the one named, as a check's trail would show it
        walk = g.dyn.doomed_walk(g.dyn.vindex[names[0]])
        res.reason = "\n".join([res.reason, *walk])
    widths = [b.ymask.bit_count() for b in g.beliefs if b.is_obs and b.status == OPEN]
    estimate = len(g) + sum((1 << w) - 1 for w in widths)
    return Finest(res.sufficient, res.reason, len(g), estimate, max(widths, default=0))


def all_sensors_fits(world: World, finest: Finest | None, cap: int = ALL_SENSORS_BELIEFS) -> bool:
    """Would the all-sensors belief graph stay within ``cap`` beliefs? Tried, not guessed.

    The finest sensor's estimate rules out the hopeless cases at once; otherwise
    the graph is built up to ``cap`` beliefs (a fraction of a second) and dropped.
    """
    from ..sensing.beliefs import BeliefGraph, GraphTooLarge

    if finest is not None and finest.estimate > cap:
        return False
    try:
        BeliefGraph(world, max_beliefs=cap)
    except GraphTooLarge:
        return False
    return True


def choose_engine(world: World, engine: str, finest: Finest | None, *, task: str) -> str:
    """``oracle`` or ``local`` (the all-sensors engine) for a ``task``: the one place.

    ``engine`` is the user's ``--engine``. Under ``auto``, by what is measured
    to work (docs/history.md): the questions about partitions (the coarsest
    partitions, ``optimize``) always take the oracle engine, which was faster
    on every world tried, small ones included (the reference corpus: 0.41 s
    against 0.59 s in all; a |Y| = 32 grid: 0.48 s against 3.1 s; a 16x16 map
    with harmful walls: 2.5 s against 28 s). ``distinctions`` answers over
    every cover on the local engine, so it takes the oracle engine (partitions)
    only when the all-sensors graph would pass :data:`ALL_SENSORS_BELIEFS`;
    ``upper`` (plain upper covers: ``enumerate``, ``count``, ``report``, ``batch``; the
    caller asks only without constraints) likewise, on lazy local sets there
    (:mod:`jpsd.search.lazycovers`). A world with stipulations has no monotonicity, so it
    stays local.
    """
    from ..errors import InputError

    if engine not in ("auto", "oracle", "local"):
        raise InputError("", "--engine", f"partitions run on auto, oracle or local, not {engine}")
    if engine == "oracle":
        require_plain(world, "the oracle engine")
    if engine != "auto":
        return engine
    if world.stipulations:
        return "local"
    if task in ("coarsest", "optimize"):
        return "oracle"
    return "local" if all_sensors_fits(world, finest) else "oracle"


def upper_engine(
    world: World,
    *,
    engine: str = "auto",
    finest: Finest | None = None,
    constraints=None,
    custom=(),
    mode: str = "upper",
) -> str:
    """The engine that lists upper covers: ``oracle`` (lazy local sets, no all-sensors
    graph: :mod:`jpsd.search.lazycovers`) or ``local``. The one place ``enumerate``,
    ``count``, ``report`` and ``batch`` ask.

    The oracle engine lists *plain* upper covers only: no constraint, no custom clause,
    no ``--all``, no stipulation. ``--engine oracle`` on any other question is refused
    (InputError); under ``auto`` a plain question takes :func:`choose_engine`'s answer,
    any other the local engine.
    """
    from ..errors import InputError
    from ..world.constraints import Constraints

    plain = (
        (constraints is None or constraints == Constraints())
        and not custom
        and mode == "upper"
        and not world.stipulations
    )
    if engine == "oracle":
        if not plain:
            raise InputError(
                "",
                "--engine",
                "the oracle engine lists plain upper covers (no constraints, no --all, no "
                "stipulations) or partitions (--partition --coarsest)",
            )
        require_plain(world, "the oracle engine")
        return "oracle"
    if engine != "auto" or not plain:
        return "local"
    return choose_engine(world, "auto", finest, task="upper")


def finest(world: World, time_limit: float | None = None, semantics: str = "strong"):
    """The finest sensor's lazy check, first (None with stipulations: nothing is monotone)."""
    if world.stipulations:
        return None
    return finest_first(world, time_limit=time_limit, semantics=semantics)
