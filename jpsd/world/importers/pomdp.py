"""Cassandra's ``.POMDP`` text format, read into a p-graph (SPEC section 1).

The format is the one pomdp-solve, SARSOP and POMDPs.jl read: a header (``discount``,
``values``, ``states`` / ``actions`` / ``observations`` as a count or a list of names,
``start`` in every form), then ``T:``, ``O:`` and ``R:`` lines in their single-entry, row
and matrix forms, with ``*`` in any slot and ``uniform`` / ``identity`` for whole rows or
matrices. A later line overrides an earlier one, as in pomdp-solve. Line breaks are free;
``#`` starts a comment.

Invariants of the p-graph :func:`to_world` builds:

- a probability counts as possible when it is above ``threshold``; a row none of whose
  entries is above it keeps its most likely entries (the description counts them);
- an observation vertex per reachable state, split by action only where the observation
  support after entering that state depends on the action;
- the initial vertices are the states with non-zero start probability;
- goal states are absorbing (every action stays), so their resets are cut; a goal
  *action* leads to one extra goal vertex; dead states have no out-edges;
- a ``T:`` row never given means that action is not possible in that state;
- rows that do not sum to 1 (within 1e-4) are an error, never renormalised.

>>> text = '''states: tl tr
... actions: listen open
... observations: hl hr
... start: uniform
... T: listen identity
... T: open uniform
... O: listen
... 0.85 0.15
... 0.15 0.85
... O: open uniform
... R: open : tl : * : * 10'''
>>> p = parse(text, "tiger.POMDP")
>>> p.states, p.start
(['tl', 'tr'], [0.5, 0.5])
>>> doc = to_world(p, goal_reward=True, threshold=0.5)
>>> sorted(doc["observations"]), doc["goal"]
(['hl', 'hr'], ['GOAL'])
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from ...errors import InputError, quote
from .pomdp_parse import TOLERANCE, Pomdp, Token, parse, tokens  # noqa: F401  (the reader)

# -- the p-graph -------------------------------------------------------------------------
GOAL = "GOAL"


def _support(row: Sequence[float], threshold: float) -> tuple[list[int], bool]:
    """(the possible entries, whether the row fell back to its most likely ones)."""
    idx = [i for i, p in enumerate(row) if p > threshold]
    if idx or not any(p > 0 for p in row):
        return idx, False
    top = max(row)
    return [i for i, p in enumerate(row) if p >= top - 1e-12], True


def _indices(p: Pomdp, items: Iterable[str], what: str, kind: str) -> list[int]:
    names = p.states if kind == "state" else p.actions
    out = []
    for it in items:
        if it in names:
            out.append(names.index(it))
        elif it.isdigit() and int(it) < len(names):
            out.append(int(it))
        else:
            raise InputError(p.source, what, f"unknown {kind} {quote(it)}")
    return out


def goals_by_reward(p: Pomdp) -> tuple[list[int], list[tuple[int, int]]]:
    """(goal states, goal (action, state) pairs): where the largest positive reward is paid.

    An entry naming an end state makes that state a goal; one naming only a start state
    (any action) makes the start state a goal; one naming an action and a start state makes
    that action there a goal action.
    """
    if p.values == "cost":
        raise InputError(
            p.source, "--goal-reward", "the file gives costs; name the goal with --goal"
        )
    best = max((r[4] for r in p.rewards), default=0.0)
    if best <= 0:
        raise InputError(p.source, "--goal-reward", "no reward in the file is positive")
    states: set[int] = set()
    acts: set[tuple[int, int]] = set()
    for a, s, e, _o, v in p.rewards:
        if v < best - 1e-12:
            continue
        if e is not None:
            states.add(e)
        elif s is not None and a is None:
            states.add(s)
        elif s is not None and a is not None:
            acts.add((a, s))
        else:
            raise InputError(
                p.source, "--goal-reward", "the largest reward names no state; use --goal"
            )
    return sorted(states), sorted(acts)


def to_world(
    p: Pomdp,
    *,
    goal: Sequence[str] = (),
    goal_reward: bool = False,
    goal_action: Sequence[str] = (),
    dead: Sequence[str] = (),
    threshold: float = 0.0,
    act_first: bool = False,
    name: str | None = None,
) -> dict[str, Any]:
    """The p-graph of a parsed POMDP (see the module docstring for every choice)."""
    if not 0 <= threshold < 1:
        raise InputError(p.source, "--threshold", f"must be in [0, 1), not {threshold}")
    goals = set(_indices(p, goal, "--goal", "state"))
    gacts: set[tuple[int, int]] = set()
    for item in goal_action:
        a_name, sep, s_name = item.rpartition(":")
        if not sep:
            raise InputError(p.source, "--goal-action", f"expected ACTION:STATE, not {quote(item)}")
        (a,) = _indices(p, [a_name], "--goal-action", "action")
        (s,) = _indices(p, [s_name], "--goal-action", "state")
        gacts.add((a, s))
    if goal_reward:
        gs, ga = goals_by_reward(p)
        goals |= set(gs)
        gacts |= set(ga)
    if not goals and not gacts:
        raise InputError(
            p.source, "--goal", "name a goal: --goal STATE, --goal-action or --goal-reward"
        )
    deads = set(_indices(p, dead, "--dead", "state")) - goals
    S, A = p.states, p.actions
    fallbacks = 0
    never = 0
    succ: dict[tuple[int, int], list[int | None]] = {}  # None is the goal-action vertex
    starts = [s for s, q in enumerate(p.start) if q > 0]
    seen, todo = set(starts), list(starts)
    while todo:
        s = todo.pop()
        if s in deads:
            continue
        for a in range(len(A)):
            if s in goals:
                nxt: list[int | None] = [s]
            elif (a, s) in gacts:
                nxt = [None]
            elif (a, s) not in p.t_line:
                never += 1
                nxt = []
            else:
                sup, fell = _support(p.T[a][s], threshold)
                fallbacks += fell
                nxt = list(sup)
            succ[(a, s)] = nxt
            for t in nxt:
                if t is not None and t not in seen:
                    seen.add(t)
                    todo.append(t)
    reach = sorted(seen)

    def obs_support(a: int, s: int, needed: bool = True) -> frozenset[int]:
        nonlocal fallbacks
        if (a, s) not in p.o_line:
            if not needed:
                return frozenset()
            raise InputError(p.source, "O", f"no O: row for {A[a]} : {S[s]}, which can happen")
        sup, fell = _support(p.O[a][s], threshold)
        fallbacks += fell
        return frozenset(sup)

    entered_by: dict[int, set[int]] = {}
    for (a, _s), nxt in succ.items():
        for t in nxt:
            if t is not None:
                entered_by.setdefault(t, set()).add(a)
    enter: dict[tuple[int, int], str] = {}  # (action, state) -> the vertex it enters
    labels: dict[str, frozenset[int]] = {}  # observation vertex -> what it can show
    state_of: dict[str, int] = {}
    initial: list[str] = []
    split = 0
    for s in reach:
        sups = {a: obs_support(a, s) for a in sorted(entered_by.get(s, ()))}
        distinct = sorted(set(sups.values()), key=sorted)
        if len(distinct) > 1:
            split += 1
        for sup in distinct:
            group = [a for a in sups if sups[a] == sup]
            v = S[s] if len(distinct) == 1 else f"{S[s]}|after-{'+'.join(A[a] for a in group)}"
            labels[v], state_of[v] = sup, s
            enter.update({(a, s): v for a in group})
        if s in starts and not act_first:
            seen_first = frozenset().union(*(obs_support(a, s, False) for a in range(len(A))))
            if not seen_first:
                raise InputError(p.source, "O", f"no O: row says what start state {S[s]} shows")
            plain = not distinct or labels.get(S[s]) == seen_first
            v = S[s] if plain else f"{S[s]}|start"
            labels[v], state_of[v] = seen_first, s
            initial.append(v)
    if gacts:
        labels[GOAL] = frozenset().union(*(obs_support(a, t, False) for a, _ in gacts
                                           for t in range(len(S))))  # fmt: skip
    act_vertices: list[str] = []
    edges: list[dict[str, Any]] = []

    def names_of(v: str) -> list[str]:
        return [p.observations[o] for o in sorted(labels[v])]

    for v, s in state_of.items():
        if s not in deads:
            edges.append({"from": v, "to": f"{S[s]}/act", "labels": names_of(v)})
    for s in reach:
        if s in deads:
            continue
        u = f"{S[s]}/act"
        act_vertices.append(u)
        out: dict[str, list[str]] = {}
        for a in range(len(A)):
            for t in succ.get((a, s), []):
                out.setdefault(GOAL if t is None else enter[(a, t)], []).append(A[a])
        edges.extend({"from": u, "to": t, "labels": ls} for t, ls in out.items())
    if gacts:
        act_vertices.append(f"{GOAL}/act")
        edges.append({"from": GOAL, "to": f"{GOAL}/act", "labels": names_of(GOAL)})
        edges.append({"from": f"{GOAL}/act", "to": GOAL, "labels": list(A)})
    if act_first:
        initial = [f"{S[s]}/act" for s in starts if s not in deads]
        if not initial:
            raise InputError(p.source, "--dead", "every start state is dead")
    obs_vertices = list(labels)
    goal_vertices = [v for v in obs_vertices if v == GOAL or state_of[v] in goals]
    used = {o for v, s in state_of.items() if s not in deads for o in labels[v]}
    used |= labels.get(GOAL, frozenset())
    words = [
        f"Imported from {Path(p.source).name} (Cassandra .POMDP): {len(S)} states, "
        f"{len(A)} actions, {len(p.observations)} observations.",
        f"A probability counts as possible when it is above {threshold:g}"
        + (
            f"; {fallbacks} rows with no entry above it keep their most likely entries."
            if fallbacks
            else "."
        ),
    ]
    if goals:
        cut = sum(
            1
            for g in goals
            if g in seen
            and any(
                (a, g) in p.t_line and _support(p.T[a][g], threshold)[0] != [g]
                for a in range(len(A))
            )
        )
        words.append(
            f"Goal states {', '.join(S[g] for g in sorted(goals))}"
            + (" (from the largest reward)" if goal_reward else "")
            + " are absorbing: every action stays there"
            + (f"; the transitions out of {cut} of them (a reset) were cut." if cut else ".")
        )
    if gacts:
        words.append(
            "Goal actions "
            + ", ".join(f"{A[a]} in {S[s]}" for a, s in sorted(gacts))
            + f" lead to the goal vertex {GOAL}."
        )
    if deads:
        words.append(f"Dead ends: {', '.join(S[d] for d in sorted(deads))}.")
    if act_first:
        words.append("The robot acts first, as in the POMDP.")
    else:
        words.append(
            "Unlike the POMDP, the robot also sees an observation before its first "
            "action: what it could see there after any action."
        )
    if split:
        words.append(
            f"{split} states have one observation vertex per observation support, "
            "since what can be seen there depends on the action that entered it."
        )
    if never:
        words.append(
            f"{never} (action, state) pairs have no T: row: that action is not possible there."
        )
    if not goal_vertices:
        words.append("No goal can be reached from the start: no sensor can suffice.")
    if len(reach) < len(S):
        words.append(f"{len(S) - len(reach)} states the robot cannot reach were left out.")
    return {
        "name": name or Path(p.source).stem,
        "description": " ".join(words),
        "observation_vertices": obs_vertices,
        "action_vertices": act_vertices,
        "edges": edges,
        "initial": initial,
        "goal": goal_vertices,
        "observations": [o for i, o in enumerate(p.observations) if i in used],
    }


def read(path: str | Path, **options: Any) -> dict[str, Any]:
    """Read a ``.POMDP`` file into a SPEC section 1 document; options as :func:`to_world`."""
    from . import read_source

    text, source = read_source(path)
    return to_world(parse(text, source), **options)
