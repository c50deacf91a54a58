"""Independent test oracles: brute force over every cover, and plan simulation.

Neither uses the attractor in jpsd.sensing.checker: brute force asks the checker only
one yes/no question per cover, and the simulator walks the world itself.
"""

from __future__ import annotations

import json
import os
from itertools import combinations
from pathlib import Path

from jpsd.sensing.beliefs import BeliefGraph
from jpsd.sensing.checker import Plan, suffices


def _find_reference() -> Path:
    """The reference worlds shipped with the tests (a copy of the shared folder,
    unedited); $JPSD_REFERENCE may point elsewhere, e.g. at a newer copy."""
    import os

    env = os.environ.get("JPSD_REFERENCE")
    ref = Path(env) if env else Path(__file__).resolve().parent / "data" / "reference"
    if not (ref / "expected.json").is_file():
        raise RuntimeError(f"reference worlds not found in {ref}")
    return ref


REF = _find_reference()


def canon(covers) -> set[frozenset[frozenset[str]]]:
    return {frozenset(frozenset(s) for s in c) for c in covers}


def reference_worlds():
    """(path, answers) for every world under tests/data/reference."""
    out = []
    for exp in sorted(REF.rglob("expected.json")):
        for name, answers in sorted(json.loads(exp.read_text()).items()):
            out.append((exp.parent / name, answers))
    return out


def all_covers(n: int):
    """Every family of non-empty subsets of an n-set whose union is the whole set."""
    full = (1 << n) - 1
    sets = list(range(1, full + 1))
    for r in range(1, len(sets) + 1):
        for fam in combinations(sets, r):
            u = 0
            for g in fam:
                u |= g
            if u == full:
                yield fam


def brute_force(graph: BeliefGraph, pred=lambda c: True):
    """(solutions, upper covers) by checking every cover of Y."""
    n = len(graph.world.observations)
    sols = [frozenset(c) for c in all_covers(n) if pred(c) and suffices(graph, c)]
    sset = set(sols)
    upper = [c for c in sols if not any(c < d for d in sset)]
    return sols, upper


def coarsest_by_brute_force(world):
    """The coarsest sufficient partitions, by checking every partition of Y."""
    from jpsd.sensing.covers import set_partitions

    g = BeliefGraph(world)
    n = len(world.observations)
    good = [p for p in set_partitions(n) if suffices(g, p)]

    def coarser(q, p):  # every block of p inside a block of q, and q != p
        return q != p and all(any(b & c == b for c in q) for b in p)

    return sorted(p for p in good if not any(coarser(q, p) for q in good))


def simulate(plan: Plan) -> str | None:
    """Walk every world execution under the plan; None if all reach the goal.

    The sensor may return any reading whose set holds the emitted observation.
    Fails on: a reading or action the plan does not handle, a world vertex
    outside the plan's belief, a reached belief that breaks a stipulation, an
    execution that can run forever, or one that stops outside the goal.
    """
    g = plan.graph
    w = g.world
    cover = plan.cover
    yidx = g.yindex
    names = {b: frozenset(g.names(b)) for b in plan.steps}
    start = [(v, plan.initial) for v in w.initial]
    state_color: dict[tuple[str, int], int] = {}

    def visit(v: str, b: int, depth: int) -> str | None:
        if v not in names[b]:
            return f"world vertex {v} outside belief {g.label(b)}"
        for st in w.stipulations:
            if not st.holds(names[b]):
                return f"belief {g.label(b)} breaks {st}"
        key = (v, b)
        if state_color.get(key) == 1:
            return f"execution can cycle through {v} in {g.label(b)}"
        if state_color.get(key) == 2:
            return None
        state_color[key] = 1
        step = plan.steps[b]
        err = None
        if step[0] == "goal":
            if v not in w.goal:
                err = f"plan stops at {v}, not a goal"
        elif step[0] == "inside":  # the same vertex, the larger belief's plan from here
            err = visit(v, step[1], depth + 1)
        elif step[0] == "action":
            acts, nxt = step[1], step[2]
            for a in acts:
                targets = [t for labs, t in w.out_edges[v] if a in labs]
                if not targets:
                    err = err or f"action {a} unavailable at {v}"
                for t in targets:
                    err = err or visit(t, nxt, depth + 1)
        else:
            branches = {i: t for _s, t, idx in step[1] for i in idx}
            for labs, t in w.out_edges[v]:
                for y in labs:
                    for i, m in enumerate(cover, start=1):
                        if m >> yidx[y] & 1:
                            if i not in branches:
                                err = err or f"reading {i} unhandled at {g.label(b)}"
                            else:
                                err = err or visit(t, branches[i], depth + 1)
            if not w.out_edges[v]:
                err = err or f"dead end {v}"
        state_color[key] = 2
        return err

    for v, b in start:
        err = visit(v, b, 0)
        if err:
            return err
    return None


def random_worlds(vertices=(3, 9), labels=(2, 5), starts=(1, 4)):
    """A hypothesis strategy: seeded random robot-like worlds of the given sizes."""
    from hypothesis import strategies as st

    from jpsd.world.generators import random_world
    from jpsd.world.model import world_from_dict

    return st.builds(
        lambda n, k, seed, init: world_from_dict(random_world(n, k, seed=seed, n_initial=init)),
        st.integers(*vertices),
        st.integers(*labels),
        st.integers(0, 10_000),
        st.integers(*starts),
    )


def jpsd_cli(*args, timeout: float | None = 120, process: bool = False, **kw):
    """The ``jpsd`` command, as a :class:`subprocess.CompletedProcess`: the one CLI helper.

    In this process by default (the parser, the handlers and every exit path are the
    same code, and it is several times faster than a new interpreter); in a process of
    its own with ``process=True``, for what is about the process itself: signals,
    start-up, the memory bound, an exit code set by the interpreter. ``timeout`` holds
    for a process only.
    """
    import contextlib
    import io
    import subprocess
    import sys

    argv = [str(a) for a in args]
    if kw and not process:
        raise TypeError(f"{sorted(kw)} need a process of its own: pass process=True")
    if process:
        return subprocess.run(
            [sys.executable, "-m", "jpsd", *argv],
            capture_output=True,
            text=True,
            timeout=timeout,
            **kw,
        )
    from jpsd.cli import common
    from jpsd.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    common.OUTPUT_STARTED = False
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse: --help, a bad flag
            rc = exc.code if isinstance(exc.code, int) else 2
    return subprocess.CompletedProcess(["jpsd", *argv], rc, out.getvalue(), err.getvalue())


def process_gone(pid: int) -> bool:
    """Is there no process ``pid`` any more (a forked child reaped)?"""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False
