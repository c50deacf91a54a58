"""The ``jpsd`` command line (SPEC section 8).

Exit codes: 0 success (``check``: the cover suffices), 1 ``check``: it does not,
2 bad input (one line on stderr naming file, field and value), 3 incomplete
(a time limit or ``--limit`` stopped it; what was found is written), 70 an
unexpected error (one line; ``--debug`` shows the traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Sequence
from typing import Any

from ..errors import InputError, TimeLimit
from ..runtime.interrupts import parse_size
from .parser import build_parser


def _emit(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def cmd_check(args: argparse.Namespace) -> int:
    from ..runtime.run import Deadline
    from ..sensing.covers import sensor_map, to_labels
    from ..sensing.words import plural
    from ..world.model import load_world, semantics_for
    from .common import read_cover

    world = load_world(args.world)
    args.semantics = semantics_for(world, args.semantics)
    cover = read_cover(args.cover, world)
    deadline = Deadline.within(args.time_limit)
    merges = []
    try:
        from ..sensing.certify import certified_check

        # one plan (or one trap) searched for, and re-checked on its own beliefs
        res, graph, verdict = certified_check(world, cover, deadline.at, semantics=args.semantics)
        if args.semantics == "almost-sure" and verdict is None and graph.policy:
            forgot = (
                f", where the robot forgets {len(graph.rep)} others into larger ones"
                if graph.rep
                else ""
            )
            engine = (
                f"almost-sure, SPEC section 11 (the pair fixpoint on one plan's "
                f"{plural(len(graph), 'belief')}{forgot}; not the sensor's whole graph)"
            )
        elif args.semantics == "almost-sure" and verdict is None:
            engine = f"almost-sure, SPEC section 11 (this sensor's {len(graph)} beliefs)"
        elif args.semantics == "almost-sure":
            engine = (
                f"almost-sure: a strong plan, which reaches the goal with probability 1 (plan "
                f"search: {plural(verdict.beliefs, 'belief')} searched, re-checked on its own "
                f"{len(graph)})"
            )
        elif verdict is None:  # stipulations: a finer sensor may reveal too much
            engine = f"lazy (this sensor's {len(graph)} beliefs)"
        else:
            engine = (
                f"plan search: {plural(verdict.beliefs, 'belief')} searched, the "
                f"{'plan' if res.sufficient else 'trap'} re-checked on its own {len(graph)}"
            )
        if not res.sufficient and not world.stipulations and args.semantics == "strong":
            from ..search.distinguish import fatal_merges

            # the verdict stands either way: the merges get a few seconds at most
            for m in fatal_merges(graph, res.cover, deadline=deadline.sooner(FATAL_MERGE_SECONDS)):
                readings = [i for i, g in enumerate(res.cover, start=1) if g & m == m]
                merges.append((m, readings))
    except TimeLimit as err:  # a time limit, or the belief bound (Undecided): never "fails"
        return _check_undecided(args, world, cover, err)
    doc = {
        "instance": world.name,
        "observations": list(world.observations),
        "cover": to_labels(res.cover, world.observations),
        "sensor_map": sensor_map(res.cover, world.observations),
        "semantics": args.semantics,
        "sufficient": res.sufficient,
        "plan": res.plan.to_json() if res.plan else None,
        "reason": res.reason or None,
        "fatal_merges": [
            {"observations": list(graph.labels_of(m)), "readings": r} for m, r in merges
        ],
        "stats": {
            "beliefs": len(graph),  # the certificate's own (the whole graph with stipulations)
            "searched": len(graph) if verdict is None else verdict.beliefs,
            "engine": engine,
        },
    }

    def text() -> list[str]:
        sets = " ".join("{" + ",".join(s) + "}" for s in doc["cover"])
        verdict = "suffices" if res.sufficient else "does NOT suffice"
        if args.semantics == "almost-sure":
            verdict += (
                " (goal reached with probability 1)"
                if res.sufficient
                else (" (the goal is not reached with probability 1)")
            )
        out = [f"{world.name}: cover {sets} {verdict} ({engine})"]
        if res.plan:
            moves = res.plan.moves()
            return (
                out
                + ([f"moves {moves}"] if moves else [])
                + ["plan:"]
                + ["  " + line for line in res.plan.lines()]
            )
        head = "plan:" if res.sufficient else "why:"  # sufficient, no fixed plan: at random
        out += [head] + ["  " + line for line in res.reason.splitlines()]
        if merges:
            out.append(
                "fatal merges (undo one and the rest is no longer fatal on its own):"
                if len(merges) > 1
                else "fatal merge:"
            )
            for m, r in merges:
                which = "reading" if len(r) == 1 else "readings"
                shown = ",".join(map(str, r[:8])) + ("..." if len(r) > 8 else "")
                verb = "shows" if len(r) == 1 else "show"
                out.append(f"  {which} {shown} {verb} {' and '.join(graph.labels_of(m))} together")
        return out

    from ..report.reporters import emit

    emit(args.format, doc, text)
    return 0 if res.sufficient else 1


#: seconds ``check`` spends naming the fatal merges of a cover that fails (after the verdict)
FATAL_MERGE_SECONDS = 10.0


def _check_undecided(args: argparse.Namespace, world, cover, err: Exception) -> int:
    """The check stopped before it decided: say so (exit 3), never "does not suffice"."""
    from ..report.reporters import emit
    from ..sensing.covers import to_labels

    reason = getattr(err, "reason", "time limit")
    doc = {
        "instance": world.name,
        "observations": list(world.observations),
        "cover": to_labels(cover, world.observations),
        "sufficient": None,
        "complete": False,
        "stopped_by": reason,
        "reason": str(err),
    }
    emit(args.format, doc, lambda: [f"{world.name}: undecided ({err}); nothing proved either way"])
    return 3


#: exit code of an unexpected failure (sysexits' EX_SOFTWARE): never 1, which
#: ``check`` uses for "does not suffice"
EXIT_CRASH = 70


_MEMORY_LINE = (
    "jpsd {}: stopped: past the memory bound (--max-memory SIZE raises it); "
    "what was found is written, marked incomplete"
)


def _interrupted(args: argparse.Namespace, started: bool) -> int:
    """Ctrl-C (or the memory bound) before a command wrote anything: still one valid
    answer, marked incomplete."""
    from ..runtime import interrupts

    reason = interrupts.stop_reason()
    if reason == "memory":
        print(_MEMORY_LINE.format(args.command), file=sys.stderr)
    else:
        print("jpsd: interrupted", file=sys.stderr)
    fmt = getattr(args, "format", "text")
    if fmt in ("json", "jsonl") and not started:
        doc: dict[str, Any] = {"complete": False, "stopped_by": reason}
        if fmt == "jsonl":  # a reader of lines still gets its summary line
            doc = {"type": "summary", "covers": 0, **doc}
        elif args.command == "enumerate":
            doc = {"instance": getattr(args, "world", None), "covers": [], **doc}
        elif args.command == "count":
            doc = {"instance": getattr(args, "world", None), "count": None, **doc}
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        except ValueError:
            pass
        _emit(doc)
    return interrupts.exit_code()


def _check_numbers(args: argparse.Namespace) -> None:
    """Refuse numbers no run can use, before any work (the same rule for every command)."""
    import math

    positive = {"limit": "--limit", "upper": "--upper", "workers": "--workers"}
    for attr, flag in positive.items():
        v = getattr(args, attr, None)
        if v is not None and v < 1:
            raise InputError("", flag, f"must be at least 1, got {v}")
    t = getattr(args, "time_limit", None)
    if t is not None and (not math.isfinite(t) or t <= 0):
        raise InputError("", "--time-limit", f"must be a positive number of seconds, got {t}")
    for attr in ("overlap", "width", "outputs"):
        v = getattr(args, attr, None)
        least = 0 if attr == "overlap" else 1
        if v is not None and v < least:
            raise InputError("", f"--{attr}", f"must be at least {least}, got {v}")


def main(argv: Sequence[str] | None = None, early: list[int] | None = None) -> int:
    """Run one command; ``early`` holds Ctrl-Cs seen before this function ran."""
    if hasattr(signal, "SIGPIPE"):  # `jpsd ... | head` ends quietly
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    for stream in (sys.stdout, sys.stderr):  # a lone surrogate in a name must not crash a print
        try:
            stream.reconfigure(errors="backslashreplace")  # type: ignore[union-attr]
        except (AttributeError, ValueError):
            pass
    ap = build_parser()
    args = ap.parse_args(argv)
    from ..runtime import interrupts

    interrupts.install()
    try:
        with interrupts.deferred():  # Ctrl-C inside a compiled import would be an ImportError
            if args.command == "check":  # the quickest answer: no other command's imports
                handlers: dict[str, Any] = {"check": cmd_check}
            else:
                from . import commands

                handlers = {"check": cmd_check, **commands.HANDLERS}
    except KeyboardInterrupt:
        return _interrupted(args, started=False)
    try:  # from here on Ctrl-C raises KeyboardInterrupt, whatever ran before
        signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:
        pass
    try:  # a Ctrl-C from here on is answered like any other, with no window left open
        if early:
            return _interrupted(args, started=False)
        from ..sensing import beliefs
        from ..sensing.local import LocalTooLarge  # noqa: F401 - imported under the guard
    except KeyboardInterrupt:
        return _interrupted(args, started=False)
    if getattr(args, "max_beliefs", None) is not None and args.max_beliefs < 1:
        print(
            f"jpsd: error: field '--max-beliefs': must be at least 1, got {args.max_beliefs}",
            file=sys.stderr,
        )
        return 2
    bound = beliefs.MAX_BELIEFS
    try:
        if getattr(args, "max_beliefs", None) is not None:
            beliefs.MAX_BELIEFS = args.max_beliefs  # for this command only: restored below
        return _run(args, handlers)
    finally:
        beliefs.MAX_BELIEFS = bound
        interrupts.watch_memory(None)  # the bound is this command's, not the process's


def _run(args: argparse.Namespace, handlers: dict[str, Any]) -> int:
    """One command's handler, every error it can end in answered in one line."""
    from ..runtime import interrupts
    from ..sensing import beliefs
    from ..sensing.local import LocalTooLarge

    try:
        _check_numbers(args)
        interrupts.reset_memory()
        interrupts.watch_memory(parse_size(getattr(args, "max_memory", None)))
        code = handlers[args.command](args)
        if interrupts.memory_hit():
            print(_MEMORY_LINE.format(args.command), file=sys.stderr)
        return code
    except InputError as err:
        print(f"jpsd: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        cmds = sys.modules.get(f"{__package__}.common")
        return _interrupted(args, started=bool(cmds and cmds.OUTPUT_STARTED))
    except (beliefs.GraphTooLarge, LocalTooLarge) as err:
        hint = ""
        if "oracle" not in str(err) and args.command in ("enumerate", "count", "report"):
            hint = (
                "; on such worlds the oracle engine answers jpsd enumerate --partition "
                "--coarsest, jpsd optimize and jpsd distinctions"
            )
        print(f"jpsd: error: {getattr(args, 'world', '')}: {err}{hint}", file=sys.stderr)
        return 2
    except TimeLimit as err:  # a phase with no partial answer to write
        print(
            f"jpsd {args.command}: stopped: {err}; nothing to write yet "
            "(a longer --time-limit, or a smaller world)",
            file=sys.stderr,
        )
        return 3
    except MemoryError:
        print(
            f"jpsd {args.command}: out of memory on {getattr(args, 'world', '')}; "
            "try a smaller world or --time-limit",
            file=sys.stderr,
        )
        return EXIT_CRASH
    except Exception as err:  # noqa: BLE001 - one line, not a traceback (--debug shows it)
        if getattr(args, "debug", False):
            raise
        what = getattr(args, "world", None) or ", ".join(getattr(args, "paths", []) or [])
        msg = f"{type(err).__name__}: {err}".replace("\n", " ")[:240]
        print(
            f"jpsd {args.command}: internal error on {what}: {msg} "
            "(run with --debug for the traceback; please report it)",
            file=sys.stderr,
        )
        return EXIT_CRASH
