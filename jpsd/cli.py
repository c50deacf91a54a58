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
import time
from collections.abc import Sequence
from typing import Any

from .errors import InputError, TimeLimit
from .interrupts import parse_size


def _add_constraint_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("fabrication constraints (SPEC section 7)")
    g.add_argument("--partition", action="store_true", help="sets are pairwise disjoint")
    g.add_argument(
        "--contiguous", action="store_true", help="every set is connected in the world's neighbors"
    )
    g.add_argument("--overlap", type=int, metavar="K", help="any two sets share at most K labels")
    g.add_argument("--width", type=int, metavar="K", help="every set has exactly K labels")
    g.add_argument("--outputs", type=int, metavar="K", help="exactly K sets (readings)")
    g.add_argument(
        "--constraint",
        action="append",
        default=[],
        metavar="FILE.py",
        help="custom constraint file (see encodings/); may be repeated",
    )


def _add_backend(p: argparse.ArgumentParser, solver: bool = True) -> None:
    from .backends import names

    p.add_argument(
        "--backend",
        choices=names(),
        default="sat",
        metavar="NAME",
        help="sat (python-sat, Glucose 3; default), sat:SOLVER (e.g. sat:cadical153) "
        "or cpsat (OR-Tools CP-SAT)",
    )
    if solver:
        p.add_argument(
            "--solver", default=None, help="pysat solver for --backend sat (default glucose3)"
        )


def _add_max_beliefs(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--max-beliefs",
        type=int,
        metavar="N",
        default=None,
        help="refuse worlds whose belief graph passes N beliefs (default 500000)",
    )


def _add_run_flags(p: argparse.ArgumentParser, jsonl: bool = False) -> None:
    _add_backend(p)
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="stop after S seconds; output is marked incomplete",
    )
    if jsonl:
        p.add_argument(
            "--format",
            choices=["text", "json", "jsonl"],
            default="text",
            help="jsonl: one line for the head, one per cover as it is found, one for the "
            "summary; each line is JSON on its own",
        )
    else:
        p.add_argument("--format", choices=["text", "json"], default="text")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _add_max_beliefs(p)


