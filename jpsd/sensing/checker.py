"""The solver-free sufficiency checker (SPEC section 4).

Given a cover, compute the least fixpoint of winning beliefs by a backward
attractor over the belief graph: goal beliefs win; an open action belief wins
once some successor wins; an open observation belief wins once every successor
its readings can lead to wins. Each belief wins at most once, so the check is
linear in the number of belief-graph transitions the cover uses. Winning in
attractor order gives every belief a rank, and the plan always steps to a
strictly lower rank, so the plan is acyclic (every execution is finite).

This module is the reference every engine answer is tested against.

Examples
--------
>>> from jpsd.world.examples import door
>>> from jpsd.sensing.covers import from_labels
>>> w = door()
>>> g = BeliefGraph(w)
>>> check(g, from_labels([["a"], ["b"]], w.observations)).sufficient
True
>>> r = check(g, from_labels([["a", "b"]], w.observations))
>>> r.sufficient, r.reason.splitlines()[-1]
(False, "{G,T} is losing: vertex 'T' has no out-edges")
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ..world.constraints import Constraints
from ..world.model import World
from .attractor import Attractor
from .beliefs import GOAL, LOSE, OPEN, BeliefGraph
from .covers import MAX_LISTED_READINGS, Cover, adjacency_of, is_contiguous, max_overlap, normalize
from .families import Readings


@dataclass
class Plan:
    """A witness plan: for each reached belief, what the robot does there.

    ``steps[b]`` is ``("goal",)``, ``("action", actions, next)``,
    ``("observation", [(projection mask, next, reading indices), ...])`` — one
    branch per distinct projection S = G ∩ Y(B), listing the readings (1-based
    positions in the cover) that show S — or ``("inside", larger)``: the robot's
    belief lies inside ``larger`` and it plays that belief's plan from here (its
    vertices are among that belief's, so every execution follows that plan).
    """

    graph: BeliefGraph
    cover: Cover
    initial: int
    steps: dict[int, tuple] = field(default_factory=dict)

    #: False when ``cover`` is not the reported explicit cover (the local engine's
    #: local part): reading numbers would then name the wrong sets
    list_readings: bool = True

    #: above this many sets, JSON branches omit their reading lists (see docs/semantics.md)
    MAX_LISTED_READINGS = MAX_LISTED_READINGS

    def to_json(self) -> dict[str, Any]:
        g = self.graph
        listed = self.list_readings and len(self.cover) <= self.MAX_LISTED_READINGS
        beliefs: dict[str, Any] = {}
        for b, step in self.steps.items():
            key = g.label(b)
            if step[0] == "goal":
                beliefs[key] = {"kind": "goal"}
            elif step[0] == "inside":
                beliefs[key] = {"kind": "inside", "plays": g.label(step[1])}
            elif step[0] == "action":
                beliefs[key] = {"kind": "action", "action": list(step[1]), "next": g.label(step[2])}
            else:
                branches = []
                for s, t, idx in step[1]:
                    br: dict[str, Any] = {"sees": list(g.labels_of(s)), "next": g.label(t)}
                    if listed:
                        br["readings"] = list(idx)
                    branches.append(br)
                beliefs[key] = {"kind": "observation", "branches": branches}
        out: dict[str, Any] = {"initial": g.label(self.initial), "beliefs": beliefs}
        if not listed:
            out["readings"] = "each branch serves every set G of the cover with G ∩ Y(B) = sees"
        return out

    def moves(self, most: int = 12) -> str:
        """The plan's opening in words: the actions it takes while what it sees leaves one
        way on, runs of one action counted ("N 4 times, then W, then E 2 times"), and
        where the readings first branch. '' when it branches at once."""
        runs: list[list] = []
        b, seen = self.initial, set()
        ending = ""
        while b not in seen:
            seen.add(b)
            step = self.steps[b]
            if step[0] == "goal":
                ending = ": at the goal"
                break
            if step[0] == "action":
                act = "+".join(step[1])
                if runs and runs[-1][0] == act:
                    runs[-1][1] += 1
                else:
                    runs.append([act, 1])
                b = step[2]
            elif step[0] == "inside":
                b = step[1]
            elif len(step[1]) == 1:
                b = step[1][0][1]
            else:
                ending = f", then by what it sees ({len(step[1])} ways on)"
                break
        if not runs:
            return ""
        words = [f"{a} {n} times" if n > 1 else a for a, n in runs[:most]]
        more = f", … ({len(runs) - most} more runs)" if len(runs) > most else ""
        start = self.graph.beliefs[self.initial].mask.bit_count()
        where = f"from any of {start} starts" if start > 1 else "from the start"
        return f"{where}: " + ", then ".join(words) + more + ending

    def lines(self, readings: bool = False) -> list[str]:
        """The plan as indented text, depth first from the initial belief.

        ``readings`` adds which readings (1-based positions in the cover) show
        each projection.
        """
        readings = readings and self.list_readings
        g = self.graph
        out: list[str] = []
        seen: set[int] = set()

        # a stack, not recursion: a plan may be thousands of steps deep (a long corridor)
        todo: list[tuple[int, int, str]] = [(self.initial, 0, "")]
        while todo:
            b, depth, prefix = todo.pop()
            pad = "  " * depth
            step = self.steps[b]
            head = f"{pad}{prefix}{g.brief(b)}"
            if b in seen and step[0] != "goal":
                out.append(f"{head}  (as above)")
                continue
            seen.add(b)
            if step[0] == "goal":
                out.append(f"{head}  goal")
            elif step[0] == "inside":
                out.append(f"{head}  inside the next belief: play its plan")
                todo.append((step[1], depth + 1, "-> "))
            elif step[0] == "action":
                out.append(f"{head}  do {'+'.join(step[1])}")
                todo.append((step[2], depth + 1, "-> "))
            else:
                out.append(f"{head}  observe")
                for s, t, idx in reversed(step[1]):
                    which = f" (reading {_ranges(idx)})" if readings else ""
                    todo.append((t, depth + 1, f"sees {{{','.join(g.labels_of(s))}}}{which} -> "))
        return out


@dataclass
class CheckResult:
    sufficient: bool
    cover: Cover
    plan: Plan | None = None
    reason: str = ""
    winning: frozenset[int] = frozenset()


def required_successors(graph: BeliefGraph, cover: Sequence[int]) -> list[set[int] | None]:
    """For every observation belief, the successors the cover's readings force."""
    seen: dict[int, set[int]] = {}  # the projections depend only on Y(B)
    req: list[set[int] | None] = []
    for b in graph.beliefs:
        if b.is_obs and b.status == OPEN:
            if b.ymask not in seen:
                seen[b.ymask] = {m & b.ymask for m in cover} - {0}
            # a trap certificate's graph keeps only some readings (beliefs.BeliefGraph)
            req.append({b.readings[s] for s in seen[b.ymask] if s in b.readings})
        else:
            req.append(None)
    return req


