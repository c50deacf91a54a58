"""The commands that draw: ``render`` (one picture) and ``report`` (one HTML page)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..encode.encoding import Constraints
from ..errors import InputError
from ..sensing.covers import LISTED_Y, finest_cover
from ..sensing.words import plural
from ..world.constraints import load_custom
from .common import RENDER_SECONDS, constraints_of, load, read_cover


def cmd_render(args: argparse.Namespace) -> int:
    from ..sensing.beliefs import GraphTooLarge

    try:
        return _render(args)
    except GraphTooLarge as err:  # too large to draw is not bad input: exit 3, one line
        what = "a sensor's conflicts need" if args.what == "conflicts" else "it needs"
        print(
            f"jpsd render: nothing drawn: {what} the all-sensors belief graph, and {err}; "
            "--what plan or --what sensor draw the cheapest sensor instead",
            file=sys.stderr,
        )
        return 3


def _render(args: argparse.Namespace) -> int:
    from ..report.render import render_to_file
    from ..report.reporters import set_words
    from ..search.engine import Enumeration
    from ..sensing.beliefs import BeliefGraph

    world = load(args)
    graph = None  # the all-sensors graph, built only for what needs it
    cover = None
    note = ""
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError("", "--time-limit", f"must be positive, got {args.time_limit}")
    if args.cover and args.upper:
        raise InputError("", "--cover", "give --cover or --upper, not both")
    plain = not world.stipulations and constraints_of(args) == Constraints() and not args.constraint
    if args.cover:
        cover = read_cover(args.cover, world)
    elif args.what in ("plan", "sensor") and not args.upper and plain:
        # the plan a person can read: the cheapest sufficient sensor's (oracle engine),
        # and at once "nothing suffices" when even the finest sensor fails
        from ..search.optimizer import optimize

        r = optimize(world, time_limit=args.time_limit or RENDER_SECONDS, semantics=args.semantics)
        if r.cover is None:
            cover = finest_cover(len(world.observations))
            note = "no sensor suffices: this is why even the finest sensor fails"
        else:
            cover = r.cover
            how = "" if r.optimal else ", not proved the cheapest"
            words = "  ".join(set_words(m, world.observations) for m in cover)
            note = (
                f"the cheapest sufficient sensor ({plural(r.cost, 'reading')}{how}): {words}; "
                "--upper N draws an upper cover instead"
            )
    elif args.what in ("plan", "sensor", "conflicts"):
        if args.semantics == "almost-sure":
            raise InputError(
                "",
                "--semantics",
                "almost-sure has no upper covers (SPEC section 11): draw the cheapest sensor's "
                "plan (no --upper, no constraints) or give --cover",
            )
        n = args.upper or 1
        if n < 1:
            raise InputError("", "--upper", f"must be at least 1, got {n}")
        graph = BeliefGraph(world)
        run = Enumeration(
            world,
            constraints_of(args),
            graph=graph,
            limit=n,
            custom=load_custom(args.constraint),
            time_limit=args.time_limit,
        )
        # past LISTED_Y the local part stands for the cover (same plan, same verdict)
        big = len(world.observations) > LISTED_Y
        found = [r.local.local if big and r.local is not None else r.cover for r in run]
        if len(found) >= n:
            cover = found[n - 1]
        elif args.upper and run.complete:
            there = plural(len(found), "upper cover")
            raise InputError(
                args.world, "--upper", f"there {'is' if len(found) == 1 else 'are'} only {there}"
            )
        elif args.upper:
            print(
                f"jpsd render: stopped: {run.stop_reason} before upper cover {n}; nothing written",
                file=sys.stderr,
            )
            return 3
        else:  # no sufficient sensor at all: draw why the finest one fails
            cover = finest_cover(len(world.observations))
    if graph is None and args.what == "plan":
        # a plan lives on its certificate's beliefs (the plan's, or the trap's): neither the
        # all-sensors graph nor the sensor's whole graph (a blind robot's explodes)
        from ..runtime.run import Deadline
        from ..sensing.certify import certified_check

        deadline = Deadline.within(args.time_limit or RENDER_SECONDS).at
        graph = certified_check(world, cover, deadline=deadline, semantics=args.semantics)[1]
    elif graph is None and args.what == "conflicts":
        graph = BeliefGraph(world)
    print(
        render_to_file(
            world, args.what, args.output, cover=cover, graph=graph, semantics=args.semantics
        )
    )
    if note:
        print(f"  {note}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from ..batch import write_atomic
    from ..tasks.page import build_report

    world = load(args)
    if args.pictures < 0:
        raise InputError("", "--pictures", f"must be 0 or more, got {args.pictures}")
    if args.plan < 1:
        raise InputError("", "--plan", f"must be at least 1, got {args.plan}")
    catalogue = None
    if args.catalogue:
        from ..search.design import read_catalogue
        from ..world.model import read_document

        catalogue = read_catalogue(read_document(args.catalogue), world, args.catalogue)
    page, data = build_report(
        world,
        catalogue=catalogue,
        limit=args.limit,
        pictures=args.pictures,
        time_limit=args.time_limit,
        constraints=constraints_of(args),
        custom=load_custom(args.constraint),
        plan=args.plan,
        semantics=args.semantics,
    )
    out = Path(args.output)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(out, page)
    except OSError as err:
        raise InputError(str(out), "--output", f"cannot write: {err.strerror or err}") from None
    n = len(data["covers"])
    budget = data.get("budget") or {}
    split = "; time used: " + ", ".join(
        f"{k} {v['used']:g} of {v['allowed']:g} s" for k, v in budget.items()
    )
    what = f"{n} upper {'cover' if n == 1 else 'covers'}"
    if data.get("semantics") == "almost-sure":
        k = len(data["partitions"])
        what = f"with probability 1: {k} coarsest {'partition' if k == 1 else 'partitions'}"
    if data.get("hopeless"):
        what = "no sensor suffices: even the finest sensor fails"
    elif data.get("all_sensors"):
        what += " (oracle engine: the all-sensors belief graph is too large)"
    print(f"wrote {out} ({what}, {len(page) // 1024} KiB" + (split if budget else "") + ")")
    proved = data.get("cheapest", {}).get("optimal", True)
    done = data["complete"] and (proved or not data.get("all_sensors"))
    if not done:  # exit 3 says why: what is open, and how to go on
        from ..report.html import stop_words

        stopped = data.get("stopped")
        if not data["complete"] and stopped not in (None, "time limit"):
            also = "; the cheapest sensor's proof is open too" if not proved else ""
            listed = ("the coarsest partitions" if data.get("semantics") == "almost-sure"
                      else "the list of upper covers")  # fmt: skip
            print(f"INCOMPLETE: {listed}: {stop_words(stopped, args.limit)}{also}")
        else:
            open_ = [w for w, o in (("the list of upper covers", not data["complete"]),
                                    ("the cheapest sensor's proof", not proved)) if o]  # fmt: skip
            print(
                f"INCOMPLETE: {' and '.join(open_)} still open when the time ran out; the "
                "page says what was found (a longer --time-limit goes on)"
            )
    return 0 if done else 3