def _add_import(sub: Any) -> None:
    from .importers import REGISTRY

    p = sub.add_parser("import", help="a world from another format: " + ", ".join(REGISTRY))
    fmts = p.add_subparsers(dest="format_name", required=True, metavar="FORMAT")
    q = fmts.add_parser("pomdp", help=REGISTRY["pomdp"][1])
    q.add_argument("file", help=".POMDP file")
    q.add_argument("--goal", nargs="+", default=[], metavar="STATE", help="goal states")
    q.add_argument(
        "--goal-reward",
        action="store_true",
        help="the goal is where the file pays its largest positive reward",
    )
    q.add_argument(
        "--goal-action",
        action="append",
        default=[],
        metavar="ACTION:STATE",
        help="that action in that state reaches the goal (tiger: open-right:tiger-left); "
        "may be repeated",
    )
    q.add_argument("--dead", nargs="+", default=[], metavar="STATE", help="dead-end states")
    q.add_argument(
        "--threshold",
        type=float,
        default=0.0,
        metavar="P",
        help="a probability counts as possible when above P (default 0)",
    )
    q.add_argument(
        "--act-first",
        action="store_true",
        help="the robot acts before it sees anything, as in the POMDP (default: it sees first)",
    )
    g = fmts.add_parser(
        "grid",
        help=REGISTRY["grid"][1],
        description=GRID_LEGEND,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g.add_argument("file", help="MovingAI .map file or ASCII map")
    g.add_argument(
        "--starts",
        nargs="+",
        default=["auto"],
        metavar="CELLS",
        help="all, or cells x,y (default: the map's digit cells, else all)",
    )
    g.add_argument("--goal", nargs="+", default=[], metavar="CELLS", help="goal cells x,y")
    g.add_argument(
        "--sensor",
        default="walls",
        help="walls (the 4-neighbour wall pattern; walls4 is the same), colors:K, or a JSON "
        "file of cell labels",
    )
    g.add_argument("--slip", action="store_true", help="a move may slide one cell further")
    g.add_argument(
        "--harmful-walls", action="store_true", help="moving into a wall crashes (a dead end)"
    )
    g.add_argument("--seed", type=int, default=0, help="for --sensor colors:K")
    for each in (q, g):
        each.add_argument(
            "-o", "--output", metavar="WORLD.json", help="write here (default stdout)"
        )
        each.add_argument("--name", help="the world's name (default: the file's stem)")


#: what each character of a map means (``jpsd import grid --help``, docs/import.md)
GRID_LEGEND = """\
Map legend. MovingAI .map files (type/height/width/map header): '.', 'G', 'S'
are free, '@', 'O', 'T', 'W' are blocked. ASCII floor plans: '.' floor, '#' wall,
'S' stairs (a dead end), 'C' charger (a goal), a digit a start cell; ragged rows
are fine, and outside the map is wall. Cells are x,y: column, then row, from 0
at the top left. The robot moves N, E, S, W; into a wall it stays put
(--harmful-walls: it crashes); --slip lets a move slide one cell further, and
the worst case decides (every slip may happen, again and again)."""


def _add_semantics(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--semantics",
        choices=["strong", "almost-sure"],
        default="strong",
        help="strong: every branch is an adversary's and plans are finite (SPEC section 4); "
        "almost-sure: branches are chance, the goal must be reached with probability 1 "
        "(SPEC section 11)",
    )


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="jpsd",
        description="Find every sensor (cover of the observations) under which some plan "
        "is guaranteed to reach the goal.",
    )
    from . import __version__

    ap.add_argument("--version", action="version", version=f"jpsd {__version__}")
    ap.add_argument(
        "--debug", action="store_true", help="show the traceback of an unexpected error"
    )
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("check", help="does this cover (or sensor map) suffice? with its plan")
    p.add_argument("world")
    p.add_argument("--cover", required=True, metavar="COVER.json")
    p.add_argument("--format", choices=["text", "json"], default="text")
    p.add_argument(
        "--time-limit", type=float, metavar="S", default=None, help="stop undecided after S s"
    )
    _add_semantics(p)
    _add_max_beliefs(p)

    p = sub.add_parser("enumerate", help="every upper cover (maximal sufficient sensor)")
    _add_semantics(p)
    p.add_argument("world", help="world file (SPEC section 1, JSON or YAML)")
    _add_constraint_flags(p)
    _add_run_flags(p, jsonl=True)
    p.add_argument("--all", action="store_true", help="every sufficient cover, not only upper")
    p.add_argument("--limit", type=int, metavar="N", default=None, help="stop after N covers")
    p.add_argument(
        "--plans",
        action="store_true",
        help='each cover\'s witness plan (text, and a "plan" per cover in JSON)',
    )
    p.add_argument(
        "--sensor-maps",
        action="store_true",
        help="JSON: each cover's sensor map (observation -> readings), where |Y| <= 16",
    )
    p.add_argument(
        "--coarsest",
        action="store_true",
        help="with --partition: only the coarsest sufficient partitions (the weakest "
        "deterministic sensors)",
    )
    p.add_argument(
        "--readings", action="store_true", help="with --plans: which readings show each branch"
    )
    p.add_argument(
        "--sets",
        action="store_true",
        help="JSON: list every set of each cover even above |Y| = 16 (streamed)",
    )
    p.add_argument(
        "--engine",
        choices=["auto", "local", "general", "oracle"],
        default="auto",
        help="local: SPEC section 9, no 2^|Y| (default whenever it applies); "
        "general: explicit sets; oracle: one sensor's own beliefs at a time (SPEC section 10; "
        "--partition --coarsest, chosen when the all-sensors graph would be large)",
    )

    p = sub.add_parser(
        "distinctions", help="what every sufficient sensor must tell apart, what it may merge"
    )
    _add_semantics(p)

    p.add_argument("world")
    _add_backend(p, solver=False)
    p.add_argument("--time-limit", type=float, metavar="S", default=None)
    p.add_argument(
        "--why",
        type=int,
        metavar="N",
        default=3,
        help="explain the conflicts of the first N upper covers",
    )
    p.add_argument(
        "--engine",
        choices=["auto", "oracle", "local"],
        default="auto",
        help="oracle: essential pairs and the merges every coarsest partition makes, each "
        "sensor checked on its own beliefs (SPEC section 10); local: over every sensor's "
        "beliefs at once (SPEC section 9); auto: oracle when that graph would be large",
    )
    p.add_argument("--format", choices=["text", "json"], default="text")

    _add_max_beliefs(p)

    p = sub.add_parser("optimize", help="the cheapest sufficient sensor, proved optimal")
    _add_semantics(p)
    p.add_argument("world")
    p.add_argument("--minimize", choices=["readings", "distinctions"], default="readings")
    p.add_argument("--partition", action="store_true", help="every observation gives one reading")
    p.add_argument("--overlap", type=int, metavar="K", help="readings share at most K observations")
    p.add_argument(
        "--weights", metavar="FILE", help='JSON {"a|b": cost} for --minimize distinctions'
    )
    p.add_argument("--pareto", action="store_true", help="readings against the largest overlap")
    p.add_argument(
        "--engine",
        choices=["auto", "oracle", "local"],
        default="auto",
        help="oracle: implicit hitting sets over partitions, each candidate checked on its own "
        "beliefs (SPEC section 10); local: one encoding of every sensor's beliefs; auto: "
        "oracle when that graph would be large",
    )
    p.add_argument(
        "--method",
        choices=["sat", "rc2", "cpsat"],
        default=None,
        help="sat: SAT over the bound (default), rc2: MaxSAT, cpsat: CP-SAT objective "
        "(default with weights)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="return the best sensor so far, marked not proved optimal (exit 3)",
    )
    p.add_argument("--format", choices=["text", "json"], default="text")

    _add_max_beliefs(p)

    p = sub.add_parser("design", help="which parts to buy: every minimal set that suffices")
    p.add_argument("world")
    p.add_argument(
        "--catalogue",
        required=True,
        metavar="PARTS.yaml",
        help="the parts: {components: {name: {cost, readings | field}}} (docs/format.md)",
    )
    p.add_argument(
        "--max-cost", type=float, metavar="C", default=None, help="only sets costing at most C"
    )
    p.add_argument("--plans", action="store_true", help="the witness plan of each minimal set")
    p.add_argument("--time-limit", type=float, metavar="S", default=None)
    p.add_argument("--format", choices=["text", "json"], default="text")

    p = sub.add_parser("count", help="the exact number of sufficient covers")
    p.add_argument("world")
    _add_constraint_flags(p)
    _add_run_flags(p)

    p = sub.add_parser("compare", help="the paper's explicit search beside the engine")
    p.add_argument("world")
    _add_constraint_flags(p)
    _add_backend(p)
    p.add_argument(
        "--time-limit", type=float, metavar="S", default=60.0, help="for the baseline (default 60)"
    )
    p.add_argument("--format", choices=["text", "json"], default="text")

    p = sub.add_parser("batch", help="run every world under some folders; tables of results")
    p.add_argument("paths", nargs="+", metavar="PATH", help="world files, or folders of them")
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="one result file per world, summary.md and summary.csv; a rerun resumes",
    )
    p.add_argument(
        "--run",
        choices=["enumerate", "optimize", "coarsest", "distinctions"],
        default="enumerate",
        help="what each world computes, as the command of that name does (default: enumerate, "
        "with the count; coarsest: enumerate --partition --coarsest)",
    )
    _add_semantics(p)
    _add_constraint_flags(p)
    _add_backend(p, solver=False)
    p.add_argument(
        "--world-time-limit",
        "--time-limit",
        dest="time_limit",
        type=float,
        metavar="S",
        default=None,
        help="per world, held where the world runs (default 600)",
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        default=None,
        help="local processes at a time (default: CPUs)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on a Dask cluster: a scheduler address (tcp://host:8786), or local[:N] "
        "for a LocalCluster of N workers here (needs the dask extra)",
    )
    p.add_argument(
        "--retries",
        type=int,
        metavar="N",
        default=None,
        help="with --scheduler local[:N]: rerun a world whose worker died N times (default 3)",
    )
    p.add_argument("--compare", action="store_true", help="also run the explicit-search baseline")
    p.add_argument("--render", action="store_true", help="draw each world and its first plan")
    p.add_argument("--report", action="store_true", help="an HTML page per world and an index.html")
    p.add_argument("--force", action="store_true", help="rerun worlds with complete results")
    p.add_argument("--format", choices=["text", "json"], default="text", help="of the last words")
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("render", help="draw the world, its beliefs, a plan or a sensor")
    p.add_argument("world")
    p.add_argument("-o", "--output", required=True, metavar="FILE.{svg,png,dot}")
    p.add_argument(
        "--what", choices=["world", "beliefs", "plan", "sensor", "conflicts"], default="world"
    )
    p.add_argument("--cover", metavar="COVER.json", help="the cover for --what plan|sensor")
    p.add_argument("--upper", type=int, metavar="N", help="use the N-th upper cover instead")
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="for finding the sensor to draw (default: 30 s for the cheapest sensor)",
    )
    _add_constraint_flags(p)

    p = sub.add_parser("report", help="one self-contained HTML page: pictures, covers, cheapest")
    p.add_argument("world")
    p.add_argument("-o", "--output", required=True, metavar="FILE.html")
    p.add_argument("--limit", type=int, metavar="N", default=20, help="upper covers in the table")
    p.add_argument("--pictures", type=int, metavar="N", default=3, help="conflict pictures")
    p.add_argument("--plan", type=int, metavar="N", default=1, help="whose witness plan (folded)")
    p.add_argument(
        "--catalogue", metavar="PARTS.yaml", default=None, help="add a 'which parts' section"
    )
    p.add_argument("--time-limit", type=float, metavar="S", default=None)
    _add_constraint_flags(p)

    _add_import(sub)

    p = sub.add_parser("examples", help="the example worlds and encodings that ship with jpsd")
    p.add_argument("action", nargs="?", choices=["list", "copy"], default="list")
    p.add_argument("dest", nargs="?", metavar="DIR", help="copy: the folder to write them to")

    p = sub.add_parser("schema", help="print the JSON Schema of world files (or catalogues)")
    p.add_argument("which", nargs="?", choices=["world", "catalogue"], default="world")

    p = sub.add_parser("encode", help="write the encoding in DIMACS with a variable table")
    p.add_argument("world")
    _add_constraint_flags(p)
    p.add_argument("--dimacs", required=True, metavar="FILE")
    for name, each in sub.choices.items():
        if name in ("examples", "schema"):
            continue
        each.add_argument(
            "--max-memory",
            metavar="SIZE",
            default=None,
            help="stop cleanly (exit 3, stopped_by: memory) once this process holds SIZE "
            "(e.g. 2G, 500M; a bare number is MiB; 'none' lifts it; default: the smaller "
            "of 4 GiB and half the RAM)",
        )
    return ap