def winning_region(graph: BeliefGraph, cover: Sequence[int]) -> tuple[list[int], dict[int, int]]:
    """Attractor ranks (-1: not winning) and, per winning action belief, its action index."""
    n = len(graph)
    req = required_successors(graph, cover)
    preds: list[list[int]] = [[] for _ in range(n)]
    need = [0] * n
    for b in graph.beliefs:
        if b.status != OPEN:
            continue
        if b.within is not None:  # wins once the belief it lies inside wins
            need[b.id] = 1
            preds[b.within].append(b.id)
        elif b.is_obs:
            succ = req[b.id]
            need[b.id] = len(succ)
            for t in succ:
                preds[t].append(b.id)
        else:
            need[b.id] = 1
            for t in {t for _, t in b.actions}:
                preds[t].append(b.id)
    att = Attractor(preds, need)
    att.add(b.id for b in graph.beliefs if b.status == GOAL)
    choice: dict[int, int] = {}
    for b in graph.beliefs:
        if att.rank[b.id] > 0 and not b.is_obs and b.within is None:
            t = att.by[b.id]
            choice[b.id] = next(i for i, (_, s) in enumerate(b.actions) if s == t)
    return att.rank, choice


def check(graph: BeliefGraph, cover: Sequence[int]) -> CheckResult:
    """Does ``cover`` (Y-bitmasks covering Y) suffice? With a plan or a reason."""
    cover = normalize(cover)
    rank, _ = winning_region(graph, cover)
    winning = frozenset(i for i, r in enumerate(rank) if r >= 0)
    if rank[graph.initial] < 0:
        return CheckResult(False, cover, reason=explain(graph, cover, rank), winning=winning)
    plan = certified_plan(graph, cover, rank)
    assert plan is not None  # the attractor's ranks always certify
    return CheckResult(True, cover, plan=plan, winning=winning)


