"""jpsd — every robot sensor that suffices to solve a planning problem.

Data flows one way::

    world file --load_world--> World --BeliefGraph--> belief graph
      --LocalEncoding / Encoding--> clauses (solver-independent)
      --backend--> pysat / CP-SAT --enumeration loop (seed, grow, verify, block)-->
      upper covers + conflicts + witness plans --report--> JSON / text / pictures

Beside the loop: :func:`distinctions` (what every sufficient sensor tells
apart) and :func:`optimize` (the cheapest sufficient sensor, proved optimal).

Glossary: the levels of identity
--------------------------------
world vertex
    A name from the world file (``"pL"``); observation or action kind.
belief
    A non-empty set of world vertices of one kind: what the robot may be at.
    Internally an ``int`` bitmask over vertices with a dense id in the
    :class:`~jpsd.sensing.beliefs.BeliefGraph`.
reading projection
    ``S = G ∩ Y(B)``: what a reading with preimage ``G`` tells the robot at
    observation belief ``B``. A Y-bitmask; each non-empty one is a transition.
cover set
    ``G ⊆ Y``, one preimage of a sensor reading; a cover is a family of them
    whose union is Y. Internally a Y-bitmask; in output a list of labels in the
    order of Y.
local set
    A non-empty subset of some open observation belief's Y(B) (SPEC section
    9). Without stipulations an upper cover is fixed by its local sets
    (:class:`~jpsd.sensing.families.ConflictFamily`), so the local engine has variables for
    these only.
conflict
    A minimal set of observations outside an upper cover: "no reading may
    show all of these" — for a pair, "tell a from b". Always a local set.
solver literal
    An ``int`` from the encoding's :class:`pysat.formula.IDPool`, always
    obtained from a meaningful key such as ``("cover", frozenset({"a"}))``.

Examples
--------
>>> import jpsd
>>> from jpsd.world.examples import door
>>> [c.sets for c in jpsd.enumerate(door())]
[[['a'], ['b']]]
"""

from __future__ import annotations

__all__ = [
    "BeliefGraph",
    "Constraints",
    "distinctions",
    "optimize",
    "CheckResult",
    "InputError",
    "World",
    "check",
    "count",
    "decide",
    "enumerate",
    "load_world",
    "suffices",
    "world_from_dict",
]
__version__ = "0.2.0"


# Everything loads on first use, so `import jpsd` (and the CLI's start-up, where
# Ctrl-C must still give clean output) stays light: networkx and the solver
# libraries come in only when a name that needs them is asked for.
_LAZY = {
    "BeliefGraph": ("sensing.beliefs", "BeliefGraph"),
    "CheckResult": ("sensing.checker", "CheckResult"),
    "check": ("sensing.decide", "check"),
    "decide": ("sensing.decide", "decide"),
    "suffices": ("sensing.checker", "suffices"),
    "InputError": ("errors", "InputError"),
    "World": ("world.model", "World"),
    "load_world": ("world.model", "load_world"),
    "world_from_dict": ("world.model", "world_from_dict"),
    "enumerate": ("search.engine", "enumerate_covers"),
    "count": ("search.engine", "count_covers"),
    "optimize": ("search.optimizer", "optimize"),
    "distinctions": ("search.distinguish", "distinctions"),
    "Constraints": ("world.constraints", "Constraints"),
}


def _world_svg(world):
    """A notebook shows a world as its picture (None without Graphviz). Attached here, at
    the top, so that jpsd.world.model, below every stage, reaches no picture code."""
    from .report.render import world_svg

    return world_svg(world)


def _attach_pictures() -> None:
    from .world.model import World

    World._repr_svg_ = _world_svg  # type: ignore[attr-defined]


_attach_pictures()


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        return getattr(importlib.import_module(f".{mod}", __name__), attr)
    raise AttributeError(name)
