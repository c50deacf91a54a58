"""The ``jpsd`` command line's flags (SPEC section 8): one parser, built once."""

from __future__ import annotations

import argparse
from typing import Any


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
    from ..backends import names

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
        help="stop after S seconds; output is marked incomplete (default: none)",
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
    from ..world.importers import REGISTRY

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
    r = fmts.add_parser(
        "rosmap",
        help=REGISTRY["rosmap"][1],
        description="A ROS map_server / map_saver map: the YAML names the image, its "
        "resolution, origin and thresholds. A cell of --cell metres is free when every "
        "pixel in it is free; unknown pixels are walls (docs/rosmap.md).",
    )
    r.add_argument("file", help="the map's YAML file (map.yaml)")
    r.add_argument(
        "--cell",
        type=float,
        metavar="METRES",
        help="the robot's cell size, a whole number of pixels (default 0.5 m)",
    )
    r.add_argument(
        "--goal",
        nargs="+",
        default=[],
        metavar="X,Y",
        help="goal: metres in the map frame (3.0,1.5 or 3m,1.5m) or a cell x,y",
    )
    r.add_argument(
        "--starts",
        nargs="+",
        default=["all"],
        metavar="X,Y",
        help="all (every free cell, the default), or metres / cells as --goal",
    )
    r.add_argument(
        "--sensor", default="walls", help="walls (the 4-neighbour wall pattern) or colors:K"
    )
    for each in (g, r):  # the moves and the parts of every map world
        each.add_argument("--slip", action="store_true", help="a move may slide one cell further")
        each.add_argument(
            "--harmful-walls", action="store_true", help="moving into a wall crashes (a dead end)"
        )
        each.add_argument("--seed", type=int, default=0, help="for --sensor colors:K")
        each.add_argument(
            "--catalogue-out",
            metavar="PARTS.yaml",
            help="also write a catalogue of real parts (bumpers, range finders, a 4-beam "
            "lidar, a goal beacon, a camera with colors:K) for jpsd design; each cell then "
            "observes every part's reading",
        )
        each.add_argument(
            "--range",
            type=int,
            default=3,
            metavar="K",
            help="with --catalogue-out: range finders read 0..K cells, or beyond (default 3)",
        )
        each.add_argument(
            "--cost",
            action="append",
            default=[],
            metavar="PART=C",
            help="a part's cost in --catalogue-out (repeatable; defaults in docs/rosmap.md)",
        )
    storm = []
    for fmt, what in (("prism", "PRISM program (.nm, .prism)"), ("drn", "DRN file")):
        m = fmts.add_parser(fmt, help=REGISTRY[fmt][1] + " (pip install 'jpsd[storm]')")
        m.add_argument("file", help=what)
        if fmt == "prism":
            m.add_argument(
                "--const",
                action="append",
                default=[],
                metavar="N=6",
                help="a constant's value (repeatable, or N=6,M=2)",
            )
            m.add_argument(
                "--max-states",
                type=int,
                default=10**6,
                metavar="K",
                help="refuse, before building, a model whose variables allow more states "
                "(default 10^6)",
            )
        m.add_argument(
            "--goal-label", required=True, metavar="LABEL", help="the goal states' label"
        )
        m.add_argument("--dead-label", metavar="LABEL", help="the dead-end states' label")
        m.add_argument(
            "--observe",
            default="observables",
            metavar="WHAT",
            help="what one observation is: observables (the model's own, the default), "
            "state (every state its own), or VAR,VAR,... (those variables' values)",
        )
        m.add_argument(
            "--threshold",
            type=float,
            default=0.0,
            metavar="P",
            help="a probability counts as possible when above P (default 0: exact for "
            "--semantics almost-sure)",
        )
        m.add_argument(
            "--catalogue-out",
            metavar="PARTS.yaml",
            help="also write a catalogue with one part per observed variable, for jpsd design",
        )
        m.add_argument(
            "--cost",
            action="append",
            default=[],
            metavar="VAR=C",
            help="a part's cost in --catalogue-out (default 1; repeatable)",
        )
        storm.append(m)
    for each in (q, g, r, *storm):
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


def _add_semantics(p: argparse.ArgumentParser, both: bool = False) -> None:
    p.add_argument(
        "--semantics",
        choices=["strong", "almost-sure", *(["both"] if both else [])],
        default=None,
        help="strong: every branch is an adversary's and plans are finite (SPEC section 4); "
        "almost-sure: branches are chance, the goal must be reached with probability 1 "
        "(SPEC section 11); "
        + ("both: the two side by side, then the page of the first that has an answer; "
           if both else "")
        + "default: the world's own 'semantics' field, else strong",
    )  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="jpsd",
        description="Find every sensor (cover of the observations) under which some plan "
        "is guaranteed to reach the goal.",
    )
    from .. import __version__

    ap.add_argument("--version", action="version", version=f"jpsd {__version__}")
    ap.add_argument(
        "--debug", action="store_true", help="show the traceback of an unexpected error"
    )
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("check", help="does this cover (or sensor map) suffice? with its plan")
    p.add_argument("world")
    p.add_argument(
        "--cover",
        required=True,
        metavar="COVER.json",
        help="a cover or sensor-map file, or 'finest' (each observation its own reading) "
        "or 'blind' (one reading for all)",
    )
    p.add_argument("--format", choices=["text", "json"], default="text")
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="stop undecided after S seconds (exit 3; default: none)",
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
        "--jobs",
        type=int,
        choices=[1, 2],
        default=None,
        help="processes: 2 re-checks and reports each cover beside the search (default: 2 "
        "past 32 covers where there are two cores; the local and general engines)",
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
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="stop after S seconds, output marked INCOMPLETE (default: none; listing free "
        "merges alone stops after 30 s)",
    )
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
        help="return the best sensor so far, marked not proved optimal (exit 3; default: none)",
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
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="stop after S seconds; the minimal sets found so far are kept, marked "
        "incomplete (default: none)",
    )
    p.add_argument("--format", choices=["text", "json"], default="text")
    _add_semantics(p)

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
    p.add_argument(
        "--cover",
        metavar="COVER.json",
        help="the cover for --what plan|sensor (a file, or 'finest' or 'blind')",
    )
    p.add_argument("--upper", type=int, metavar="N", help="use the N-th upper cover instead")
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="for finding the sensor to draw (default: 30 s for the cheapest sensor)",
    )
    _add_max_beliefs(p)
    _add_constraint_flags(p)
    _add_semantics(p)

    p = sub.add_parser("report", help="one self-contained HTML page: pictures, covers, cheapest")
    p.add_argument("world")
    p.add_argument("-o", "--output", required=True, metavar="FILE.html")
    p.add_argument("--limit", type=int, metavar="N", default=20, help="upper covers in the table")
    p.add_argument("--pictures", type=int, metavar="N", default=3, help="conflict pictures")
    p.add_argument("--plan", type=int, metavar="N", default=1, help="whose witness plan (folded)")
    p.add_argument(
        "--catalogue", metavar="PARTS.yaml", default=None, help="add a 'which parts' section"
    )
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="S",
        default=None,
        help="share S seconds between the page's searches: covers 5/10, distinctions "
        "2/10, cheapest 2/10, parts 1/10 (default: none)",
    )
    _add_max_beliefs(p)
    _add_constraint_flags(p)
    _add_semantics(p, both=True)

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