def certified_plan(graph: BeliefGraph, cover: Sequence[int], rank: Sequence[int]) -> Plan | None:
    """The plan a ranking certifies, or None if it certifies nothing.

    ``rank`` (−1: unranked) certifies ``cover`` when, from the initial belief,
    every reached observation belief is ranked above the successor of every
    reading the cover gives there, every reached action belief above some
    successor, and the walk ends at goals. Checking that walks the plan only,
    never the whole graph, so any engine's certificate is re-checked at the
    cost of its plan (the grower's, :func:`check`'s own attractor).
    """
    cover = normalize(cover)
    if rank[graph.initial] < 0:
        return None
    plan = Plan(graph, cover, graph.initial)
    by_mask: dict[int, dict[int, tuple[int, ...]]] = {}  # Y(B) -> projection -> readings
    readings: Readings | None = None
    todo = [graph.initial]
    while todo:
        b = todo.pop()
        if b in plan.steps:
            continue
        node = graph.beliefs[b]
        r = rank[b]
        if node.status == GOAL:
            plan.steps[b] = ("goal",)
        elif node.status != OPEN:
            return None
        elif node.within is not None:
            if not 0 <= rank[node.within] < r:
                return None
            plan.steps[b] = ("inside", node.within)
            todo.append(node.within)
        elif not node.is_obs:
            step = min(
                ((rank[t], i) for i, (_, t) in enumerate(node.actions) if 0 <= rank[t] < r),
                default=None,
            )
            if step is None:
                return None
            acts, t = node.actions[step[1]]
            plan.steps[b] = ("action", acts, t)
            todo.append(t)
        else:
            groups = by_mask.get(node.ymask)
            if groups is None:
                if readings is None:
                    readings = Readings(cover, graph.full_y.bit_length())
                # only the sets that meet Y(B): a wide cover is not walked per belief
                acc = readings.grouped(node.ymask, start=1)  # (readings are 1-based)
                # one tuple per (Y(B), S), shared by every belief with that Y(B)
                groups = by_mask[node.ymask] = {s: tuple(v) for s, v in acc.items()}
            branches = [(s, node.readings[s], idx) for s, idx in groups.items()]
            if not all(0 <= rank[t] < r for _, t, _ in branches):
                return None
            todo.extend(t for _, t, _ in branches)
            plan.steps[b] = ("observation", branches)
    return plan


def _ranges(idx: tuple[int, ...]) -> str:
    """1,2,3,5 -> '1-3,5'."""
    out, start, prev = [], None, None
    for i in [*idx, None]:
        if start is not None and (i is None or i != prev + 1):
            out.append(str(start) if start == prev else f"{start}-{prev}")
            start = None
        if i is not None and start is None:
            start = i
        prev = i
    return ",".join(out)


def suffices(graph: BeliefGraph, cover: Sequence[int]) -> bool:
    return winning_region(graph, cover)[0][graph.initial] >= 0


