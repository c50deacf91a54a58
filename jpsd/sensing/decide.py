"""``decide``: does this sensor suffice? The Python front door, for both semantics.

One call answers for a world and a sensor: the plan search (SPEC section 10) under
``semantics="strong"``, and under ``"almost-sure"`` (SPEC section 11) the strong plan
first, then the fixpoint on a growing policy's graph; either way the answer is re-checked
solver-free on the certificate's own beliefs (:func:`~jpsd.sensing.certify.certified_check`).
No belief graph of every sensor is built, so a map world is answered in milliseconds
where ``check(BeliefGraph(world), cover)`` builds every belief.

Invariant: a :class:`Decision` says ``suffices`` only with a plan or (probability one,
randomised choices) a reason naming the choices, and ``fails`` only with a reason; a
time limit or the belief bound raises :class:`~jpsd.errors.TimeLimit` (``Undecided``),
never "fails".

>>> from jpsd.world.examples import door
>>> decide(door(), [["a"], ["b"]])
Decision(suffices, strong: a plan over 4 beliefs)
>>> decide(door(), "blind").sufficient
False
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError
from ..world.model import World
from .checker import Plan
from .covers import Cover, finest_cover, from_labels, normalize


@dataclass
class Decision:
    """One sensor decided: the verdict, its certificate (``plan`` or ``reason``), and how."""

    sufficient: bool
    semantics: str
    cover: Cover
    plan: Plan | None = None
    reason: str = ""
    #: the certificate's own beliefs, and which procedure answered
    stats: dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        verdict = "suffices" if self.sufficient else "fails"
        if self.plan is not None:
            how = f"a plan over {self.stats.get('beliefs', len(self.plan.steps))} beliefs"
        else:
            first = self.reason.splitlines()[0] if self.reason else ""
            how = first if len(first) <= 80 else first[:77] + "..."
        return f"Decision({verdict}, {self.semantics}: {how})"

    def _repr_html_(self) -> str:
        import html

        verdict = "suffices" if self.sufficient else "does not suffice"
        body = "\n".join(self.plan.lines()) if self.plan is not None else self.reason
        return (
            f"<p><b>{html.escape(verdict)}</b> ({html.escape(self.semantics)}; "
            f"{html.escape(str(self.stats.get('engine', '')))})</p>"
            f"<pre>{html.escape(body)}</pre>"
        )


def as_cover(world: World, sensor: Any) -> Cover:
    """A sensor as Y-bitmasks: already bitmasks, sets of labels, or ``"finest"`` /
    ``"blind"``."""
    ys = world.observations
    if sensor == "finest":
        return finest_cover(len(ys))
    if sensor == "blind":
        return normalize([(1 << len(ys)) - 1])
    sets = list(sensor)
    if all(isinstance(s, int) for s in sets):
        cover = normalize(sets)
    else:
        sets = [list(s) for s in sets]
        unknown = sorted({y for s in sets for y in s} - set(ys))
        if unknown:
            raise InputError("", "sensor", f"no observation {unknown[0]!r} in the world")
        cover = from_labels(sets, ys)
    covered = 0
    for g in cover:
        covered |= g
    if covered != (1 << len(ys)) - 1:
        missing = next(y for i, y in enumerate(ys) if not covered >> i & 1)
        raise InputError("", "sensor", f"the readings do not cover observation {missing!r}")
    return cover


def decide(
    world: World,
    sensor: Sequence[int] | Sequence[Sequence[str]] | str,
    *,
    semantics: str | None = None,
    time_limit: float | None = None,
) -> Decision:
    """Does ``sensor`` suffice in ``world``? See the module docstring.

    ``semantics``: ``"strong"`` or ``"almost-sure"`` (default: the world file's own, else
    strong). ``time_limit`` in seconds bounds the search (then TimeLimit).
    """
    from ..world.model import semantics_for
    from .certify import certified_check

    semantics = semantics_for(world, semantics)
    cover = as_cover(world, sensor)
    deadline = None if time_limit is None else time.monotonic() + time_limit
    res, graph, verdict = certified_check(world, cover, deadline, semantics=semantics)
    if verdict is not None:
        engine = "plan search"
        if semantics == "almost-sure":
            engine += " (a strong plan)" if res.sufficient else " (one reading: the worst case)"
        searched = verdict.beliefs
    else:
        engine = "fixpoint on " + ("a policy's graph" if graph.policy else "the sensor's graph")
        searched = len(graph)
    stats = {"beliefs": len(graph), "searched": searched, "engine": engine}
    return Decision(res.sufficient, semantics, res.cover, res.plan, res.reason, stats)


def check(world_or_graph: Any, sensor: Any, **options: Any) -> Any:
    """``jpsd.check``: :func:`decide` for a :class:`~jpsd.world.model.World` (the plan
    search, both semantics); for a :class:`~jpsd.sensing.beliefs.BeliefGraph` already
    built, the solver-free checker on it (:func:`jpsd.sensing.checker.check`), as before.

    >>> import jpsd
    >>> from jpsd.world.examples import door
    >>> jpsd.check(door(), "finest", semantics="almost-sure").sufficient
    True
    """
    if isinstance(world_or_graph, World):
        return decide(world_or_graph, sensor, **options)
    from .checker import check as check_graph

    return check_graph(world_or_graph, sensor, **options)