def _emit(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def cmd_check(args: argparse.Namespace) -> int:
    from .covers import parse_cover, sensor_map, to_labels
    from .world import load_world, read_document

    world = load_world(args.world)
    cover = parse_cover(read_document(args.cover), world.observations, source=args.cover)
    deadline = None if args.time_limit is None else time.monotonic() + args.time_limit
    merges = []
    try:
        from .oracle import certified_check

        # one plan (or one trap) searched for, and re-checked on its own beliefs
        res, graph, verdict = certified_check(world, cover, deadline, semantics=args.semantics)
        if args.semantics == "almost-sure":
            engine = f"almost-sure, SPEC section 11 (this sensor's {len(graph)} beliefs)"
        elif verdict is None:  # stipulations: a finer sensor may reveal too much
            engine = f"lazy (this sensor's {len(graph)} beliefs)"
        else:
            engine = (
                f"plan search: {verdict.beliefs} beliefs searched, the "
                f"{'plan' if res.sufficient else 'trap'} re-checked on its own {len(graph)}"
            )
        if not res.sufficient and not world.stipulations and args.semantics == "strong":
            from .distinguish import fatal_merges

            soon = time.monotonic() + FATAL_MERGE_SECONDS  # the verdict stands either way
            for m in fatal_merges(graph, res.cover, deadline=min(deadline or soon, soon)):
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
            return out + ["plan:"] + ["  " + line for line in res.plan.lines()]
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

    from .report import emit

    emit(args.format, doc, text)
    return 0 if res.sufficient else 1


#: seconds ``check`` spends naming the fatal merges of a cover that fails (after the verdict)
FATAL_MERGE_SECONDS = 10.0


def _check_undecided(args: argparse.Namespace, world, cover, err: Exception) -> int:
    """The check stopped before it decided: say so (exit 3), never "does not suffice"."""
    from .covers import to_labels
    from .report import emit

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
    from . import interrupts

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
    from . import interrupts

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
        from . import beliefs
        from .local import LocalTooLarge
    except KeyboardInterrupt:
        return _interrupted(args, started=False)
    if getattr(args, "max_beliefs", None) is not None:
        if args.max_beliefs < 1:
            print(
                f"jpsd: error: field '--max-beliefs': must be at least 1, got {args.max_beliefs}",
                file=sys.stderr,
            )
            return 2
        beliefs.MAX_BELIEFS = args.max_beliefs
    try:
        _check_numbers(args)
        interrupts.watch_memory(parse_size(getattr(args, "max_memory", None)))
        code = handlers[args.command](args)
        if interrupts.memory_hit():
            print(_MEMORY_LINE.format(args.command), file=sys.stderr)
        return code
    except InputError as err:
        print(f"jpsd: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        cmds = sys.modules.get(f"{__package__}.commands")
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


if __name__ == "__main__":
    from ._entry import main as _entry_main

    _entry_main()