def explain(
    graph: BeliefGraph,
    cover: Sequence[int],
    rank: list[int],
    start: int | None = None,
    numbered: bool = True,
) -> str:
    """A path from ``start`` (the initial belief) to where the goal cannot be forced.

    ``numbered`` names readings by their position in the cover; otherwise by
    what they show.
    """
    lines = []
    b = graph.initial if start is None else start
    on_path: list[int] = []
    while True:
        node = graph.beliefs[b]
        held = graph.held(b)
        if held is not None and held not in on_path:  # the trail goes on inside it
            lines.append(
                f"{graph.brief(b)} holds {graph.brief(held)}: it loses wherever that one "
                "does (knowing less never helps)"
            )
            on_path.append(b)
            b = held
            continue
        if node.status == LOSE:
            lines.append(f"{graph.brief(b)} is losing: {node.reason}")
            break
        if b in on_path:
            lines.append(
                f"{graph.brief(b)} repeats: from here the robot can only cycle, "
                "never forcing the goal"
            )
            break
        on_path.append(b)
        if node.is_obs:
            bad = [
                (i, m & node.ymask)
                for i, m in enumerate(normalize(cover), start=1)
                if (m & node.ymask) in node.readings and rank[node.readings[m & node.ymask]] < 0
            ]
            i, s = bad[0]
            t = node.readings[s]
            what = f"reading {i} shows" if numbered else "a reading that shows"
            lines.append(
                f"at {graph.brief(b)}, {what} {{{','.join(graph.labels_of(s))}}} "
                f"and leads to {graph.brief(t)}"
            )
            b = t
        else:
            # every action loses; show the one a person would try first: off the path, one
            # that moves the robot (a move into a wall ends inside the belief it came
            # from), and then the nearest the goal (not the first: it may hit a wall)
            came = graph.beliefs[on_path[-2]].mask if len(on_path) > 1 else 0
            masks = {t: graph.beliefs[t].mask for _, t in node.actions}
            a, t = min(
                node.actions,
                key=lambda at: (at[1] in on_path, not masks[at[1]] & ~came,
                                graph.dyn.farthest(masks[at[1]]), at[0]),
            )  # fmt: skip
            spread = len(graph.names(t)) > len(graph.names(b))
            lines.append(
                f"at {graph.brief(b)}, no action forces the goal (even {'+'.join(a)}, "
                f"the nearest to it, {'may end anywhere in' if spread else 'leads to'} "
                f"{graph.brief(t)})"
            )
            b = t
    return "\n".join(lines)


def fold_trail(reason: str, most: int = 7) -> list[str]:
    """A failure's whole trail in at most ``most`` lines: its first steps, how many are
    folded away, and its last steps (where the robot is kept from the goal)."""
    lines = reason.splitlines()
    if len(lines) <= most:
        return lines
    head, tail = 2, most - 3
    return [*lines[:head], f"... {len(lines) - head - tail} more steps ...", *lines[-tail:]]


def nothing_suffices(fin, folded: bool = True) -> str:
    """What a failed finest-sensor check says ("" when it suffices or is None): one
    sentence, then (``folded``) its whole trail folded to a few lines; ``fin`` is anything
    with ``sufficient`` and ``reason`` (a Finest, a CheckResult)."""
    if fin is None or fin.sufficient:
        return ""
    lines = fold_trail(fin.reason) if fin.reason else []
    head = "no sensor suffices: even the finest sensor fails (every observation its own reading)"
    if folded and lines:
        return head + ":\n" + "\n".join("  " + ln for ln in lines)
    return f"{head}: {lines[-1] if lines else ''}"


def satisfies(cover: Sequence[int], c: Constraints, world: World) -> bool:
    """Does ``cover`` meet the fabrication constraints ``c``? (solver-free)"""
    cv = normalize(cover)
    if c.partition and max_overlap(cv) != 0:
        return False
    if c.overlap is not None and max_overlap(cv) > c.overlap:
        return False
    if c.width is not None and any(m.bit_count() != c.width for m in cv):
        return False
    if c.outputs is not None and len(cv) != c.outputs:
        return False
    if c.contiguous and not is_contiguous(cv, adjacency_of(world.observations, world.neighbors)):
        return False
    return True


def is_upper_cover(graph: BeliefGraph, cover: Sequence[int], c: Constraints | None = None) -> bool:
    """Solver-free check (SPEC section 5): a solution no single extra set keeps a solution.

    Exact for constraints closed under sub-covers; under ``outputs`` every
    solution is upper, so only the solution test applies.
    """
    c = c or Constraints()
    world = graph.world
    cv = normalize(cover)
    if not (satisfies(cv, c, world) and suffices(graph, cv)):
        return False
    if c.outputs is not None:
        return True
    inside = set(cv)
    for m in range(1, graph.full_y + 1):
        if m not in inside:
            bigger = cv + (m,)
            if satisfies(bigger, c, world) and suffices(graph, bigger):
                return False
    return True
